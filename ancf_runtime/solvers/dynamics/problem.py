"""What a time integrator integrates: M(q) a + f(q, v, t) = 0 in independent coordinates.

Every model that the dynamics core runs (ANCF beams here, the floating-frame beam in
:mod:`ancf_runtime.floating_frame`) is a :class:`DynamicProblem`. The steppers ask it for

- ``residual(q, v, a, t, coefficients)``: r = M(q) a + f(q, v, t) and, when coefficients
  (c_a, c_v, c_q) are given, the iteration matrix c_a dr/da + c_v dr/dv + c_q dr/dq in the
  storage of ``layout`` (dense, banded or sparse; LU, never Cholesky);
- ``acceleration(q, v, t)``: the a that makes r zero (explicit methods, the first step);
- ``energy_residual(...)``: the step equations of the energy-conserving scheme in the unknown
  q1 (with v1 = 2 (q1 - q0)/h - v0), whose discrete gradient is the model's physics: in
  M (v1 - v0)/h for a constant mass (ANCF), in momenta (p1 - p0)/h for a configuration-dependent
  one (the floating frame);
- ``energies(q, v, t)`` and ``check(q, v, t)``: what the divergence monitor watches.

The stepper logic (generalized-alpha, the energy-conserving midpoint rule, RK4, Dormand-Prince,
Radau, Newton, error control) is written once, against this interface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ...core.element_inputs import kernel_inputs
from ...core.initial_state import InitialState
from ...core.linalg import Factorization, MatrixLayout
from ...core.machines import load_energy_scale
from ...core.model import N_DOF
from ...core.probes import energies
from ...core.results import SolverStats
from ...core.system import System
from ..stability import state_scales

#: A slope |r'| beyond this (a stretch of 900 %) is no physical beam: the integration diverged.
STRETCH_LIMIT = 10.0
#: The divergence monitor ignores energy changes below this fraction of the model's
#: characteristic energy (see AncfProblem.energy_floor).
ENERGY_FLOOR = 1e-2


@dataclass(frozen=True)
class EnergyState:
    """The mechanical energy of a state (J): kinetic, potential (elastic + gravity)."""

    kinetic: float
    potential: float
    elastic: float

    @property
    def total(self) -> float:
        return self.kinetic + self.potential


class DynamicProblem(Protocol):
    """The interface every model offers the dynamics core (see the module docstring)."""

    n: int
    layout: MatrixLayout
    error_scale: np.ndarray  # per coordinate: the size a local error is measured against
    balanced: bool  # True when energies - external work is conserved by the exact solution

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]: ...

    def residual(
        self,
        q: np.ndarray,
        v: np.ndarray,
        a: np.ndarray,
        t: float,
        coefficients: tuple[float, float, float] | None,
        stats: SolverStats,
    ) -> tuple[np.ndarray, np.ndarray | None]: ...

    def acceleration(
        self, q: np.ndarray, v: np.ndarray, t: float, stats: SolverStats
    ) -> np.ndarray: ...

    def energy_residual(
        self,
        q0: np.ndarray,
        v0: np.ndarray,
        q1: np.ndarray,
        t: float,
        h: float,
        want_matrix: bool,
        stats: SolverStats,
    ) -> tuple[np.ndarray, np.ndarray | None]: ...

    def energies(self, q: np.ndarray, v: np.ndarray, t: float) -> EnergyState: ...

    def applied_work(self, q0: np.ndarray, t0: float, q1: np.ndarray, t1: float) -> float: ...

    def check(self, q: np.ndarray, v: np.ndarray, t: float) -> str: ...


class AncfProblem:
    """An assembled ANCF System as a DynamicProblem: constant mass, f(q, t) from the kernels.

    f = D^T T^T (Q_elastic - Q_applied + M (2 T' D v + T'' qt)) (the last term only with driven
    clamps, whose nodes turn with T(t), see core/frames.py); energies T + U_axial + U_bending +
    U_gravity;
    the energy-conserving scheme uses an element-wise discrete gradient of the strain energy
    (Gonzalez 1996 per element, with the element mass matrix as metric), whose Jacobian is
    exact, so Newton converges quadratically on it.
    """

    def __init__(self, system: System, start: InitialState | None = None) -> None:
        self.system = system
        self.start = start.reduced(system) if start is not None else None
        self.start_time = start.time if start is not None else 0.0
        self.n = system.n
        self.layout = system.layout
        self.error_scale = system.derived("error_scale", system.model_state(), self._error_scale)
        self.balanced = not system.rotating  # a driven clamp does unaccounted work
        self._mass_lu: Factorization | None = None
        self._has_applied = bool(system.model.loads)
        self._element_energy0: np.ndarray | None = None
        self._checked: tuple[np.ndarray, float, np.ndarray] | None = None
        self._gravity: tuple[np.ndarray, float] | None = None

    def _error_scale(self) -> np.ndarray:
        """Per reduced coordinate, what its local error is measured against: positions / L
        (the longest beam), slopes / 1."""
        system = self.system
        length = max(beam.length for beam in system.model.beams)
        full_scale = np.where(np.arange(system.n_full) % 4 < 2, length, 1.0)
        scale = full_scale[system.independent]
        scale.setflags(write=False)  # shared by every problem of the System (derived)
        return scale

    # ------------------------------------------------------------------ states
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The reference (or rigid rotation) of the System, or the given start state."""
        if self.start is not None:
            return self.start[0].copy(), self.start[1].copy()
        return self.system.initial_state()

    def full(self, q: np.ndarray, v: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self.system.expand(q, t), self.system.expand_rate(v, t, q)

    @property
    def mass(self):
        """The reduced mass matrix (sparse): the metric of the stability estimate."""
        return self.system.mass

    def state_scales(self, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
        return state_scales(self.system, q, v)

    @property
    def energy_floor(self) -> float:
        """The energy below which growth means nothing here (J): ENERGY_FLOOR of the model's
        characteristic energy m |g| L + sum |F| L + sum |M| + T(0), so that the monitor never
        mistakes the first steps from rest (energies near zero) for a blow-up. From the
        System's own initial state it is found once per System (System.derived)."""
        if self.start is None:
            system = self.system
            return system.derived("energy_floor", system.model_state(), self._energy_floor)
        return self._energy_floor()

    def _energy_floor(self) -> float:
        system = self.system
        length = max(beam.length for beam in system.model.beams)
        mass = float(np.sum(system.density * system.area * system.length))
        loads = sum(load_energy_scale(ld, system.model, length) for ld in system.model.loads)
        q0, v0 = self.initial_state()
        kinetic = 0.0  # at rest (the product would give 0.0 or -0.0: the same floor below)
        if system.rotating or v0.any():
            v_full = system.expand_rate(v0, self.start_time, q0)
            kinetic = 0.5 * float(v_full @ (system.full_mass @ v_full))
        gravity = mass * float(np.hypot(*system.model.gravity)) * length
        return ENERGY_FLOOR * (gravity + loads + kinetic) + 1e-300

    # ------------------------------------------------------------------ equations of motion
    def mass_lu(self, stats: SolverStats) -> Factorization:
        if self._mass_lu is None:
            self._mass_lu = self.layout.factor(self.system.mass_storage)
            stats.factorizations += 1
        return self._mass_lu

    def forces(
        self, q: np.ndarray, t: float, jacobian: bool, stats: SolverStats
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """f(q, t) and, optionally, the storage of K = df/dq."""
        stats.force_evaluations += 1
        stats.jacobian_evaluations += int(jacobian)
        return self.system.residual(q, t, jacobian=jacobian)

    def residual(self, q, v, a, t, coefficients, stats):
        f, stiffness = self.forces(q, t, coefficients is not None, stats)
        system = self.system
        if not system.rotating:
            r = system.mass @ a + f
            if coefficients is None:
                return r, None
            c_a, _, c_q = coefficients
            return r, c_a * system.mass_storage + c_q * stiffness
        mass, mass_storage = system.mass_at(t)
        r = mass @ a + f + self.frame_force(q, v, t)
        if coefficients is None:
            return r, None
        c_a, c_v, c_q = coefficients
        return r, c_a * mass_storage + c_q * stiffness + self.frame_matrix(t, c_v, c_q)

    def frame_force(self, q: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        """D^T T^T M (2 T' D v + T'' qt): the inertia of the driven clamps' turning frames."""
        system = self.system
        return system.reduce(system.full_mass @ system.frame_acceleration(q, v, t), t)

    def frame_matrix(self, t: float, c_v: float, c_q: float) -> np.ndarray:
        """Storage of c_v d/dv + c_q d/dq of frame_force: D^T T^T M (2 c_v T' + c_q T'') D."""
        system = self.system
        first, second = system.frames.rates(t)
        factor = 2.0 * c_v * first + c_q * second
        return system.assemble_matrix(system.element_mass, t=t, right=factor, right_only=True)

    def acceleration(self, q, v, t, stats):
        f, _ = self.forces(q, t, False, stats)
        if self.system.rotating:
            stats.factorizations += 1
            lu = self.layout.factor(self.system.mass_at(t)[1])
            return -self.layout.solve(lu, f + self.frame_force(q, v, t))
        lu = self.mass_lu(stats)
        return -self.layout.solve(lu, f)

    def acceleration_jacobian(self, q, v, t, stats) -> np.ndarray:
        """d(q', v')/d(q, v) = [[0, I], [-Mbar^-1 K, 0]], dense (for Radau); with driven
        clamps [[0, I], [-Mbar(t)^-1 (K + K_frame), -Mbar(t)^-1 G_frame]]."""
        if self.system.rotating:
            return self._rotating_acceleration_jacobian(q, v, t, stats)
        n = self.n
        if getattr(self, "_inverse_mass", None) is None:
            # Dense Mbar^-1 once: LAPACK getrs with n right-hand sides at every Jacobian was
            # 100x slower (OpenBLAS threading on tiny matrices) than this product.
            self._inverse_mass = self.layout.solve(self.mass_lu(stats), np.eye(n))
        _, storage = self.forces(q, t, True, stats)
        stiffness = self.layout.to_sparse(storage).toarray()
        jacobian = np.zeros((2 * n, 2 * n))
        jacobian[:n, n:] = np.eye(n)
        jacobian[n:, :n] = -(self._inverse_mass @ stiffness)
        return jacobian

    def _rotating_acceleration_jacobian(self, q, v, t, stats) -> np.ndarray:
        n = self.n
        a = self.acceleration(q, v, t, stats)
        _, stiffness = self.residual(q, v, a, t, (0.0, 0.0, 1.0), stats)
        _, gyroscopic = self.residual(q, v, a, t, (0.0, 1.0, 0.0), stats)
        lu = self.layout.factor(self.system.mass_at(t)[1])
        stats.factorizations += 1
        jacobian = np.zeros((2 * n, 2 * n))
        jacobian[:n, n:] = np.eye(n)
        for columns, storage in ((slice(0, n), stiffness), (slice(n, 2 * n), gyroscopic)):
            dense = self.layout.to_sparse(storage).toarray()
            jacobian[n:, columns] = -self.layout.solve(lu, dense)
        return jacobian

    # ------------------------------------------------------------------ energy-conserving
    def _element_states(self, q: np.ndarray, t: float) -> np.ndarray:
        return np.ascontiguousarray(self.system.expand(q, t)[self.system.element_dofs])

    def element_energy(self, e: np.ndarray) -> np.ndarray:
        """Strain energy (axial + bending) of every element at element coordinates e."""
        system = self.system
        out = np.empty((system.n_elements, 2))
        for group in system.groups:
            k = group.elements
            rows = e if len(system.groups) == 1 else np.ascontiguousarray(e[k])
            part = out if len(system.groups) == 1 else np.empty((len(k), 2))
            kernel = group.module.elastic_energy
            kernel(rows, *kernel_inputs(system, group, kernel), part)
            if len(system.groups) > 1:
                out[k] = part
        return out.sum(axis=1)

    def _element_forces(self, e: np.ndarray, jacobian: bool):
        """Element elastic forces and Jacobians at element coordinates e (one kernel call)."""
        system = self.system
        forces = np.empty((system.n_elements, N_DOF))
        jacobians = np.empty((system.n_elements, N_DOF, N_DOF)) if jacobian else None
        for group in system.groups:
            k = group.elements
            if len(system.groups) == 1:
                rows, f, j = e, forces, jacobians
            else:
                rows, f = np.ascontiguousarray(e[k]), np.empty((len(k), N_DOF))
                j = np.empty((len(k), N_DOF, N_DOF)) if jacobian else None
            kernel = group.module.elastic_force
            kernel(rows, *kernel_inputs(system, group, kernel), f, j)
            if len(system.groups) > 1:
                forces[k] = f
                if jacobian:
                    jacobians[k] = j
        return forces, jacobians

    def discrete_gradient(
        self, e0: np.ndarray, e1: np.ndarray, energy0: np.ndarray, jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """Element-wise discrete gradient of the strain energy between e0 and e1.

        g = grad U(m) + c W d, m = (e0 + e1)/2, d = e1 - e0, W the element mass matrix and
        c = (U(e1) - U(e0) - grad U(m).d) / (d.W d), so that g.d = U(e1) - U(e0) exactly, per
        element. dg/de1 = H(m)/2 + c W + W d (x) dc/de1 with
        dc/de1 = (grad U(e1) - grad U(m) - H(m) d / 2 - 2 c W d) / (d.W d).
        Returns (g, dg/de1, U(e1)) for every element; energy0 = U(e0).
        """
        mid, d = 0.5 * (e0 + e1), e1 - e0
        g_mid, h_mid = self._element_forces(np.ascontiguousarray(mid), jacobian)
        g1, _ = self._element_forces(np.ascontiguousarray(e1), False)
        energy1 = self.element_energy(np.ascontiguousarray(e1))
        wd = np.einsum("eij,ej->ei", self.system.element_mass, d)
        metric = np.einsum("ei,ei->e", d, wd)
        moving = metric > 0.0
        safe = np.where(moving, metric, 1.0)
        c = np.where(moving, (energy1 - energy0 - np.einsum("ei,ei->e", g_mid, d)) / safe, 0.0)
        g = g_mid + c[:, None] * wd
        matrix = None
        if jacobian:
            hd = np.einsum("eij,ej->ei", h_mid, d)
            dc = np.where(
                moving[:, None],
                (g1 - g_mid - 0.5 * hd - 2.0 * c[:, None] * wd) / safe[:, None],
                0.0,
            )
            matrix = (
                0.5 * h_mid
                + c[:, None, None] * self.system.element_mass
                + np.einsum("ei,ej->eij", wd, dc)
            )
        return g, matrix, energy1

    def strain_energies(self, q: np.ndarray, t: float) -> np.ndarray:
        """Element strain energies at a state: an energy-conserving step starts from those of
        the state it accepted (not those of its last Newton iterate, see EnergyConserving)."""
        return self.element_energy(self._element_states(q, t))

    def start_energy(self, q: np.ndarray, t: float) -> None:
        """Element strain energies at the start of the first energy-conserving step."""
        self._element_energy0 = self.strain_energies(q, t)

    def accept_energy(self, energy1: np.ndarray) -> None:
        self._element_energy0 = energy1

    def energy_residual(self, q0, v0, q1, t, h, want_matrix, stats):
        """The midpoint step equations with the element-wise discrete gradient:

        r = 2 [ (2/h^2) M (q1 - q0 - h v0) + D^T (g - Q_applied(m, t + h/2) + M P b''(t + h/2)) ]

        (times 2, as Newton's matrix (4/h^2) M + 2 dg/dq1 then has the familiar scale).
        Returns r, the iteration matrix and the element energies at q1 (for accept_energy).
        """
        system = self.system
        stats.force_evaluations += 1
        stats.jacobian_evaluations += int(want_matrix)
        t_mid = t + 0.5 * h
        e0, e1 = self._element_states(q0, t), self._element_states(q1, t + h)
        if self._element_energy0 is None:
            self.start_energy(q0, t)
        g, blocks, energy1 = self.discrete_gradient(e0, e1, self._element_energy0, want_matrix)
        self.last_energy = energy1
        q_mid = system.expand(0.5 * (q0 + q1), t_mid)
        factors = system.load_factors(t_mid)
        applied, moment_jacobians = system.applied_force(q_mid, factors, want_matrix)
        full = system.scatter(g) - applied
        if system.rotating:
            return self._rotating_energy_residual(
                q0, v0, q1, t, h, full, blocks, moment_jacobians, want_matrix
            )
        dq = q1 - q0
        r = 2.0 * ((2.0 / (h * h)) * (system.mass @ (dq - h * v0)) + system.reduce(full))
        storage = None
        if want_matrix:
            # the moments are evaluated at the midpoint: d/dq1 = (1/2) d/dq_mid
            moments = None if moment_jacobians is None else -0.5 * moment_jacobians
            storage = (4.0 / (h * h)) * system.mass_storage + 2.0 * system.assemble_matrix(
                blocks, moments
            )
        return r, storage

    def _rotating_energy_residual(
        self, q0, v0, q1, t, h, full, blocks, moment_jacobians, want_matrix
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """The midpoint step with driven clamps, projected at the midpoint frame T_m:

        r = 2 D^T T_m^T [ M (V1 - V0)/h + g - Q_applied(m) ],  V_i = T_i D v_i + T_i' qt_i,

        with v1 = 2 (q1 - q0)/h - v0. With a constant angle it is the step above. Its matrix
        2 D^T T_m^T [ M ((2/h) T1 + T1')/h + dg/de1 T1 ] D is exact (dg/de1 at e1 = T1 qt1).
        """
        system = self.system
        t1, t_mid = t + h, t + 0.5 * h
        v1 = 2.0 * (q1 - q0) / h - v0
        velocity0, velocity1 = system.expand_rate(v0, t, q0), system.expand_rate(v1, t1, q1)
        full = full + system.full_mass @ (velocity1 - velocity0) / h
        r = 2.0 * system.reduce(full, t_mid)
        if not want_matrix:
            return r, None
        frames = system.frames
        turn = np.einsum("kij,klj->kil", frames.rotations(t1), frames.rotations(t_mid))
        first, _ = frames.rates(t1)
        inertia = (2.0 / (h * h)) * system.assemble_matrix(
            system.element_mass, t=t_mid, right=turn
        ) + (1.0 / h) * system.assemble_matrix(
            system.element_mass,
            t=t_mid,
            right=np.einsum("kij,kjl->kil", first, turn),
            right_only=True,
        )
        stiffness = system.assemble_matrix(blocks, None, None, t_mid, right=turn)
        if moment_jacobians is not None:  # the moments act at q_m = T_m (...): no turn
            stiffness = stiffness + system.assemble_matrix(
                np.zeros_like(blocks), -0.5 * moment_jacobians, None, t_mid
            )
        return r, 2.0 * inertia + 2.0 * stiffness

    # ------------------------------------------------------------------ monitoring
    def energies(self, q, v, t):
        """T, U + U_g and U of one state. The monitor asks at every step, right after check()
        of the same state, so this is made cheap: the element coordinates of check() are
        reused for U (one kernel call); without driven joints and bodies T = v.M v / 2 with
        the reduced mass and U_g, linear in q, is one dot product (core.probes otherwise)."""
        system = self.system
        if system.rotating or (system.machines is not None and system.machines.bodies is not None):
            q_full, v_full = self.full(q, v, t)
            e = energies(system, q_full[None, :], v_full[None, :])
            elastic = float(e["axial"][0] + e["bending"][0])
            return EnergyState(float(e["kinetic"][0]), elastic + float(e["gravity"][0]), elastic)
        elastic = float(self.element_energy(self._checked_rows(q, t)).sum())
        if self._gravity is None:
            self._gravity = self._gravity_energy_map()
        gradient, constant = self._gravity
        kinetic = 0.5 * float(v @ (system.mass @ v))
        return EnergyState(kinetic, elastic + float(gradient @ q) + constant, elastic)

    def _gravity_energy_map(self) -> tuple[np.ndarray, float]:
        """U_g(q) = g . q + c of a System without driven joints: U_g is linear in the nodal
        coordinates, so its coefficients are the gravity-energy kernel at unit coordinates."""
        system = self.system
        ne = system.n_elements
        unit = np.ascontiguousarray(np.tile(np.eye(N_DOF), (ne, 1)))
        gx, gy = system.model.gravity
        per_row = [np.repeat(a, N_DOF) for a in (system.length, system.density, system.area)]
        out = np.empty(ne * N_DOF)
        gravity = (np.full(ne * N_DOF, gx), np.full(ne * N_DOF, gy))
        system.common.gravity_energy(unit, *per_row, *gravity, out)
        full = np.zeros(system.n_full)
        np.add.at(full, system.element_dofs.ravel(), out)
        fixed = system.expand(np.zeros(system.n), 0.0)
        return system.reduce(full), float(full @ fixed)

    def _checked_rows(self, q: np.ndarray, t: float) -> np.ndarray:
        """The element coordinates of (q, t): those of the last check() if it was this state."""
        if self._checked is not None and self._checked[0] is q and self._checked[1] == t:
            return self._checked[2]
        return self._element_states(q, t)

    def applied_work(self, q0, t0, q1, t1):
        """Work of the applied loads other than gravity over a step (trapezoidal rule)."""
        if not self._has_applied:
            return 0.0
        system = self.system
        a0, a1 = system.expand(q0, t0), system.expand(q1, t1)
        f0, _ = system.applied_force(a0, system.load_factors(t0), False, gravity_factor=0.0)
        f1, _ = system.applied_force(a1, system.load_factors(t1), False, gravity_factor=0.0)
        return 0.5 * float((f0 + f1) @ (a1 - a0))

    def check(self, q, v, t):
        """Why the state is unphysical ("" if it is not): NaN/inf, or a stretch |r'| > 10."""
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            return NOT_FINITE
        e = self._element_states(q, t)
        self._checked = (q, t, e)  # energies() of the same state reuses them
        stretch = np.hypot(e[:, [2, 6]], e[:, [3, 7]])  # |r'| at both ends of every element
        element, end = np.unravel_index(int(np.argmax(stretch)), stretch.shape)
        if stretch[element, end] > STRETCH_LIMIT:
            return stretch_reason(self.describe_end(int(element), int(end)), stretch[element, end])
        return ""

    def diagnose(self, q: np.ndarray, v: np.ndarray, t: float) -> str:
        """Where the state is most extreme: the smallest stretch |r'| and the fastest point."""
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            return ""
        e = self._element_states(q, t)
        rates = np.ascontiguousarray(self.system.expand_rate(v, t, q)[self.system.element_dofs])
        stretch = self._stretch_along(e)
        speed = np.hypot(rates[:, [0, 4]], rates[:, [1, 5]])
        weakest = np.unravel_index(int(np.argmin(stretch)), stretch.shape)
        fastest = np.unravel_index(int(np.argmax(speed)), speed.shape)
        where = weakest[1] / (DIAGNOSIS_POINTS - 1)
        return (
            f"the smallest stretch is |r'| = {stretch[weakest]:.3g} at "
            f"{self.describe_point(int(weakest[0]), where)}, the fastest point moves at "
            f"{speed[fastest]:.3g} m/s at {self.describe_end(int(fastest[0]), int(fastest[1]))}"
        )

    def _stretch_along(self, e: np.ndarray) -> np.ndarray:
        """|r'| at DIAGNOSIS_POINTS evenly spaced points of every element (ends included):
        an element folds inside (measured: |r'| = 0.003 at 0.88 of the Berzeri-Shabana
        pendulum's tip element where its ends held 0.66)."""
        ne = len(e)
        positions = np.linspace(0.0, 1.0, DIAGNOSIS_POINTS)
        state = np.zeros((ne * DIAGNOSIS_POINTS, 4))
        self.system.common.point_state(
            np.ascontiguousarray(np.repeat(e, DIAGNOSIS_POINTS, axis=0)),
            np.tile(positions, ne),
            np.repeat(self.system.length, DIAGNOSIS_POINTS),
            state,
        )
        return np.hypot(state[:, 2], state[:, 3]).reshape(ne, DIAGNOSIS_POINTS)

    def describe_point(self, element: int, where: float) -> str:
        """'beam arm at s = 0.45 m (element 1)' of a point at `where` (0..1) of an element."""
        system = self.system
        beam = system.model.beams[int(system.element_beam[element])]
        local = element - system.beam_first_element[beam.name]
        s = (local + where) * beam.length / beam.elements
        return f"beam {beam.name} at s = {s:.4g} m (element {local})"

    def describe_end(self, element: int, end: int) -> str:
        """'beam arm at s = 0.45 m (element 1)' of an element's start (end 0) or end (1)."""
        return self.describe_point(element, float(end))


NOT_FINITE = "the state became NaN or inf"
#: Points per element where a failure's diagnosis looks for the smallest stretch (ends included).
DIAGNOSIS_POINTS = 17


def stretch_reason(where: str, stretch: float) -> str:
    """The monitor's words for an unphysical stretch (every engine uses them)."""
    return (
        f"{where} reached a stretch |r'| = {stretch:.3g} "
        f"(above {STRETCH_LIMIT:g}, a stretch no beam survives)"
    )


def error_norm(error: np.ndarray, scale: np.ndarray, tolerance: float) -> float:
    """max_i |error_i| / (tolerance scale_i): the local error against its allowance (<= 1 ok)."""
    return float(np.max(np.abs(error) / scale)) / tolerance if len(error) else 0.0


def finite(*arrays: np.ndarray) -> bool:
    return all(bool(np.all(np.isfinite(a))) for a in arrays)


def isclose_step(h: float, reference: float | None, rtol: float) -> bool:
    """True when h is within rtol of reference (a reusable factorization)."""
    return reference is not None and math.isclose(h, reference, rel_tol=rtol)
