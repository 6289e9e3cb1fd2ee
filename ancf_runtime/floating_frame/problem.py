"""The floating-frame beam as a DynamicProblem: what the one integration core integrates.

The unknowns are the free coordinates of x = [theta, q_1..q_n]: all of them for a pinned root,
the modes q for a clamp (theta(t) prescribed). The model is in acceleration form,

    r = a - A(x, x', t),    iteration matrix  c_a I - c_v dA/dx' - c_q dA/dx,

with A and its Jacobian from the generated modal kernels, in a dense MatrixLayout (n <= 7).
Every stepper of :mod:`ancf_runtime.solvers.dynamics` runs on it through
:func:`~ancf_runtime.solvers.dynamics.driver.integrate`, and the C engine runs the same
problem in ``cengine/floating_frame_model.h``.

The energy-conserving scheme. The mass M(x) depends on the state, so the step is written in
momenta. With the trapezoidal kinematics of the shared stepper, v1 = 2 (x1 - x0)/h - v0, its
unknown stays x1 alone:

    r(x1) = 2 [ (p(x1, v1) - p(x0, v0)) / h + g ],   g = -R(xbar, vbar) + c D dx,

p = M x' the momentum, R = dp/dt = dL/dx + Q the momentum rate at the midpoint (xbar, vbar)
(minus the x-gradient of H = T + U + U_g - F.r_tip at p fixed), dx = x1 - x0, D = diag M(x(0))
a fixed metric, and c = (H1 - H0 + R.dx - vbar.(p1 - p0)) / (dx.D dx) the discrete-gradient
correction (Gonzalez 1996, along x only). Then g.dx + vbar.dp = H1 - H0 and the equations
give dp = -h g, dx = h vbar, hence H1 = H0 to the Newton tolerance, at any step. Newton's
matrix is the exact derivative of r (the hamiltonian kernels give dH, dp and dR in [x, x']).
A driven clamp freezes the drive over the step at theta(t + h/2) and the mean rate
w = (theta'(t) + theta'(t + h))/2; the frozen system sees the mode velocities
q' + c (theta' - w), whose shifts cancel in the mean, and conserves H - w p_theta (Jacobi's
integral at constant spin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.linalg import MatrixLayout
from ..core.results import SolverStats
from ..solvers.dynamics.problem import ENERGY_FLOOR, NOT_FINITE, EnergyState
from .beam import FloatingFrameBeam


@dataclass(frozen=True)
class StepStart:
    """What one energy-conserving step fixes at its start: the frozen drive, the shift of the
    mode velocities into the frozen frame at both ends, and H, p at the start state."""

    key: tuple
    theta: float  # frozen angle (driven) and mean rate w
    omega: float
    shift0: np.ndarray | float
    shift1: np.ndarray | float
    energy: float
    momentum: np.ndarray


@dataclass(frozen=True)
class EnergyTerms:
    """H, the free momentum and rate at one state, and their derivatives in the free (x, x')."""

    energy: float
    momentum: np.ndarray
    rate: np.ndarray
    energy_x: np.ndarray | None = None
    energy_v: np.ndarray | None = None
    momentum_x: np.ndarray | None = None
    momentum_v: np.ndarray | None = None
    rate_x: np.ndarray | None = None
    rate_v: np.ndarray | None = None


class FloatingFrameProblem:
    """A FloatingFrameBeam as a DynamicProblem (see the module docstring)."""

    def __init__(self, beam: FloatingFrameBeam, divergence_limit: float = 1.0) -> None:
        self.beam = beam
        self.limit = float(divergence_limit)
        free = beam.free
        x0, v0 = beam.initial_state()
        n = len(x0[free])
        self.n = n
        cells = np.arange(n * n)
        self.layout = MatrixLayout(n, cells // n, cells % n, force="dense")
        length = beam.beam.length
        # positions against the beam length at the largest nodal deflection of each mode
        deflection = np.abs(beam.modal.shapes[0::2]).max(axis=0)
        self.error_scale = np.r_[1.0, length / deflection][free]  # theta: 1 rad
        self.balanced = not beam.driven  # a prescribed rotation does unaccounted work
        self._columns_x = np.arange(beam.m)[free]
        self._columns_v = beam.m + self._columns_x
        out = beam.evaluate(0.0, x0, v0)
        #: M of the free coordinates at the start: the metric of RK4's stability estimate
        self.mass = out["mass"][np.ix_(self._columns_x, self._columns_x)].copy()
        self.metric = np.diag(self.mass).copy()  # D of the discrete gradient
        self._kinetic0 = float(out["energy"][0])
        self._start: StepStart | None = None

    # ------------------------------------------------------------------ states
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        x, v = self.beam.initial_state()
        free = self.beam.free
        return x[free].copy(), v[free].copy()

    def state_scales(self, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
        """(q_scale, v_scale) of the explicit steppers: angles and modal amplitudes of at
        least 1, rates of at least 1, the pendulum rate sqrt(|g| / L) and a driven spin rate."""
        beam = self.beam
        gravity = math.hypot(*beam.model.gravity)
        rotation = beam.joint.rotation
        spin = abs(rotation.angular_velocity) if rotation is not None else 0.0
        q_scale = max(1.0, float(np.max(np.abs(q))))
        v_scale = max(1.0, float(np.max(np.abs(v))), math.sqrt(gravity / beam.beam.length), spin)
        return q_scale, v_scale

    @property
    def energy_floor(self) -> float:
        """ENERGY_FLOOR of m |g| L + sum |F| L + T(0) (J): growth below it means nothing."""
        beam = self.beam
        length, mass = beam.beam.length, float(beam.modal.rigid[0])
        loads = sum(float(np.hypot(*ld.value)) for ld in beam.model.loads) * length
        gravity = mass * math.hypot(*beam.model.gravity) * length
        return ENERGY_FLOOR * (gravity + loads + self._kinetic0) + 1e-300

    # ------------------------------------------------------------------ equations of motion
    def _acceleration(self, q, v, t, jacobian: bool, stats: SolverStats):
        stats.force_evaluations += 1
        stats.jacobian_evaluations += int(jacobian)
        return self.beam.acceleration(t, q, v, jacobian)

    def acceleration(self, q, v, t, stats):
        return self._acceleration(q, v, t, False, stats)[0]

    def residual(self, q, v, a, t, coefficients, stats):
        """r = a - A(x, x', t); the matrix c_a I - c_v dA/dx' - c_q dA/dx (column-major)."""
        accel, jacobian = self._acceleration(q, v, t, coefficients is not None, stats)
        r = a - accel
        if coefficients is None:
            return r, None
        c_a, c_v, c_q = coefficients
        n = self.n
        matrix = c_a * np.eye(n) - c_v * jacobian[:, n:] - c_q * jacobian[:, :n]
        return r, matrix.ravel(order="F")

    def acceleration_jacobian(self, q, v, t, stats) -> np.ndarray:
        """d(x', x'')/d(x, x') = [[0, I], [dA/dx, dA/dx']] (for Radau)."""
        n = self.n
        _, jacobian = self._acceleration(q, v, t, True, stats)
        return np.block([[np.zeros((n, n)), np.eye(n)], [jacobian]])

    # ------------------------------------------------------------------ energy-conserving
    def _step_start(self, q0: np.ndarray, v0: np.ndarray, t: float, h: float) -> StepStart:
        """The frozen drive and H, p at the start of the step t -> t + h (cached per step)."""
        key = (t, h, q0.tobytes(), v0.tobytes())
        if self._start is not None and self._start.key == key:
            return self._start
        beam, t_mid = self.beam, t + 0.5 * h
        theta = omega = 0.0
        shift0 = shift1 = 0.0
        if beam.driven:
            theta = beam.drive(t_mid)[0]
            rate0, rate1 = beam.drive(t)[1], beam.drive(t + h)[1]
            omega = 0.5 * (rate0 + rate1)
            shift0 = beam.modal.coupling * (rate0 - omega)
            shift1 = beam.modal.coupling * (rate1 - omega)
        start = StepStart(key, theta, omega, shift0, shift1, 0.0, np.empty(0))
        terms = self._terms(t_mid, start, q0, v0 + shift0, False)
        self._start = StepStart(key, theta, omega, shift0, shift1, terms.energy, terms.momentum)
        return self._start

    def _terms(
        self, t_mid: float, start: StepStart, q: np.ndarray, v: np.ndarray, derivatives: bool
    ) -> EnergyTerms:
        """H = E (pin) or E - w p_theta (frozen drive) and p, R of the free coordinates."""
        beam = self.beam
        if beam.driven:
            x, rate = np.concatenate(([start.theta], q)), np.concatenate(([start.omega], v))
        else:
            x, rate = q, v
        out = beam.energy_terms(t_mid, x, rate, derivatives)
        free, cx, cv = beam.free, self._columns_x, self._columns_v
        energy = float(out["total_energy"][0])
        if beam.driven:
            energy = energy - start.omega * float(out["momentum"][0])
        momentum, rate_free = out["momentum"][free].copy(), out["momentum_rate"][free].copy()
        if not derivatives:
            return EnergyTerms(energy, momentum, rate_free)
        gradient, dp, dr = out["energy_gradient"], out["momentum_jacobian"], out["rate_jacobian"]
        energy_x, energy_v = gradient[cx].copy(), gradient[cv].copy()
        if beam.driven:
            energy_x = energy_x - start.omega * dp[0, cx]
            energy_v = energy_v - start.omega * dp[0, cv]
        return EnergyTerms(
            energy,
            momentum,
            rate_free,
            energy_x,
            energy_v,
            dp[np.ix_(cx, cx)].copy(),
            dp[np.ix_(cx, cv)].copy(),
            dr[np.ix_(cx, cx)].copy(),
            dr[np.ix_(cx, cv)].copy(),
        )

    def energy_residual(self, q0, v0, q1, t, h, want_matrix, stats):
        """The discrete-gradient step equations in x1 and their exact Jacobian (see the module
        docstring); H and p at the start are computed once per step."""
        stats.force_evaluations += 1
        stats.jacobian_evaluations += int(want_matrix)
        t_mid = t + 0.5 * h
        start = self._step_start(q0, v0, t, h)
        v1 = 2.0 * (q1 - q0) / h - v0
        vf0, vf1 = v0 + start.shift0, v1 + start.shift1
        v_mid = 0.5 * (vf0 + vf1)
        one = self._terms(t_mid, start, q1, vf1, want_matrix)
        mid = self._terms(t_mid, start, 0.5 * (q0 + q1), v_mid, want_matrix)
        dx, dp = q1 - q0, one.momentum - start.momentum
        weighted = self.metric * dx
        norm = float(dx @ weighted)
        moving = norm > 0.0
        mismatch = (one.energy - start.energy) + float(mid.rate @ dx) - float(v_mid @ dp)
        c = mismatch / norm if moving else 0.0
        r = 2.0 * (dp / h + (c * weighted - mid.rate))
        if not want_matrix:
            return r, None
        dp1 = one.momentum_x + (2.0 / h) * one.momentum_v
        denergy = one.energy_x + (2.0 / h) * one.energy_v
        drate = 0.5 * mid.rate_x + (1.0 / h) * mid.rate_v
        dmismatch = denergy + mid.rate + drate.T @ dx - dp / h - dp1.T @ v_mid
        dc = (dmismatch - 2.0 * c * weighted) / norm if moving else np.zeros(self.n)
        dg = np.outer(weighted, dc) + c * np.diag(self.metric) - drate
        matrix = 2.0 * (dp1 / h + dg)
        return r, matrix.ravel(order="F")

    # ------------------------------------------------------------------ monitoring
    def energies(self, q, v, t):
        x, rate = self.beam.full_state(t, q, v)
        kinetic, elastic, gravity = (float(e) for e in self.beam.evaluate(t, x, rate)["energy"])
        return EnergyState(kinetic, elastic + gravity, elastic)

    def applied_work(self, q0, t0, q1, t1):
        """Work of the tip forces over a step (trapezoidal rule)."""
        beam = self.beam
        if not beam.model.loads:
            return 0.0
        zero = np.zeros(self.n)
        tip0 = beam.evaluate(t0, *beam.full_state(t0, q0, zero))["tip"][:2].copy()
        tip1 = beam.evaluate(t1, *beam.full_state(t1, q1, zero))["tip"][:2].copy()
        return 0.5 * float((beam.tip_force(t0) + beam.tip_force(t1)) @ (tip1 - tip0))

    def deflection(self, q: np.ndarray, v: np.ndarray, t: float) -> tuple[float, float]:
        """(|u2| of the tip in the frame, the spin rate theta') of a state."""
        x, rate = self.beam.full_state(t, q, v)
        return abs(float(self.beam.modal.tip_modes @ x[1:])), float(rate[0])

    def check(self, q, v, t):
        """Why the state is unphysical ("" if it is not): NaN/inf, or a tip deflection beyond
        the divergence limit (how the linear model diverges above its critical speed)."""
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            return NOT_FINITE
        deflection, spin = self.deflection(q, v, t)
        if deflection > self.limit * self.beam.beam.length:
            return self.deflection_reason(deflection, spin)
        return ""

    def deflection_reason(self, deflection: float, spin: float) -> str:
        """The words for a tip deflection beyond the limit (every engine uses them)."""
        beam = self.beam
        reason = (
            f"the tip deflection |u2| = {deflection:.4g} m exceeds {self.limit:g} x the beam "
            f"length ({beam.beam.length:g} m): the {beam.variant} floating-frame model diverged"
        )
        if abs(spin) > beam.critical_speed:
            reason += (
                f" at a spin rate of {abs(spin):.4g} rad/s, above its critical speed "
                f"{beam.critical_speed:.4g} rad/s"
            )
        return reason

    def diagnose(self, q: np.ndarray, v: np.ndarray, t: float) -> str:
        """The tip deflection and the spin rate of the last accepted state."""
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            return ""
        deflection, spin = self.deflection(q, v, t)
        return (
            f"the tip deflection is |u2| = {deflection:.4g} m "
            f"({100 * deflection / self.beam.beam.length:.3g} % of the length) and the spin "
            f"rate {spin:.4g} rad/s"
        )
