"""The ANCF model's part of the C stepper's create(): packed once per System and library.

Everything here depends only on the System (its coordinates, elements, loads, machines and
driven clamps), on the Plan (the coordinate map, the constant offsets, the band) and on the
library's layout, never on the options or the initial state; so it is built on a System's
first C run and kept on the System (System.derived, keyed on System.model_state()). A later
run on the same System passes the same arrays, hence runs the same numbers; create() only
reads them and copies what it keeps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.element_inputs import extra_input_names
from ...core.system import System
from .frames import frame_data
from .library import CArrays, Plan
from .machines import Packer


@dataclass(frozen=True)
class ModelArrays:
    """The model's config entries, arrays (before q0), params and trailing arrays of create()."""

    config: dict[str, int]
    arrays: CArrays
    params: dict[str, float]
    trailing: CArrays


def extra_rows(system: System) -> np.ndarray:
    """The C engine's extra array of the one element group: a row per element of every extra
    input of its force kernel, in signature order (stepper_model.h)."""
    group = system.groups[0]
    names = extra_input_names(group.module.elastic_force)
    if not names:  # the shipped formulations: the same empty rows without the stacking
        return np.zeros((system.n_elements, 0))
    columns = [group.inputs[name].reshape(system.n_elements, -1) for name in names]
    return np.ascontiguousarray(np.hstack([np.zeros((system.n_elements, 0)), *columns]))


def packed_model(system: System, plan: Plan) -> ModelArrays:
    """The ANCF model's create() arrays of a System on a plan's library, packed on the
    System's first C run and reused after (see the module docstring)."""
    key = (plan.library, system.model_state())
    return system.derived("cengine.model_arrays", key, lambda: _pack(system, plan))


def _pack(system: System, plan: Plan) -> ModelArrays:
    library = plan.library
    packer = Packer(system, library.layout)
    point_loads = packer.point_loads()
    machine_config, kernels, machine_data = packer.machines()
    full_vectors = [system.gravity_force, *(v for v, _ in point_loads)]
    frames = np.zeros(1)
    if system.rotating:  # the driven clamps' rotated nodes, their profiles after the rest
        frames, reduced = frame_data(
            system, plan.full_map, full_vectors, packer.profile, library.layout["frame"]
        )
    profiles = packer.profiles()
    extra = extra_rows(system)
    config = {
        "elements": system.n_elements,
        "kl": plan.bandwidth,
        "ku": plan.bandwidth,
        "loads": len(point_loads),
        "extras": extra.shape[1],
        "profile_values": len(profiles),
        **machine_config,
        "frames": len(system.frames.profiles) if system.rotating else 0,
    }
    gravity = (
        system.reduce(system.gravity_force)
        if system.model.gravity != (0.0, 0.0)
        else np.zeros(system.n)
    )
    applied = np.vstack([gravity, *(system.reduce(v) for v, _ in point_loads)])
    if system.rotating:  # the reduced vectors without the rotated pairs (frame_data)
        if system.model.gravity == (0.0, 0.0):
            reduced[0] = np.zeros(system.n)
        applied = np.vstack(reduced)
    arrays = {
        "map": np.ascontiguousarray(plan.full_map[system.element_dofs], dtype=np.int64),
        "offset": np.ascontiguousarray(plan.offset[system.element_dofs], dtype=float),
        "length": system.length,
        "youngs_modulus": system.youngs_modulus,
        "area": system.area,
        "second_moment": system.second_moment,
        "extra": extra,
        "mass": np.ascontiguousarray(system.element_mass, dtype=float),
        "applied": np.ascontiguousarray(applied, dtype=float),
        "profiles": profiles,
    }
    trailing = {"kernels": kernels, "machine_data": machine_data, "frames": frames}
    params = {
        "mass_damping": system.model.mass_damping,
        "gravity_x": system.model.gravity[0],
        "gravity_y": system.model.gravity[1],
    }
    return ModelArrays(config, CArrays(arrays), params, CArrays(trailing))
