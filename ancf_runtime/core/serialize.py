"""A Model (and probes) as JSON-able data and back, so that a stored result can rebuild its System.

Every dataclass of :mod:`.model`, :mod:`.probes` and :mod:`.reference_shape` is written as a dict
of its constructor's fields plus ``"class"`` (derived fields, such as a beam's resolved arc, are
computed again); the reader rebuilds it by that name. The fields are read from the dataclasses themselves, so a
field or a class added to the model later is stored and read without a change here.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from . import model as model_module
from . import probes as probes_module
from . import reference_shape as shape_module

CLASS_KEY = "class"


def to_data(value: Any) -> Any:
    """JSON-able data of a model object (dataclasses, tuples, lists, numbers, strings)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        data = {
            f.name: to_data(getattr(value, f.name)) for f in dataclasses.fields(value) if f.init
        }
        return {CLASS_KEY: type(value).__name__, **data}
    if isinstance(value, (list, tuple)):
        return [to_data(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def from_data(data: Any) -> Any:
    """The model object that :func:`to_data` wrote; ValueError for an unknown class."""
    if isinstance(data, list):
        return [from_data(v) for v in data]
    if not isinstance(data, dict) or CLASS_KEY not in data:
        return data
    name = data[CLASS_KEY]
    cls = next(
        (getattr(m, name) for m in (model_module, probes_module, shape_module) if hasattr(m, name)),
        None,
    )
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise ValueError(f"stored model data names an unknown class {name!r}")
    known = {f.name for f in dataclasses.fields(cls) if f.init}
    values = {k: from_data(v) for k, v in data.items() if k in known}
    return cls(**values)


def model_to_data(model: model_module.Model) -> dict[str, Any]:
    """The whole model as JSON-able data."""
    return to_data(model)


def model_from_data(data: dict[str, Any]) -> model_module.Model:
    """The model that :func:`model_to_data` wrote (validated when a System is built)."""
    model = from_data(data)
    if not isinstance(model, model_module.Model):
        raise ValueError("stored model data is not a Model")
    for name in ("beams", "joints", "loads"):
        setattr(model, name, list(getattr(model, name)))
    model.gravity = tuple(model.gravity)
    return model
