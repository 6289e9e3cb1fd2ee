"""A Result as pandas and xarray tables (the io extra: pip install 'ancf[io]'), data-driven.

Every array the Result holds is described by core.quantities, so an array that a new feature
adds appears here with its unit and dimensions, without a change in this module.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .quantities import FIELD_NAMES, SAMPLE, Quantity

if TYPE_CHECKING:
    from .fields import Fields
    from .result_data import ResultData

STATES = ("q", "qd")  # per-sample but wide: in the Dataset, not in the DataFrame
EXTRA_HINT = "pip install 'ancf[io]'"


def _require(module: str) -> Any:
    try:
        return __import__(module)
    except ImportError:
        raise ImportError(f"{module} is not installed; {EXTRA_HINT}") from None


def _column_stem(name: str) -> str:
    """probe_tip -> tip, energy_kinetic -> energy.kinetic, reaction_A -> reaction.A."""
    if name.startswith("probe_"):
        return name.removeprefix("probe_")
    for prefix in ("energy_", "reaction_"):
        if name.startswith(prefix):
            return f"{prefix[:-1]}.{name.removeprefix(prefix)}"
    return name


def _series_columns(result: ResultData) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Columns and units of every per-sample array of at most two dimensions."""
    columns: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    index_name = "load_factor" if result.analysis == "static" else "t"
    arrays = result.arrays(fields=False)
    for name, q in result.quantities(fields=False).items():
        values = np.asarray(arrays[name])
        if name in (index_name, *STATES) or q.dims[:1] != (SAMPLE,) or values.ndim > 2:
            continue
        stem = _column_stem(name)
        if values.ndim == 1:
            columns[stem], units[stem] = values, q.unit
            continue
        labels = q.components or tuple(str(i) for i in range(values.shape[1]))
        for c, label in enumerate(labels):
            columns[f"{stem}.{label}"] = values[:, c]
            units[f"{stem}.{label}"] = q.unit_of(c)
    return columns, units


def series_frame(result: ResultData):
    """The per-sample series as a DataFrame (see Result.to_dataframe)."""
    pandas = _require("pandas")
    columns, units = _series_columns(result)
    index_name = "load_factor" if result.analysis == "static" else "t"
    frame = pandas.DataFrame(columns, index=pandas.Index(result.time, name=index_name))
    frame.attrs["units"] = {index_name: "-" if result.analysis == "static" else "s", **units}
    frame.attrs["status"] = result.status
    frame.attrs["message"] = result.message
    return frame


def fields_frame(fields: Fields, where: str = "gauss"):
    """One row per sample and Gauss point (or node): sample, beam, arc_length [m], the fields."""
    pandas = _require("pandas")
    from .quantities import field_quantity

    beam = fields.gauss_beam if where == "gauss" else fields.nodal_beam
    arc = fields.gauss_arc_length if where == "gauss" else fields.nodal_arc_length
    values = fields.gauss if where == "gauss" else fields.nodal
    samples = len(next(iter(values.values())))
    data: dict[str, Any] = {
        "sample": np.repeat(np.arange(samples), len(arc)),
        "beam": np.tile(np.asarray(fields.beams, dtype=object)[beam], samples),
        "arc_length [m]": np.tile(arc, samples),
    }
    for name in FIELD_NAMES:
        data[f"{name} [{field_quantity(name, where).unit}]"] = values[name].ravel()
    return pandas.DataFrame(data)


def _dims(name: str, q: Quantity, result: ResultData) -> tuple[str, ...]:
    sample = "load_factor" if result.analysis == "static" else "time"
    return tuple(sample if d == SAMPLE else d for d in q.dims)


def dataset(result: ResultData):
    """Every array as an xarray Dataset (see Result.to_xarray)."""
    xarray = _require("xarray")
    arrays = result.arrays()
    described = result.quantities()
    sample = "load_factor" if result.analysis == "static" else "time"
    coords: dict[str, Any] = {
        sample: (sample, result.time, {"units": "-" if sample != "time" else "s"})
    }
    variables: dict[str, Any] = {}
    for name, q in described.items():
        if name in ("t", "load_factor"):
            continue
        values = np.asarray(arrays[name])
        dims = _dims(name, q, result)
        if len(dims) != values.ndim:
            dims = tuple(f"{name}_{i}" for i in range(values.ndim))
        attrs = {"units": q.units_text, "description": q.description}
        if q.component_units:
            attrs["component_units"] = list(q.component_units)
        if q.components and len(q.components) == values.shape[-1]:
            coords[dims[-1]] = (dims[-1], list(q.components))
        variables[name] = (dims, values, attrs)
    for name in ("gauss_beam", "gauss_arc_length", "nodal_beam", "nodal_arc_length"):
        if name in variables:  # where the fields are: coordinates of their dimensions
            coords[name] = variables.pop(name)
    attrs = {
        "analysis": result.analysis,
        "status": result.status,
        "message": result.message,
        "method": result.method,
        "title": result.title,
        "beams": list(b.name for b in result.system.model.beams),
    }
    return xarray.Dataset(variables, coords=coords, attrs=attrs)
