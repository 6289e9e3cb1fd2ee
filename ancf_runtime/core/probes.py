"""Probes and energies, evaluated from stored states in one vectorized kernel call each."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .element_inputs import kernel_inputs
from .model import MAX_NAME_LENGTH, N_DOF, Point

if TYPE_CHECKING:
    from .system import System

PROBE_TYPES = {
    # type: (components, unit)
    "position": (("x", "y"), "m"),
    "velocity": (("vx", "vy"), "m/s"),
    "slope_angle": (("angle",), "rad"),
    "axial_strain": (("strain",), "-"),
    "curvature": (("curvature",), "1/m"),
    "normal_force": (("N",), "N"),
    "bending_moment": (("M",), "N m"),
    "deflection": (("u1", "u2"), "m"),
    "motor_angle": (("angle",), "rad"),
    "motor_torque": (("torque",), "N m"),
}
#: Probes of a motor (Probe.motor names it) rather than of a beam point.
MOTOR_PROBES = ("motor_angle", "motor_torque")
ENERGY_NAMES = ("kinetic", "axial", "bending", "gravity", "external", "dissipated", "total")
_SECTION_INDEX = {"axial_strain": 0, "curvature": 1, "normal_force": 2, "bending_moment": 3}
_MAX_ROWS = 1 << 17  # rows per kernel call when evaluating many samples


@dataclass(frozen=True)
class Probe:
    """A quantity at a beam point, sampled with the results.

    `deflection` is the paper's [u1, u2] = A(theta)^T (r(at) - r(frame)) - [s_at - s_frame, 0],
    with theta the slope angle at `frame` (default: the start of the beam of `at`); on a curved
    beam the subtracted offset is the reference's own, A(theta0)^T (r0(at) - r0(frame)).
    `motor_angle` and `motor_torque` take the name of a motor instead of a point: its
    relative angle (rad) and the torque it applies to its point `at` (N m).
    """

    name: str
    type: str
    at: Point | None
    frame: Point | None = None
    motor: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not 0 < len(self.name) <= MAX_NAME_LENGTH:
            raise ValueError(
                f"probe name {str(self.name)[:20]!r} must have 1 to {MAX_NAME_LENGTH} characters"
            )
        if self.type not in PROBE_TYPES:
            raise ValueError(
                f"probe {self.name!r}: unknown type {self.type!r}; allowed: {', '.join(PROBE_TYPES)}"
            )
        if self.frame is not None and self.type != "deflection":
            raise ValueError(f"probe {self.name!r}: only a deflection probe takes a frame")
        if (self.type in MOTOR_PROBES) != (self.motor is not None):
            raise ValueError(
                f"probe {self.name!r}: motor_angle and motor_torque probes, and only they, name a motor"
            )
        if (self.at is None) != (self.type in MOTOR_PROBES):
            raise ValueError(f"probe {self.name!r}: a {self.type} probe needs a point `at`")

    @property
    def where(self) -> str:
        """What the probe is taken at, for people: 'arm@0.9' (m) or 'motor elbow'."""
        return f"motor {self.motor}" if self.motor is not None else str(self.at)

    @property
    def components(self) -> tuple[str, ...]:
        return PROBE_TYPES[self.type][0]

    @property
    def unit(self) -> str:
        return PROBE_TYPES[self.type][1]


def checked_probes(probes: tuple[Probe, ...] | list[Probe]) -> tuple[Probe, ...]:
    """The probes of a run; ValueError for a duplicate name (one probe's data would be lost)."""
    seen: set[str] = set()
    for probe in probes:
        if not isinstance(probe, Probe):
            raise ValueError(f"probes are Probe(name, type, at) objects, got {probe!r:.60}")
        if probe.name in seen:
            raise ValueError(f"duplicate probe name {probe.name!r}: each probe needs its own name")
        seen.add(probe.name)
    return tuple(probes)


def sample_chunks(n_samples: int, per_sample: int):
    """Slices of the samples, so that one kernel call gets at most about 131,000 rows."""
    step = max(1, _MAX_ROWS // max(per_sample, 1))
    for start in range(0, n_samples, step):
        yield slice(start, min(start + step, n_samples))


def point_states(system: System, q: np.ndarray, point: Point) -> np.ndarray:
    """[x, y, x', y'] of a point for every sample row of full coordinates q (or their rates)."""
    location = system.locate(point)
    rows = np.ascontiguousarray(q[:, system.element_dofs[location.element]])
    out = np.zeros((len(rows), 4))
    n = len(rows)
    system.common.point_state(
        rows, np.full(n, location.position), np.full(n, system.length[location.element]), out
    )
    return out


def section_values(system: System, q: np.ndarray, point: Point) -> np.ndarray:
    """[axial strain, curvature, N, M] of a point for every sample row of q."""
    location = system.locate(point)
    k = location.element
    group = next(g for g in system.groups if k in g.elements)
    rows = np.ascontiguousarray(q[:, system.element_dofs[k]])
    n = len(rows)
    out = np.zeros((n, 4))
    kernel = group.module.section_at
    at = np.searchsorted(group.elements, k)  # the element's row in its group
    kernel(rows, np.full(n, location.position), *kernel_inputs(system, group, kernel, [at], n), out)
    return out


def evaluate_probe(
    system: System,
    probe: Probe,
    q: np.ndarray,
    qd: np.ndarray | None,
    time: np.ndarray | None = None,
) -> np.ndarray:
    """Samples of one probe, shaped (n_samples, components); motor torques need the times."""
    if probe.type in MOTOR_PROBES:
        system.model.motor(probe.motor)
        motors = system.machines.motors
        if probe.type == "motor_angle":
            return motors.relative_angle(probe.motor, q)[:, None]
        times = np.zeros(len(q)) if time is None else np.asarray(time, float)
        return motors.torque(probe.motor, times, q, qd)[:, None]
    if probe.type == "position":
        return point_states(system, q, probe.at)[:, :2]
    if probe.type == "velocity":
        if qd is None:
            raise ValueError(f"probe {probe.name!r}: velocity needs a dynamic analysis")
        return point_states(system, qd, probe.at)[:, :2]
    if probe.type == "slope_angle":
        state = point_states(system, q, probe.at)
        return np.unwrap(np.arctan2(state[:, 3], state[:, 2]))[:, None]
    if probe.type == "deflection":
        frame = probe.frame or system.model.beam(probe.at.beam).start_point
        tip, base = point_states(system, q, probe.at), point_states(system, q, frame)
        theta = np.arctan2(base[:, 3], base[:, 2])
        dx, dy = tip[:, 0] - base[:, 0], tip[:, 1] - base[:, 1]
        c, s = np.cos(theta), np.sin(theta)
        model = system.model
        if model.beam(probe.at.beam).curved or model.beam(frame.beam).curved:
            # the reference's own offset in the frame's reference slope (a curved reference)
            tip0, base0 = (
                point_states(system, system.q_reference[None, :], p)[0] for p in (probe.at, frame)
            )
            theta0 = np.arctan2(base0[3], base0[2])
            d0 = tip0[:2] - base0[:2]
            offset = (
                np.cos(theta0) * d0[0] + np.sin(theta0) * d0[1],
                -np.sin(theta0) * d0[0] + np.cos(theta0) * d0[1],
            )
            return np.c_[c * dx + s * dy - offset[0], -s * dx + c * dy - offset[1]]
        reference = probe.at.arc_length - frame.arc_length if frame.beam == probe.at.beam else 0.0
        return np.c_[c * dx + s * dy - reference, -s * dx + c * dy]
    return section_values(system, q, probe.at)[:, [_SECTION_INDEX[probe.type]]]


def energies(system: System, q: np.ndarray, qd: np.ndarray | None) -> dict[str, np.ndarray]:
    """Kinetic, axial, bending and gravity energy of every sample (J), bodies included; zero
    gravity at y = 0."""
    n_samples, ne = len(q), system.n_elements
    result = {name: np.zeros(n_samples) for name in ("kinetic", "axial", "bending", "gravity")}
    gx, gy = system.model.gravity
    for chunk in sample_chunks(n_samples, ne):
        m = chunk.stop - chunk.start
        rows = np.ascontiguousarray(q[chunk][:, system.element_dofs].reshape(m * ne, N_DOF))
        length, density, area = (
            np.tile(a, m) for a in (system.length, system.density, system.area)
        )
        elastic = np.zeros((m * ne, 2))
        for group in system.groups:
            kernel = group.module.elastic_energy
            inputs = kernel_inputs(system, group, kernel, repeat=m)
            if len(system.groups) == 1:  # all the elements, in order: the rows as they are
                kernel(rows, *inputs, elastic)
                continue
            index = (np.arange(m)[:, None] * ne + group.elements[None, :]).ravel()
            out = np.zeros((len(index), 2))
            kernel(np.ascontiguousarray(rows[index]), *inputs, out)
            elastic[index] = out
        result["axial"][chunk] = elastic[:, 0].reshape(m, ne).sum(axis=1)
        result["bending"][chunk] = elastic[:, 1].reshape(m, ne).sum(axis=1)
        scalar = np.zeros(m * ne)
        system.common.gravity_energy(
            rows, length, density, area, np.full(m * ne, gx), np.full(m * ne, gy), scalar
        )
        result["gravity"][chunk] = scalar.reshape(m, ne).sum(axis=1)
        if qd is not None:
            rates = np.ascontiguousarray(qd[chunk][:, system.element_dofs].reshape(m * ne, N_DOF))
            system.common.kinetic_energy(rates, length, density, area, scalar)
            result["kinetic"][chunk] = scalar.reshape(m, ne).sum(axis=1)
    if system.machines is not None and system.machines.bodies is not None:
        kinetic, gravity = system.machines.body_energies(q, qd)
        result["gravity"] += gravity
        if qd is not None:
            result["kinetic"] += kinetic
    return result
