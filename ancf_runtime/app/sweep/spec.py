"""Sweep files: the base scene, grids, zipped lists and seeded random samples -> cases."""

from __future__ import annotations

import copy
import itertools
import math
import os
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..scene import Scene, SceneError, apply_override, scene_from_data
from ..scene.loader import syntax_error
from ..scene.tables import suggest, type_name
from .collect import Collector, resolve_collector
from .values import SweepError, data_hash, toml_value

SWEEP_KEYS = ("base", "collect", "set", "parameters", "zip", "random")
RANGES = ("linspace", "geomspace")  # grid leaves: { linspace = [first, last, n] }
DISTRIBUTIONS = ("uniform", "log_uniform", "choice")  # random leaves: { uniform = [lo, hi] }
MAX_CASES = 100_000  # a sanity limit against a typo such as geomspace = [1, 10, 1000000]


# ---------------------------------------------------------------------------- the sweep file
@dataclass(frozen=True)
class Axis:
    """One factor of the Cartesian product: parameter keys and their rows of values."""

    keys: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep file."""

    path: Path
    base: Path
    base_data: dict[str, Any] = field(repr=False)
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[Axis, ...]
    collectors: tuple[Collector, ...]

    @property
    def parameters(self) -> tuple[str, ...]:
        return tuple(k for axis in self.axes for k in axis.keys)


@dataclass(frozen=True)
class Case:
    """One case: its parameter values, the overrides that make it and its scene hash."""

    index: int
    parameters: tuple[tuple[str, Any], ...]
    overrides: tuple[str, ...]
    digest: str
    data: dict[str, Any] = field(repr=False)
    error: str = ""  # the scene error of a case whose values the scene refuses

    @property
    def folder_name(self) -> str:
        return self.digest[:16]


def _table(value: Any, file: Path, key: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise SweepError(file, key, f"expected a table, got {type_name(value)}")
    return value


def _flatten(
    table: dict[str, Any], prefix: str, is_leaf: Callable[[dict], bool]
) -> Iterator[tuple[str, Any]]:
    """(key path, leaf) pairs of nested TOML tables: dotted keys give scene key paths."""
    for key, value in table.items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict) and not is_leaf(value):
            yield from _flatten(value, path, is_leaf)
        else:
            yield path, value


def _numbers(value: Any, count: int, file: Path, key: str, form: str) -> list[float]:
    if (
        not isinstance(value, list)
        or len(value) != count
        or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value)
        or not all(math.isfinite(v) for v in value)
    ):
        raise SweepError(file, key, f"expected {form}, got {type_name(value)}")
    return [float(v) for v in value]


def _check_form(file: Path, key: str, forms: tuple[str, ...]) -> None:
    """Refuse a leaf such as time_step.logspace: a misspelled { form = ... }, not a scene key."""
    last = key.rpartition(".")[2]
    hint = suggest(last, forms)
    if hint:
        raise SweepError(file, key, f"unknown form {last!r}; {hint}allowed: {', '.join(forms)}")


def _grid_values(leaf: Any, file: Path, key: str) -> list[Any]:
    """The values of a grid leaf: a list, or { linspace | geomspace = [first, last, n] }."""
    form = "a list of values, { linspace = [first, last, n] } or { geomspace = [first, last, n] }"
    _check_form(file, key, RANGES)
    if isinstance(leaf, list):
        if not leaf:
            raise SweepError(file, key, f"expected {form}, got an empty list")
        return leaf
    if not isinstance(leaf, dict) or len(leaf) != 1:
        shown = type_name(leaf) if not isinstance(leaf, dict) else f"keys {', '.join(leaf)}"
        note = "; a value all cases share goes in [set]" if not isinstance(leaf, dict) else ""
        raise SweepError(file, key, f"expected {form}, got {shown}{note}")
    ((kind, spec),) = leaf.items()
    first, last, n = _numbers(spec, 3, file, f"{key}.{kind}", "[first, last, n]")
    if n != int(n) or n < 1:
        raise SweepError(file, f"{key}.{kind}", f"n must be a whole number >= 1, got {n:g}")
    if n > MAX_CASES:  # refused before a single value is built
        raise SweepError(
            file, f"{key}.{kind}", f"n = {n:g} values; a sweep has at most {MAX_CASES} cases"
        )
    if kind == "geomspace" and not (first * last > 0):
        raise SweepError(
            file, f"{key}.{kind}", "first and last must be nonzero and of the same sign"
        )
    space = np.geomspace if kind == "geomspace" else np.linspace
    return [float(v) for v in space(first, last, int(n))]


def _random_axis(table: dict[str, Any], file: Path) -> Axis:
    """`samples` points of the [random] parameters, drawn in file order from `seed`."""
    samples, seed = table.get("samples"), table.get("seed")
    for name, value, low in (("samples", samples, 1), ("seed", seed, 0)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            got = "it is missing" if value is None else f"got {type_name(value)}"
            raise SweepError(file, f"random.{name}", f"must be a whole number >= {low}; {got}")
    if samples > MAX_CASES:  # refused before a single value is drawn
        raise SweepError(
            file, "random.samples", f"{samples} samples; a sweep has at most {MAX_CASES} cases"
        )
    rng = np.random.default_rng(seed)
    rest = {k: v for k, v in table.items() if k not in ("samples", "seed")}
    keys, columns = [], []
    for key, leaf in _flatten(rest, "", lambda d: any(k in DISTRIBUTIONS for k in d)):
        shown = f"random.{key}"
        _check_form(file, shown, DISTRIBUTIONS)
        if not isinstance(leaf, dict) or len(leaf) != 1 or next(iter(leaf)) not in DISTRIBUTIONS:
            raise SweepError(
                file,
                shown,
                "expected one of { uniform = [low, high] }, { log_uniform = [low, high] }, "
                f"{{ choice = [values] }}, got {type_name(leaf)}",
            )
        ((kind, spec),) = leaf.items()
        if kind == "choice":
            if not isinstance(spec, list) or not spec:
                raise SweepError(file, f"{shown}.choice", "expected a non-empty list of values")
            column = [spec[i] for i in rng.integers(len(spec), size=samples)]
        else:
            low, high = _numbers(spec, 2, file, f"{shown}.{kind}", "[low, high]")
            if not (low < high and (kind == "uniform" or low > 0)):
                need = "low < high" if kind == "uniform" else "0 < low < high"
                raise SweepError(file, f"{shown}.{kind}", f"needs {need}, got [{low:g}, {high:g}]")
            if kind == "log_uniform":
                low, high = math.log(low), math.log(high)
            column = rng.uniform(low, high, samples)
            column = [float(math.exp(v) if kind == "log_uniform" else v) for v in column]
        keys.append(key)
        columns.append(column)
    if not keys:
        raise SweepError(
            file,
            "random",
            "names no parameters, e.g. solver.time_step = { uniform = [1e-4, 1e-3] }",
        )
    return Axis(tuple(keys), tuple(zip(*columns, strict=True)))


def _check_key(spec_file: Path, key: str, shown: str, value: Any, base: Scene) -> None:
    """Refuse a key path that names nothing settable in the base scene (e.g. a typo).

    A value the scene refuses (say a negative modulus) is not refused here: that case fails
    as a row of the table, and the others run.
    """
    data = copy.deepcopy(base.data)
    try:
        apply_override(data, f"{key}={toml_value(value)}", base.path)
    except SceneError as error:
        raise SweepError(spec_file, shown, error.message) from None
    try:
        scene_from_data(data, base.path)
    except SceneError as error:
        if error.message.startswith("unknown key"):
            raise SweepError(spec_file, shown, f"{error.key}: {error.message}") from None


def _read_sweep(path: Path) -> dict[str, Any]:
    try:
        text = path.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or error
        raise SweepError(path, "", f"cannot read the sweep file: {reason}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise syntax_error(str(path), text, error) from None
    for key in data:
        if key not in SWEEP_KEYS:
            allowed = ", ".join(SWEEP_KEYS)
            raise SweepError(
                path, key, f"unknown key {key!r}; {suggest(key, SWEEP_KEYS)}allowed: {allowed}"
            )
    return data


def _base_scene(path: Path, data: dict[str, Any]) -> Scene:
    """The base scene, relative to the sweep file; its own errors name the scene file."""
    from ..scene import load_scene

    name = data.get("base")
    if not isinstance(name, str):
        got = "it is missing" if name is None else f"got {type_name(name)}"
        raise SweepError(
            path, "base", f"expected the base scene's path (relative to the sweep file); {got}"
        )
    base = Path(os.path.normpath(path.parent / name))  # scenes/sweeps/../a.toml: scenes/a.toml
    if not base.is_file():
        raise SweepError(path, "base", f"{base}: no such scene file (relative to the sweep file)")
    return load_scene(base)


def _axes(data: dict[str, Any], path: Path) -> list[tuple[str, Axis]]:
    """The factors of the product, each with the key prefix its messages show."""
    axes = []
    grid = _table(data.get("parameters", {}), path, "parameters")
    for key, leaf in _flatten(grid, "", _is_range):
        values = _grid_values(leaf, path, f"parameters.{key}")
        axes.append(("parameters.", Axis((key,), tuple((v,) for v in values))))
    groups = data.get("zip", [])
    if not isinstance(groups, list) or not all(isinstance(g, dict) for g in groups):
        raise SweepError(path, "zip", f"expected [[zip]] tables, got {type_name(groups)}")
    for i, group in enumerate(groups):
        leaves = list(_flatten(group, "", _is_range))
        if not leaves:
            raise SweepError(path, f"zip[{i}]", "names no parameters")
        columns = [_grid_values(leaf, path, f"zip[{i}].{key}") for key, leaf in leaves]
        if len({len(c) for c in columns}) > 1:
            sizes = ", ".join(f"{k}: {len(c)}" for (k, _), c in zip(leaves, columns, strict=True))
            raise SweepError(
                path, f"zip[{i}]", f"zipped lists must have the same length, got {sizes}"
            )
        keys = tuple(k for k, _ in leaves)
        axes.append((f"zip[{i}].", Axis(keys, tuple(zip(*columns, strict=True)))))
    if "random" in data:
        axes.append(("random.", _random_axis(_table(data["random"], path, "random"), path)))
    return axes


def _is_range(table: dict[str, Any]) -> bool:
    return any(k in RANGES for k in table)


def _with_fixed(path: Path, base: Scene, fixed: list[tuple[str, Any]]) -> Scene:
    """The base scene with the [set] values, which every case shares: they must be valid."""
    data = copy.deepcopy(base.data)
    try:
        for key, value in fixed:
            apply_override(data, f"{key}={toml_value(value)}", base.path)
        return scene_from_data(data, base.path)
    except SceneError as error:
        raise SweepError(path, "set", f"{error.key}: {error.message}") from None


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file; raises SweepError (or the base scene's SceneError)."""
    path = Path(path)
    data = _read_sweep(path)
    base = _base_scene(path, data)
    fixed = list(_flatten(_table(data.get("set", {}), path, "set"), "", lambda d: False))
    axes = _axes(data, path)
    seen: dict[str, str] = {}
    firsts = [(f"set.{k}", k, v) for k, v in fixed] + [
        (prefix + k, k, axis.rows[0][j]) for prefix, axis in axes for j, k in enumerate(axis.keys)
    ]
    for shown, key, value in firsts:
        if key in seen:
            raise SweepError(path, shown, f"{key} is already set by {seen[key]}; set each key once")
        seen[key] = shown
        _check_key(path, key, shown, value, base)
    count = math.prod(len(axis.rows) for _, axis in axes)
    if count > MAX_CASES:
        raise SweepError(
            path, "parameters", f"the sweep has {count} cases; the limit is {MAX_CASES}"
        )
    names = data.get("collect", [])
    if not isinstance(names, list):
        raise SweepError(
            path, "collect", f"expected a list of collector names, got {type_name(names)}"
        )
    fixed_scene = _with_fixed(path, base, fixed)
    swept = set(seen) - {k for k, _ in fixed}
    collectors = [
        resolve_collector(n, fixed_scene, swept, path, f"collect[{i}]") for i, n in enumerate(names)
    ]
    for i, collector in enumerate(collectors):
        if collector.name in (c.name for c in collectors[:i]):
            raise SweepError(path, f"collect[{i}]", f"{collector.name!r} is listed twice")
    return SweepSpec(
        path, base.path, base.data, tuple(fixed), tuple(a for _, a in axes), tuple(collectors)
    )


def expand(spec: SweepSpec) -> list[Case]:
    """Every case of a sweep, in order: the Cartesian product of its axes (first varies slowest)."""
    cases = []
    for index, rows in enumerate(itertools.product(*(axis.rows for axis in spec.axes))):
        parameters = tuple(
            pair
            for axis, row in zip(spec.axes, rows, strict=True)
            for pair in zip(axis.keys, row, strict=True)
        )
        overrides = tuple(f"{k}={toml_value(v)}" for k, v in (*spec.fixed, *parameters))
        data = copy.deepcopy(spec.base_data)
        try:
            for assignment in overrides:
                apply_override(data, assignment, spec.base)
            digest, error = scene_from_data(data, spec.base).sha256, ""
        except SceneError as scene_error:
            digest, error = data_hash(data), str(scene_error)
        cases.append(Case(index, parameters, overrides, digest, data, error))
    return cases
