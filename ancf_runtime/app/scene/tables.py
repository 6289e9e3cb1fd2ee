"""Typed, checked reads of one TOML table that raise SceneError with the key path."""

from __future__ import annotations

import difflib
import math
from typing import Any

from .errors import SceneError
from .schema import KEYS

REQUIRED = object()  # the default of a key that must be given


def type_name(value: Any) -> str:
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, float):
        return f"float {value!r}"
    if isinstance(value, str):
        return f"string {value[:40]!r}"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"{type(value).__name__} {value}"  # TOML dates and times


def suggest(word: str, choices: tuple[str, ...] | list[str]) -> str:
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}? " if close else ""


def choices_text(choices: tuple[str, ...] | list[str]) -> str:
    return ", ".join(f"{c!r}" for c in choices)


class Table:
    """One TOML table with its key path: typed, checked reads that raise SceneError."""

    def __init__(self, file: str, data: Any, path: str, schema: str) -> None:
        self.file, self.path = file, path
        if not isinstance(data, dict):
            raise SceneError(file, path or "scene", f"expected a table, got {type_name(data)}")
        self.data = data
        allowed = KEYS[schema]
        for key in data:
            if key not in allowed:
                raise SceneError(
                    file,
                    self.key(key),
                    f"unknown key {key!r}; {suggest(key, allowed)}allowed here: {', '.join(allowed)}",
                )

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def error(self, name: str, message: str) -> SceneError:
        return SceneError(self.file, self.key(name), message)

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default: Any = REQUIRED) -> Any:
        if name in self.data:
            return self.data[name]
        if default is REQUIRED:
            raise self.error(name, "missing required key")
        return default

    def number(
        self,
        name: str,
        default: Any = REQUIRED,
        *,
        positive: bool = False,
        minimum: float | None = None,
        maximum: float | None = None,
        unit: str = "",
    ) -> float:
        value = read_number(self, name, self.raw(name, default))
        suffix = f" (in {unit})" if unit else ""
        if positive and value <= 0:
            raise self.error(name, f"must be positive{suffix}, got {value:g}")
        if minimum is not None and value < minimum:
            raise self.error(name, f"must be >= {minimum:g}{suffix}, got {value:g}")
        if maximum is not None and value > maximum:
            raise self.error(name, f"must be <= {maximum:g}{suffix}, got {value:g}")
        return value

    def integer(
        self, name: str, default: Any = REQUIRED, *, minimum: int = 1, maximum: int | None = None
    ) -> int:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(name, f"expected a whole number, got {type_name(value)}")
        if value < minimum or (maximum is not None and value > maximum):
            allowed = f">= {minimum}" if maximum is None else f"in {minimum}..{maximum}"
            raise self.error(name, f"must be a whole number {allowed}, got {value}")
        return value

    def boolean(self, name: str, default: Any = REQUIRED) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"expected true or false, got {type_name(value)}")
        return value

    def string(self, name: str, default: Any = REQUIRED) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str):
            raise self.error(name, f"expected a string, got {type_name(value)}")
        return value

    def choice(
        self, name: str, choices: tuple[str, ...], default: Any = REQUIRED, what: str = ""
    ) -> str:
        value = self.string(name, default)
        if value not in choices:
            what = what or name
            raise self.error(
                name,
                f"unknown {what} {value!r}; {suggest(value, choices)}allowed: {choices_text(choices)}",
            )
        return value

    def vector(self, name: str, default: Any = REQUIRED, unit: str = "") -> tuple[float, float]:
        value = self.raw(name, default)
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            shown = f"an array of {len(value)}" if isinstance(value, list) else type_name(value)
            raise self.error(
                name, f"expected a pair [x, y]{' in ' + unit if unit else ''}, got {shown}"
            )
        return (
            read_number(self, f"{name}[0]", value[0]),
            read_number(self, f"{name}[1]", value[1]),
        )

    def table(self, name: str, schema: str) -> Table:
        return Table(self.file, self.raw(name, {}), self.key(name), schema)

    def tables(self, name: str, schema: str, required: bool = False) -> list[Table]:
        if name not in self.data:
            if required:
                raise self.error(name, f"missing: the scene needs at least one [[{name}]] table")
            return []
        value = self.data[name]
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(
                name, f"expected an array of tables ([[{name}]]), got {type_name(value)}"
            )
        if required and not value:
            raise self.error(name, f"the scene needs at least one [[{name}]] table")
        return [Table(self.file, v, f"{self.key(name)}[{i}]", schema) for i, v in enumerate(value)]


def read_number(table: Table, name: str, value: Any) -> float:
    """A finite float from an integer or float; booleans, strings, nan and inf are refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        note = " (booleans are not numbers)" if isinstance(value, bool) else ""
        raise table.error(name, f"expected a number, got {type_name(value)}{note}")
    value = float(value)
    if not math.isfinite(value):
        raise table.error(name, f"must be a finite number, got {value}")
    return value


def read_setting(table: Table, f: Any) -> Any:
    """One [solver] value, checked by the metadata of its settings field."""
    meta = f.metadata
    if "choices" in meta:
        return table.choice(
            f.name, meta["choices"], what=meta.get("what", f.name.replace("_", " "))
        )
    if meta.get("boolean"):
        return table.boolean(f.name)
    if meta.get("integer"):
        return table.integer(f.name, minimum=meta.get("minimum", 1), maximum=meta.get("maximum"))
    return table.number(
        f.name,
        positive=meta.get("positive", False),
        minimum=meta.get("minimum"),
        maximum=meta.get("maximum"),
        unit=meta.get("unit", ""),
    )
