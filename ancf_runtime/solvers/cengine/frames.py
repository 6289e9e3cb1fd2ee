"""Driven clamps in the C engine: the frames array of the rotated nodes (stepper_frames.h).

The C stepper turns each driven clamp's node with its drive as the Python loop does
(core/frames.py). Its applied vectors leave the nodes' slope pairs out; the frames array holds
them in full coordinates, and the C turns them with R(theta(t))^T.
"""

from __future__ import annotations

import numpy as np

from ...core.model import Rotation
from ...core.profiles import Function, Profile, SpinUp
from ...core.system import System


def c_profile(profile: Profile) -> Profile:
    """The C engine's profile of a driven clamp's angle: the rate form Rotation (theta = w t,
    or Kane's spin-up) is the spin-up profile of the same rate and duration."""
    if isinstance(profile, Rotation):
        duration = profile.ramp_time if profile.profile == "spin-up" else 0.0
        return SpinUp(rate=profile.angular_velocity, duration=duration)
    return profile


def _elements(system: System, dof: int) -> list[tuple[int, int]]:
    """(element, local index 2 or 6) of the elements that hold a slope dof."""
    k, p = np.nonzero(system.element_dofs == dof)
    return [(int(a), int(b)) for a, b in zip(k, p, strict=True)]


def held_elements(system: System) -> set[int]:
    """The elements that hold a rotated node."""
    if system.frames is None:
        return set()
    return {k for dx, _ in system.frames.dofs for k, _ in _elements(system, int(dx))}


def unsupported(system: System) -> str:
    """Why the C engine cannot run this model's driven clamps ("" when it can)."""
    if system.frames is None:
        return ""
    if any(isinstance(p, Function) for p in system.frames.profiles):
        return "a driven clamp's angle is a Python callable, which the C engine cannot call"
    model = system.model
    if model.mass_damping:
        return "mass-proportional damping with a driven clamp runs in the Python loop"
    held = held_elements(system)
    beams = {model.beams[int(system.element_beam[k])].name for k in held}
    points = [b.at for b in model.bodies]
    points += [p for m in model.motors for p in (m.at, m.base) if p is not None]
    points += [ld.at for ld in model.loads if ld.at is not None and ld.type != "distributed"]
    near = any(system.locate(p).element in held for p in points)
    near = near or any(ld.type == "distributed" and ld.beam in beams for ld in model.loads)  # type: ignore[attr-defined]
    near = near or any(b.damping is not None and b.name in beams for b in model.beams)
    if near:
        return (
            "a load, motor, body or damping acts on an element of a driven clamp's node "
            "(the C engine turns that node only for the beams' forces and inertia)"
        )
    return ""


def frame_data(
    system: System,
    full_map: np.ndarray,
    vectors: list[np.ndarray],
    profile_index,
    fields: tuple[str, ...],
) -> tuple[np.ndarray, list[np.ndarray]]:
    """(frames array, reduced applied vectors without the nodes' pairs) of the rotated
    nodes; vectors: the full applied vectors (gravity, then the point loads);
    profile_index(profile) -> its record in the profiles array; fields: the library's
    names of a record (its layout "frame"), which the record follows."""
    frames = system.frames
    records, pairs = [], []
    pair_dofs = frames.dofs.ravel()
    for (dx, dy), profile in zip(frames.dofs, frames.profiles, strict=True):
        held = [*_elements(system, int(dx)), (-1, -1)]
        (ka, pa), (kb, pb) = held[0], held[1]
        values = {
            "profile": profile_index(c_profile(profile)),
            "row_x": full_map[dx],
            "row_y": full_map[dy],
            "element_a": ka,
            "local_a": pa,
            "element_b": kb,
            "local_b": pb,
        }
        records.append([values[name] for name in fields])
        pairs.extend(v[[dx, dy]] for v in vectors)
    reduced = []
    for v in vectors:
        rest = v.copy()
        rest[pair_dofs] = 0.0
        reduced.append(system.DT @ rest)
    data = np.r_[np.ravel(records), np.ravel(pairs) if pairs else np.zeros(0)]
    return np.ascontiguousarray(data, dtype=float), reduced
