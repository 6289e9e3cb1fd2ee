"""Machines on the beams, assembled: damping, bodies, motors, follower and distributed loads.

A System builds a :class:`Machines` only when its model uses one of them, so a model without
them runs exactly the kernels it ran before. The forces split by what they depend on:

- ``configuration(q, t)``: follower and distributed loads, the bodies' gravity, torque motors
  and servo springs, part of f(q, t) (static, modal and dynamic analyses);
- ``dynamic(q, v, a, t)``: material and mass-proportional damping, servo dampers and the
  bodies' inertia, which the dynamics core adds to M a + f(q, t) (c_a, c_v, c_q blocks).

Every generalized force comes from a generated kernel with its Jacobians.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import kernels as kernel_modules
from .bodies import Bodies
from .damping import MaterialDamping
from .line_loads import LineLoads
from .model import N_DOF, Load, Model
from .motors import Motors


def load_energy_scale(load: Load, model: Model, length: float) -> float:
    """A load's work over the longest beam's length (J): the divergence monitor's floor."""
    if load.type == "moment":
        return abs(load.value)
    magnitude = float(np.hypot(*load.value)) * length
    return magnitude * model.beam(load.beam).length if load.type == "distributed" else magnitude


class Machines:
    """The machine forces of one System (see the module docstring)."""

    def __init__(self, system: Any, backend: str = "auto") -> None:
        self.system = system
        model = system.model
        self.kernels = kernel_modules.load_machines(backend)
        self.line_loads = (
            LineLoads(system, self.kernels)
            if any(ld.type in ("follower", "distributed") for ld in model.loads)
            else None
        )
        damping = MaterialDamping(system, backend)
        self.damping = damping if damping.active else None
        self.bodies = Bodies(system, self.kernels) if model.bodies else None
        self.motors = Motors(system, self.kernels) if model.motors else None
        self.pair_dofs = None if self.motors is None else self.motors.pair_dofs

    @property
    def rigid_inertia(self) -> bool:
        """True when the mass matrix depends on the configuration (bodies with an offset or a
        rotary inertia)."""
        return self.bodies is not None and self.bodies.rigid

    @property
    def has_configuration(self) -> bool:
        """True when some machine force depends on the configuration alone (loads, body
        gravity, motors)."""
        return self.line_loads is not None or self.bodies is not None or self.motors is not None

    @property
    def dissipative(self) -> bool:
        return self.damping is not None or any(
            m.servo and m.damping > 0 for m in self.system.model.motors
        )

    def _blocks(self) -> np.ndarray:
        return np.zeros((self.system.n_elements, N_DOF, N_DOF))

    def configuration(
        self,
        q: np.ndarray,
        t: float,
        load_factor: float | None,
        factors: np.ndarray,
        gravity_factor: float,
        jacobian: bool,
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Contribution to f(q, t) at full coordinates q (loads with a minus sign), the element
        blocks of its derivative in q and the servos' pair blocks. Sample rows of q with times
        t, load factors (or None), factors (samples, loads) and gravity factors (samples,)
        give a force per sample (not jacobian)."""
        system = self.system
        total = np.zeros((*q.shape[:-1], system.n_full))
        blocks = self._blocks() if jacobian else None
        pairs = None
        if self.line_loads is not None:
            force, matrix = self.line_loads.applied(q, factors, jacobian)
            total -= force
            if jacobian:
                blocks -= matrix
        gravity = system.model.gravity
        weighs = np.any(gravity_factor) if np.ndim(gravity_factor) else gravity_factor != 0.0
        if self.bodies is not None and gravity != (0.0, 0.0) and weighs:
            g = (gravity_factor * gravity[0], gravity_factor * gravity[1])
            force, matrix = self.bodies.gravity_forces(q, g, jacobian)
            total -= force
            if jacobian:
                np.add.at(blocks, self.bodies.elements, -matrix)
        if self.motors is not None:
            force, matrix, pairs = self.motors.configuration(q, t, load_factor, jacobian)
            total += force
            if jacobian:
                blocks += matrix
        return total, blocks, pairs

    def dynamic(
        self,
        q: np.ndarray,
        v: np.ndarray,
        a: np.ndarray | None,
        t: float,
        coefficients: tuple[float, float, float] | None,
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Velocity- and acceleration-dependent forces at full (q, v, a): damping, servo
        dampers and, unless a is None, the bodies' inertia; with (c_a, c_v, c_q), the element
        blocks c_a dF/da + c_v dF/dv + c_q dF/dq and the pair blocks. Sample rows of (q, v,
        a) at times t give a force per sample (no coefficients)."""
        system = self.system
        total = np.zeros((*q.shape[:-1], system.n_full))
        blocks = self._blocks() if coefficients else None
        pairs = None
        c_vq = None if coefficients is None else coefficients[1:]
        if self.damping is not None:
            force, matrix = self.damping.forces(q, v, c_vq)
            total += force
            if coefficients:
                blocks += matrix
        if self.motors is not None:
            force, matrix, pairs = self.motors.dampers(q, v, t, c_vq)
            total += force
            if coefficients:
                blocks += matrix
        if self.bodies is not None:
            alpha = system.model.mass_damping
            if a is None:  # the bodies' mass damping alone: alpha M_b v
                mass = self.bodies.mass_blocks(q)
                rows = np.einsum("...bij,...bj->...bi", mass, v[..., self.bodies.dofs])
                total += alpha * system.scatter(rows, self.bodies.dofs)
            else:
                force, matrix = self.bodies.inertia_forces(q, v, a, alpha, coefficients)
                total += force
                if coefficients:
                    np.add.at(blocks, self.bodies.elements, matrix)
        return total, blocks, pairs

    def mass_blocks(self, q: np.ndarray) -> np.ndarray | None:
        """Element blocks of the bodies' mass matrices at full q (None without bodies);
        (samples, n_elements, 8, 8) of sample rows."""
        if self.bodies is None:
            return None
        if q.ndim == 1:
            blocks = self._blocks()
            np.add.at(blocks, self.bodies.elements, self.bodies.mass_blocks(q))
            return blocks
        blocks = np.zeros((len(q), self.system.n_elements, N_DOF, N_DOF))
        np.add.at(blocks, (slice(None), self.bodies.elements), self.bodies.mass_blocks(q))
        return blocks

    def body_energies(self, q: np.ndarray, v: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """(kinetic, gravity) energy of the bodies for sample rows of full (q, v)."""
        if self.bodies is None:
            return np.zeros(len(q)), np.zeros(len(q))
        states = self.bodies.states(q, v)
        return states[:, :, 0].sum(axis=1), states[:, :, 1].sum(axis=1)
