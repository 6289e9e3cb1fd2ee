"""Implicit steppers solved by Newton: generalized-alpha and the energy-conserving scheme.

Both give a local error estimate for the driver's step-size control (order 2: the local
error of q is O(h^3)), measured per coordinate against the problem's error_scale.
"""

from __future__ import annotations

import numpy as np

from ...core.results import SolverStats
from ..settings import DynamicOptions
from .problem import DynamicProblem, error_norm
from .stepper import Attempt, LocalError, Newton, Stepper, error_target


def generalized_alpha_parameters(rho: float) -> tuple[float, float, float, float]:
    """(alpha_m, alpha_f, gamma, beta) of spectral radius rho_inf (Chung & Hulbert 1993):
    second order, and rho_inf the one damping knob."""
    alpha_m = (2 * rho - 1) / (rho + 1)
    alpha_f = rho / (rho + 1)
    gamma = 0.5 - alpha_m + alpha_f
    beta = 0.25 * (gamma + 0.5) ** 2
    return alpha_m, alpha_f, gamma, beta


class GeneralizedAlpha(Stepper):
    """Generalized-alpha in the form of Arnold & Bruls (2007): equilibrium at t_{n+1}.

    The equations of motion hold exactly at the new state, M(q1) xdd1 + f(q1, v1, t1) = 0,
    with the true acceleration xdd1; the acceleration-like variable a carries the alpha
    weights, (1 - alpha_m) a1 + alpha_m a0 = (1 - alpha_f) xdd1 + alpha_f xdd0, and
    q1 = q0 + h v0 + h^2 ((1/2 - beta) a0 + beta a1), v1 = v0 + h ((1 - gamma) a0 + gamma a1).
    Forces are evaluated at q1, never at a weighted displacement q_{n+1-alpha_f}, whose chord
    error puts a spurious strain into fast-rotating stiff beams (the Chung-Hulbert form).

    Newton runs on q1 with the matrix c_a M + c_v C + K, c_a = (1 - alpha_m) / ((1 - alpha_f)
    beta h^2), c_v = gamma / (beta h). Local error: :class:`~.stepper.LocalError`.
    """

    name = "generalized-alpha"
    uses_jacobian = True
    estimates_error = True

    def __init__(
        self, problem: DynamicProblem, options: DynamicOptions, stats: SolverStats
    ) -> None:
        super().__init__(problem, options, stats)
        self.alpha_m, self.alpha_f, self.gamma, self.beta = generalized_alpha_parameters(
            options.spectral_radius
        )
        self.newton = Newton(
            problem, options, stats, error_target=error_target(options, self.error_scaled_newton)
        )

    def initialize(self, t: float, q: np.ndarray, v: np.ndarray) -> None:
        super().initialize(t, q, v)
        self.xdd = self.acceleration(q, v, t)
        self.a = self.xdd.copy()
        self.local_error = LocalError(self.beta, t, v, self.xdd)

    def _kinematics(self, q1: np.ndarray, h: float):
        """(a1, v1, xdd1) of a candidate q1."""
        am, af, beta, gamma = self.alpha_m, self.alpha_f, self.beta, self.gamma
        a1 = (q1 - self.q - h * self.v - h * h * (0.5 - beta) * self.a) / (beta * h * h)
        v1 = self.v + h * ((1 - gamma) * self.a + gamma * a1)
        xdd1 = ((1 - am) * a1 + am * self.a - af * self.xdd) / (1 - af)
        return a1, v1, xdd1

    def attempt(self, t: float, h: float) -> Attempt:
        am, af, beta, gamma = self.alpha_m, self.alpha_f, self.beta, self.gamma
        coefficients = ((1 - am) / ((1 - af) * beta * h * h), gamma / (beta * h), 1.0)

        def equations(q1: np.ndarray, want_matrix: bool):
            _, v1, xdd1 = self._kinematics(q1, h)
            return self.problem.residual(
                q1, v1, xdd1, t + h, coefficients if want_matrix else None, self.stats
            )

        # predictor: the acceleration stays xdd0
        a_pred = (af * self.xdd - am * self.a + (1 - af) * self.xdd) / (1 - am)
        q_pred = self.q + h * self.v + h * h * ((0.5 - beta) * self.a + beta * a_pred)
        q1, reason = self.newton.solve(equations, q_pred, h)
        if q1 is None:
            return Attempt(False, reason=reason)
        a1, v1, xdd1 = self._kinematics(q1, h)
        self.candidate = (q1, v1, a1, xdd1)
        error = None
        if self.options.adaptive:
            local = self.local_error.estimate(t, h, self.q, q1)
            error = error_norm(local, self.problem.error_scale, self.options.error_tolerance)
        return Attempt(True, error=error)

    def accept(self) -> None:
        self.q, self.v, self.a, self.xdd = self.candidate
        if self.options.adaptive:
            self.local_error.accept()


class EnergyConserving(Stepper):
    """The implicit midpoint rule with a discrete gradient (Gonzalez 1996) of the energy.

    q1 - q0 = h (v0 + v1)/2 and M (v1 - v0)/h + g(q0, q1) - Q(q_mid, t_mid) = 0, where the
    problem's discrete gradient g satisfies g . (q1 - q0) = U(q1) - U(q0) exactly; gravity and
    constant loads are linear, so for a conservative scene T + U + U_g stays at its initial value
    to the Newton tolerance, at any step size. A model whose mass depends on q writes the same
    step in momenta, (p1 - p0)/h + g = 0 with a discrete gradient of its energy (the floating
    frame's problem); the unknown is q1 either way. The problem gives the exact Jacobian, so
    Newton converges quadratically; a step is rejected only when Newton fails or the error
    estimate is too large, and both are fixed by a smaller step.

    Local error of the trapezoidal displacement, h^3 q'''/12 (:class:`~.stepper.LocalError`).
    """

    name = "energy-conserving"
    uses_jacobian = True
    estimates_error = True
    work_rule = "midpoint"
    #: Newton runs 100x tighter than `tolerance`: the discrete energy balance holds only up to
    #: the residual left by Newton (measured: 1e-7 of T at 1e-8, 3e-12 at 1e-10, whirling beam).
    tightening = 1e-2
    #: auto runs full Newton: the energy is conserved to the error Newton leaves, tolerance^2
    #: after a full step, 1e-13 of the state with a kept factorization (measured on the
    #: floating-frame paper pendulum over 2 s: |E| 4e-10 J full, 3.8e-8 J kept).
    auto_reuse = False
    #: and for the same reason Newton never stops at a fraction of the local error allowance
    error_scaled_newton = False

    def __init__(
        self, problem: DynamicProblem, options: DynamicOptions, stats: SolverStats
    ) -> None:
        super().__init__(problem, options, stats)
        self.newton = Newton(problem, options, stats, self.tightening, self.auto_reuse)

    def initialize(self, t: float, q: np.ndarray, v: np.ndarray) -> None:
        super().initialize(t, q, v)
        self.average = self.acceleration(q, v, t)  # the last step's (v1 - v0)/h; a(t0) first
        self.local_error = LocalError(0.25, t, v, self.average)  # the trapezoidal rule: 1/12
        start = getattr(self.problem, "start_energy", None)
        if start is not None:
            start(q, t)

    def attempt(self, t: float, h: float) -> Attempt:
        q0, v0 = self.q, self.v

        def equations(q1: np.ndarray, want_matrix: bool):
            return self.problem.energy_residual(q0, v0, q1, t, h, want_matrix, self.stats)

        q_pred = q0 + h * v0 + 0.5 * h * h * self.average
        q1, reason = self.newton.solve(equations, q_pred, h)
        if q1 is None:
            return Attempt(False, reason=reason)
        v1 = 2.0 * (q1 - q0) / h - v0
        self.candidate = (q1, v1, (v1 - v0) / h, getattr(self.problem, "last_energy", None))
        self.candidate_time = t + h
        error = None
        if self.options.adaptive:
            local = self.local_error.estimate(t, h, q0, q1)
            error = error_norm(local, self.problem.error_scale, self.options.error_tolerance)
        return Attempt(True, error=error)

    def accept(self) -> None:
        self.q, self.v, self.average, energy = self.candidate
        # The next step's discrete gradient starts from the element energies of the accepted
        # q1. Those of the last residual were taken before Newton's last increment, up to the
        # tolerance away: U was off by about force x tolerance every step (measured: 4.5e-9 of
        # max T over 2e4 steps of 1e-5 s, Berzeri pendulum, 1 iteration a step).
        strain_energies = getattr(self.problem, "strain_energies", None)
        if strain_energies is not None:
            energy = strain_energies(self.q, self.candidate_time)
        if energy is not None:
            self.problem.accept_energy(energy)
        if self.options.adaptive:
            self.local_error.accept()
