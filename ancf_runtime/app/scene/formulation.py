"""A user formulation in a scene: ``[model] formulation = FILE`` and ``[[beams]] parameters``.

The file (relative to the scene) is read without running it, for the parameters it declares
with their units (kernels/user_formulations.py); every beam gives each of them, and nothing
else, as a number in that unit. Its kernels are generated when the system is built.
"""

from __future__ import annotations

import math
from pathlib import Path

from ...kernels import FormulationUnavailable, read_source
from ...kernels.user_formulations import FormulationSource
from .tables import Table, suggest, type_name


def read_formulation(section: Table) -> FormulationSource | None:
    """The [model] table's user formulation file, or None; raises SceneError."""
    if not section.has("formulation"):
        return None
    for key in ("axial", "bending"):
        if section.has(key):
            raise section.error(
                key,
                "a user formulation (model.formulation) defines its own axial and bending "
                f"energies: remove {key}",
            )
    text = section.string("formulation")
    path = Path(text).expanduser()
    if not path.is_absolute():
        path = Path(section.file).parent / path
    try:
        return read_source(path)
    except FormulationUnavailable as error:
        raise section.error("formulation", str(error)) from None


def _declared(source: FormulationSource) -> str:
    units = source.units
    listed = ", ".join(f"{n} ({u})" if u else n for n, u in units.items()) or "no parameters"
    return f"{source.path.name} declares {listed}"


def read_parameters(table: Table, source: FormulationSource | None) -> dict[str, float]:
    """A beam's `parameters` table, checked against the formulation's declared parameters."""
    units = source.units if source is not None else {}
    if not table.has("parameters"):
        if units:
            raise table.error("parameters", f"missing: {_declared(source)}")
        return {}
    if source is None:
        raise table.error(
            "parameters",
            "parameters belong to a user formulation: name its file in [model] formulation",
        )
    raw = table.raw("parameters")
    if not isinstance(raw, dict):
        raise table.error(
            "parameters", f"expected a table {{ name = value, ... }}, got {type_name(raw)}"
        )
    for name, value in raw.items():
        key = f"parameters.{name}"
        if name not in units:
            raise table.error(
                key, f"unknown parameter {name!r}; {suggest(name, list(units))}{_declared(source)}"
            )
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            unit = f" (in {units[name]})" if units[name] else ""
            raise table.error(key, f"expected a finite number{unit}, got {type_name(value)}")
    missing = [n for n in units if n not in raw]
    if missing:
        unit = f" ({units[missing[0]]})" if units[missing[0]] else ""
        raise table.error(
            "parameters", f"missing parameter {missing[0]!r}{unit}: {_declared(source)}"
        )
    return {name: float(raw[name]) for name in units}
