"""Time profiles in scenes: a number (a constant) or an inline table naming the profile.

time = { profile = "harmonic", frequency = 2.0, amplitude = 1.0 }
torque = 5.0
angle = { profile = "table", points = [[0, 0], [1, 0.5]] }
angle = { profile = "table", file = "angle.csv" }     # next to the scene file
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...core.profiles import PROFILE_KINDS, Profile, make_profile, read_table_file
from .errors import SceneError
from .tables import Table, read_number, type_name

#: Per profile: (required keys, optional keys with their defaults); units in UNITS.
PROFILE_KEYS: dict[str, tuple[tuple[str, ...], dict[str, float]]] = {
    "constant": ((), {"value": 1.0}),
    "ramp": (("duration",), {"value": 1.0}),
    "spin-up": (("rate", "duration"), {}),
    "harmonic": (("frequency",), {"amplitude": 1.0, "phase": 0.0, "mean": 0.0}),
    "rest-to-rest": (("size", "duration"), {"start": 0.0}),
    "table": ((), {}),  # points or file
}
UNITS = {"duration": "s", "start": "s", "frequency": "Hz", "phase": "rad", "rate": "1/s"}


def read_profile(table: Table, name: str, default: Profile | None = None) -> Profile | None:
    """The profile under key `name` of table: a number, or an inline table; None if absent."""
    if not table.has(name):
        return default
    value = table.raw(name)
    key = table.key(name)
    if isinstance(value, dict):
        return profile_from_table(Table(table.file, value, key, "profile"))
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise table.error(
            name,
            f"expected a number or a profile table {{ profile = ... }}, got {type_name(value)}",
        )
    return make_profile("constant", value=read_number(table, name, value))


def profile_from_table(table: Table) -> Profile:
    """A profile from its inline table (the keys of the schema's "profile" table)."""
    kind = table.choice("profile", PROFILE_KINDS, what="profile")
    required, optional = PROFILE_KEYS[kind]
    allowed = {"profile", *required, *optional}
    if kind == "table":
        allowed |= {"points", "file"}
    for key in table.data:
        if key not in allowed:
            raise table.error(
                key,
                f"a {kind} profile takes no {key!r}; its keys: {', '.join(sorted(allowed))}",
            )
    if kind == "table":
        points = _table_points(table)
        try:
            return make_profile("table", points=points)
        except ValueError as error:
            raise table.error("points" if table.has("points") else "file", str(error)) from None
    values = {k: table.number(k, unit=UNITS.get(k, "")) for k in required}
    values |= {k: table.number(k, d, unit=UNITS.get(k, "")) for k, d in optional.items()}
    try:
        return make_profile(kind, **values)
    except ValueError as error:
        raise SceneError(table.file, table.path, str(error)) from None


def _table_points(table: Table) -> tuple[tuple[float, float], ...]:
    if table.has("points") == table.has("file"):
        raise table.error(
            "points", 'a table profile needs points = [[t, value], ...] or file = "name.csv"'
        )
    if table.has("file"):
        name = table.string("file")
        path = Path(table.file).parent / name
        try:
            return read_table_file(path)
        except OSError as error:
            raise table.error("file", f"cannot read {path}: {error.strerror or error}") from None
        except ValueError as error:
            raise table.error("file", str(error)) from None
    raw: Any = table.raw("points")
    if not isinstance(raw, list) or not raw:
        raise table.error("points", f"expected an array of [t, value] pairs, got {type_name(raw)}")
    points = []
    for i, pair in enumerate(raw):
        if not isinstance(pair, list) or len(pair) != 2:
            raise table.error(f"points[{i}]", f"expected a pair [t, value], got {type_name(pair)}")
        points.append(
            (
                read_number(table, f"points[{i}][0]", pair[0]),
                read_number(table, f"points[{i}][1]", pair[1]),
            )
        )
    return tuple(points)
