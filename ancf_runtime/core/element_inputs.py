"""Per-element kernel inputs by name: the section constants and each element group's extras.

A kernel's signature lists its inputs in order: the element state (``e``; ``position`` for the
point kernels), the standard per-element inputs (length, youngs_modulus, area, second_moment)
and after them any *extra* per-element inputs its module declares: a user formulation's
parameters (docs/formulations.md), a curved element's reference shape. The System keeps the
standard inputs as arrays over all elements (``system.length``, ...) and each element group's
extras in ``group.inputs`` (name -> array over the group's elements, one row per element).
:func:`kernel_inputs` lines both up for one call, so that every caller (elastic forces,
energies, section values, reactions, the discrete gradient, the C engine) passes what the
kernel asks for, by name.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import ModelError

if TYPE_CHECKING:
    from .model import Beam

#: Inputs that are the state the caller evaluates at, not properties of the element.
STATE_INPUTS = ("e", "ed", "position")
#: Per-element inputs that every elastic kernel takes, as arrays of the System.
STANDARD_INPUTS = ("length", "youngs_modulus", "area", "second_moment")


def _straight(beam: Beam, count: int) -> np.ndarray:
    return np.zeros(count)


def _reference(beam: Beam, count: int) -> np.ndarray:
    """The stress-free coordinates e0 = [r, r'] at both ends of each of the beam's elements."""
    nodes = beam.reference_nodes()
    return np.c_[nodes[:-1], nodes[1:]]


#: Extra inputs that come from the geometry of the elements, not from beam parameters:
#: name -> (beam, number of its elements) -> values, one row per element.
GEOMETRIC_INPUTS: dict[str, Callable[[Beam, int], np.ndarray]] = {
    # 1/m, of the stress-free reference shape: user formulations run on straight beams only
    # (Model.validate), the curved ones take "reference"
    "reference_curvature": _straight,
    "reference": _reference,  # the curved-reference variants' e0 of each element
}


def input_names(kernel: Any) -> tuple[str, ...]:
    """The per-element inputs of a kernel after its state inputs, in signature order."""
    return tuple(
        name
        for name, role, _, _ in kernel.signature
        if role == "input" and name not in STATE_INPUTS
    )


def extra_input_names(kernel: Any) -> tuple[str, ...]:
    """The kernel's extra per-element inputs (after the standard ones), in signature order."""
    return tuple(name for name in input_names(kernel) if name not in STANDARD_INPUTS)


def module_extra_inputs(module: Any) -> tuple[str, ...]:
    """Every extra per-element input of a module's kernels, in order of first appearance."""
    names: dict[str, None] = {}
    for kernel in module.kernels.values():
        names.update(dict.fromkeys(extra_input_names(kernel)))
    return tuple(names)


def group_inputs(
    beams: Sequence[Beam], counts: Sequence[int], names: Sequence[str], units: dict[str, str]
) -> dict[str, np.ndarray]:
    """The extra inputs `names` of a group's elements: `counts[b]` elements of `beams[b]`, in
    order. A name is a geometric input or a parameter, which every beam must give (units: the
    parameters' units, for the messages); a beam that gives a parameter no kernel takes is
    refused too."""
    parameters = [n for n in names if n not in GEOMETRIC_INPUTS]
    for beam in beams:
        given = dict(beam.parameters)
        unknown = sorted(set(given) - set(parameters))
        if unknown:
            takes = ", ".join(parameters) or "none"
            raise ModelError(
                f"beam {beam.name!r}: unknown parameter {unknown[0]!r}; its element formulation "
                f"takes: {takes}",
                ("beams", beam.name, "parameters"),
            )
        for name in parameters:
            if name not in given:
                unit = f" ({units[name]})" if units.get(name) else ""
                raise ModelError(
                    f"beam {beam.name!r}: missing parameter {name!r}{unit} of its element formulation",
                    ("beams", beam.name, "parameters"),
                )
    inputs = {}
    for name in names:
        if name in GEOMETRIC_INPUTS:
            parts = [GEOMETRIC_INPUTS[name](b, c) for b, c in zip(beams, counts, strict=True)]
        else:
            parts = [
                np.full(c, dict(b.parameters)[name]) for b, c in zip(beams, counts, strict=True)
            ]
        inputs[name] = np.ascontiguousarray(np.concatenate(parts), dtype=float)
    return inputs


def kernel_inputs(
    system: Any, group: Any, kernel: Any, rows: np.ndarray | None = None, repeat: int = 1
) -> list[np.ndarray]:
    """The per-element inputs of `kernel` (after its state inputs) for a group's elements.

    rows: indices into the group's elements (default: all of them, in order); repeat: the
    selection repeated that many times, sample-major, for many states in one call. The inputs
    of all the elements are built once per group and kernel (``group.call_inputs``); the
    callers only read them.
    """
    if rows is None and repeat == 1:  # every force call: built once per group and kernel
        cached = group.call_inputs.get(kernel.name)
        if cached is None:
            cached = group.call_inputs[kernel.name] = _inputs(system, group, kernel, None)
        return cached
    select = np.arange(len(group.elements)) if rows is None else np.asarray(rows, dtype=np.intp)
    if repeat != 1:
        select = np.tile(select, repeat)
    return _inputs(system, group, kernel, select)


def _inputs(system: Any, group: Any, kernel: Any, select: np.ndarray | None) -> list[np.ndarray]:
    arrays = []
    for name in input_names(kernel):
        if name in STANDARD_INPUTS:
            values = getattr(system, name)[group.elements]
        elif name in group.inputs:
            values = group.inputs[name]
        else:
            raise KeyError(f"{kernel.name} of {group.module.name} needs the input {name!r}")
        arrays.append(np.ascontiguousarray(values if select is None else values[select]))
    return arrays
