"""ANCF systems with machines as a DynamicProblem: damping, bodies and servo dampers.

r = M a + f(q, t) + F(q, v, a, t), where F holds the velocity- and acceleration-dependent
forces of :class:`~ancf_runtime.core.machines.Machines` (material and mass-proportional
damping, servo dampers, the bodies' inertia M_b(q) a + h(q, v)); the configuration forces
(follower and distributed loads, body gravity, torque motors, servo springs) are in f(q, t)
already. The iteration matrix is c_a (M + M_b) + c_v C + c_q (K + dF/dq).

The energy-conserving scheme evaluates F at the midpoint (q_m, v_m = (q1 - q0)/h,
a_m = (v1 - v0)/h, t_m). Its damping then dissipates exactly Delta q . F_d(q_m, v_m), the work
the driver sums for it (work_rule "midpoint"), so T + U + U_g - W + W_d stays at its initial
value to the Newton tolerance with damping too. With configuration-dependent inertia (a body
with an offset or a rotary inertia) the midpoint rule is no discrete gradient of the kinetic
energy: the scheme stays second order and symmetric, and the energy error is O(h^2), bounded
for periodic motion, but no longer zero. Point masses (no offset, no inertia) have a constant
mass matrix and keep the exact balance.
"""

from __future__ import annotations

import numpy as np

from ...core.initial_state import InitialState
from ...core.system import System
from .problem import AncfProblem


def ancf_problem(system: System, start: InitialState | None = None) -> AncfProblem:
    """The DynamicProblem of an ANCF system (from `start`, or the reference): with machines
    when its model has them."""
    if system.machines is None:
        return AncfProblem(system, start)
    return MachineProblem(system, start)


class MachineProblem(AncfProblem):
    """An AncfProblem with the dynamic forces of the system's machines."""

    def __init__(self, system: System, start: InitialState | None = None) -> None:
        super().__init__(system, start)
        self.machines = system.machines
        model = system.model
        self._has_applied = bool(model.loads or model.motors)
        self._constant_mass = not self.machines.rigid_inertia
        self._total_mass_lu = None

    # ------------------------------------------------------------------ states
    def full_acceleration(
        self, q: np.ndarray, v: np.ndarray, a: np.ndarray, t: float
    ) -> np.ndarray:
        """q'' = T D a + 2 T' D v + T'' qt (T = I without driven clamps)."""
        system = self.system
        full = system.D @ a
        if system.rotating:
            full = system.frames.to_full(full, t) + system.frame_acceleration(q, v, t)
        return full

    @property
    def energy_floor(self) -> float:
        floor = super().energy_floor
        model = self.system.model
        length = max(beam.length for beam in model.beams)
        gravity = float(np.hypot(*model.gravity))
        bodies = sum(b.mass for b in model.bodies) * gravity * length
        torques = sum(
            abs(m.torque.settled or m.torque.evaluate(0.0)[0]) for m in model.motors if not m.servo
        )
        return floor + 1e-2 * (bodies + torques)

    # ------------------------------------------------------------------ equations of motion
    def _dynamic(self, q, v, a, t, coefficients):
        q_full, v_full = self.full(q, v, t)
        a_full = None if a is None else self.full_acceleration(q, v, a, t)
        return self.machines.dynamic(q_full, v_full, a_full, t, coefficients)

    def residual(self, q, v, a, t, coefficients, stats):
        r, storage = super().residual(q, v, a, t, coefficients, stats)
        force, blocks, pairs = self._dynamic(q, v, a, t, coefficients)
        r = r + self.system.reduce(force, t)
        if coefficients is not None:
            storage = storage + self.system.assemble_matrix(blocks, None, pairs, t)
        return r, storage

    def total_mass(self, q: np.ndarray, t: float) -> np.ndarray:
        """Storage of M + M_b(q) (the bodies' mass matrices at q)."""
        mass_storage = self.system.mass_at(t)[1]
        blocks = self.machines.mass_blocks(self.system.expand(q, t))
        if blocks is None:
            return mass_storage
        return mass_storage + self.system.assemble_matrix(blocks, t=t)

    def acceleration(self, q, v, t, stats):
        """The a of M(q) a + f + F(q, v, 0) = 0 (F is linear in a with slope M_b(q))."""
        system = self.system
        f, _ = self.forces(q, t, False, stats)
        force, _, _ = self._dynamic(q, v, np.zeros(self.n), t, None)
        f = f + system.reduce(force, t)
        if system.rotating:  # the frames turn the mass matrix with time
            f = f + self.frame_force(q, v, t)
            stats.factorizations += 1
            return -self.layout.solve(self.layout.factor(self.total_mass(q, t)), f)
        lu = self.mass_lu(stats)  # the beams' LU (the C engine's at creation, too)
        if self.machines.bodies is not None and self._constant_mass:
            if self._total_mass_lu is None:
                self._total_mass_lu = self.layout.factor(self.total_mass(q, t))
                stats.factorizations += 1
            lu = self._total_mass_lu
        elif self.machines.bodies is not None:
            lu = self.layout.factor(self.total_mass(q, t))
            stats.factorizations += 1
        return -self.layout.solve(lu, f)

    def acceleration_jacobian(self, q, v, t, stats) -> np.ndarray:
        """d(q', v')/d(q, v) = [[0, I], [-M^-1 (K + dF/dq), -M^-1 dF/dv]] (dense, for Radau),
        with M = M + M_b(q) at q; the derivative of M_b(q) is left out (the Jacobian only
        drives Radau's Newton iterations, not its accuracy)."""
        n = self.n
        a = self.acceleration(q, v, t, stats)
        _, stiffness = self.residual(q, v, a, t, (0.0, 0.0, 1.0), stats)
        _, damping = self.residual(q, v, a, t, (0.0, 1.0, 0.0), stats)
        lu = self.layout.factor(self.total_mass(q, t))
        stats.factorizations += 1
        jacobian = np.zeros((2 * n, 2 * n))
        jacobian[:n, n:] = np.eye(n)
        for rows, storage in ((slice(0, n), stiffness), (slice(n, 2 * n), damping)):
            dense = self.layout.to_sparse(storage).toarray()
            jacobian[n:, rows] = -self.layout.solve(lu, dense)
        return jacobian

    @property
    def mass(self):
        """The reduced mass matrix at the initial state, bodies included (stability metric)."""
        q0, _ = self.initial_state()
        return self.layout.to_sparse(self.total_mass(q0, 0.0)).tocsr()

    # ------------------------------------------------------------------ energy-conserving
    def energy_residual(self, q0, v0, q1, t, h, want_matrix, stats):
        """The midpoint step equations with the machines at the midpoint (module docstring)."""
        r, storage = super().energy_residual(q0, v0, q1, t, h, want_matrix, stats)
        system = self.system
        t_mid = t + 0.5 * h
        q_mid, v_mid = 0.5 * (q0 + q1), (q1 - q0) / h
        a_mid = (2.0 / (h * h)) * (q1 - q0 - h * v0)
        # the configuration forces at the midpoint (the base evaluates elastic and applied)
        force, blocks, pairs = 0.0, 0.0, None
        if self.machines.has_configuration:
            q_full = system.expand(q_mid, t_mid)
            factors = system.load_factors(t_mid)
            force, blocks, pairs = self.machines.configuration(
                q_full, t_mid, None, factors, 1.0, want_matrix
            )
        coefficients = (4.0 / (h * h), 2.0 / h, 1.0) if want_matrix else None
        dynamic, d_blocks, d_pairs = self._dynamic(q_mid, v_mid, a_mid, t_mid, coefficients)
        r = r + 2.0 * system.reduce(force + dynamic, t_mid)
        if want_matrix:
            pairs = _sum(pairs, d_pairs)
            storage = storage + system.assemble_matrix(blocks + d_blocks, None, pairs, t_mid)
        return r, storage

    # ------------------------------------------------------------------ energies and work
    def applied_work(self, q0, t0, q1, t1):
        """Work of the applied loads, motors and servo springs over a step (trapezoidal)."""
        work = super().applied_work(q0, t0, q1, t1)
        if not self.machines.has_configuration:
            return work
        system = self.system
        a0, a1 = system.expand(q0, t0), system.expand(q1, t1)
        f0, _, _ = self.machines.configuration(a0, t0, None, system.load_factors(t0), 0.0, False)
        f1, _, _ = self.machines.configuration(a1, t1, None, system.load_factors(t1), 0.0, False)
        return work - 0.5 * float((f0 + f1) @ (a1 - a0))

    def dissipated_work(self, q0, v0, q1, v1, t0, t1, rule: str) -> float:
        """Work of the damping forces (material, mass-proportional, servo dampers) over a
        step: trapezoidal over its ends, or at the midpoint (energy-conserving)."""
        if not self.machines.dissipative:
            return 0.0
        system = self.system
        if rule == "midpoint":
            h = t1 - t0
            t_mid = 0.5 * (t0 + t1)
            q_mid, v_mid = 0.5 * (q0 + q1), (q1 - q0) / h
            force, _, _ = self._dynamic(q_mid, v_mid, None, t_mid, None)
            return float(force @ (system.expand(q1, t1) - system.expand(q0, t0)))
        total = 0.0
        for q, v, t in ((q0, v0, t0), (q1, v1, t1)):
            force, _, _ = self._dynamic(q, v, None, t, None)
            total += float(force @ system.expand_rate(v, t, q))
        return 0.5 * (t1 - t0) * total


def _sum(a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return b
    return a if b is None else a + b
