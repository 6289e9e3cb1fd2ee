"""What every stepper is: one attempted step of a DynamicProblem, and the shared Newton.

A stepper proposes a candidate state over one step (:meth:`Stepper.attempt`) and says whether
it converged and, with error control, how large its local error is against the tolerance; the
driver (:mod:`.driver`) decides, checks the candidate, and commits it (:meth:`Stepper.accept`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...core.linalg import Factorization, SingularMatrix
from ...core.results import SolverStats
from ..failures import newton_failure
from ..settings import DynamicOptions
from .problem import DynamicProblem, error_norm

#: A kept factorization is kept while each increment is at most this fraction of the one
#: before (a linear contraction at least this fast); slower, the next iteration refactors.
CONTRACTION = 0.25
#: A factorization is kept only near the solution: after increments below this, relative to
#: the state (further away, fresh Jacobians converge quadratically where a kept one stalls).
KEEP_BELOW = 1e-4
#: Steps within this relative difference share a factorization (the engines split sample
#: intervals each in its own round-off).
SAME_STEP = 1e-10
EPSILON = float(np.finfo(float).eps)
#: The smallest error left that a kept factorization is asked for, relative to the state
#: (about 450 machine epsilons: closer to round-off the increments are noise, and the
#: engines' round-off would decide). Measured on the 16-element pendulum at h = 31.25 us:
#: the tip within 0.1 % of full Newton's error (1e-12: 14 %).
KEPT_FLOOR = 1e-13
#: auto Newton: a fresh Jacobian and factorization cost about this many kept iterations
#: (residual and back substitution; measured on the 16-element pendulum in the C engine).
REFRESH_COST = 2.0
#: With error control, Newton may stop once the error it leaves is this fraction of the local
#: error allowed per step (error_tolerance x error_scale, per coordinate): a Newton error far
#: below the truncation error buys no accuracy (Hairer & Wanner's RADAU5 uses 0.01-0.03).
NEWTON_ERROR_FRACTION = 0.01


@dataclass(frozen=True)
class Attempt:
    """Outcome of one step attempt.

    converged: the step equations were solved (else reason says why). error: the local error
    estimate against the tolerance (<= 1 acceptable), or None when the stepper has none.
    h_next: a step the stepper itself proposes (None: the driver's controller decides; 0:
    the stepper gives up, no smaller step helps).
    """

    converged: bool
    error: float | None = None
    h_next: float | None = None
    reason: str = ""

    @property
    def accepted(self) -> bool:
        """Solved, and (with an error estimate) within the tolerance."""
        return self.converged and (self.error is None or self.error <= 1.0)


class Stepper:
    """Base of the steppers: current state (q, v), the problem and shared counters."""

    name = ""
    uses_jacobian = False
    controls_step = False  # True: the stepper proposes its own steps (Dormand-Prince, Radau)
    estimates_error = False  # True: with options.adaptive, attempts carry a local error estimate
    order = 2  # local error O(h^(order + 1)): the controller's exponent
    tightening = 1.0  # steppers that need a stricter Newton test than `tolerance` lower this
    #: newton = "auto" keeps factorizations (False: full Newton, whose quadratic step leaves
    #: tolerance^2, where a scheme's invariant holds only to the error Newton leaves).
    auto_reuse = True
    #: How a step's work of the damping forces is summed: "trapezoidal" over the end states,
    #: or "midpoint" (the energy-conserving scheme, whose step equations hold at the midpoint).
    work_rule = "trapezoidal"
    #: With error control Newton may stop at a fraction of the local error allowance
    #: (Newton's error_target); False: the scheme's invariant needs Newton's full accuracy.
    error_scaled_newton = True

    def __init__(
        self, problem: DynamicProblem, options: DynamicOptions, stats: SolverStats
    ) -> None:
        self.problem = problem
        self.options = options
        self.stats = stats
        self.q = np.zeros(problem.n)
        self.v = np.zeros(problem.n)

    def initialize(self, t: float, q: np.ndarray, v: np.ndarray) -> None:
        self.q, self.v = q.copy(), v.copy()

    def attempt(self, t: float, h: float) -> Attempt:
        """Compute the candidate state at t + h (self.candidate); commit with accept()."""
        raise NotImplementedError

    def candidate_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) of the last attempted step."""
        return self.candidate[0], self.candidate[1]

    def accept(self) -> None:
        self.q, self.v = self.candidate[0], self.candidate[1]

    def acceleration(self, q: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        return self.problem.acceleration(q, v, t, self.stats)

    @property
    def note(self) -> str:
        return ""


class LocalError:
    """The local displacement error |beta - 1/6| h^3 q''' of a second-order Newmark-type step
    (Zienkiewicz & Xie 1991), with q''' from the step-mean velocities (q1 - q0)/h of the last
    three steps (a second divided difference; the first step uses the initial acceleration).

    Velocities, not accelerations: a stiff mode that the step does not resolve (h omega >> 1,
    e.g. the axial modes of a beam under the energy-conserving scheme, which never damps them)
    alternates its mean velocity with amplitude 2A/h but its acceleration with A omega / h, so
    this estimate stays at ~A, the mode's own displacement amplitude, where one from
    accelerations is h omega / 3 times too large.
    """

    def __init__(self, beta: float, t0: float, v0: np.ndarray, a0: np.ndarray) -> None:
        self.coefficient = abs(beta - 1.0 / 6.0)
        self.points = [(t0, v0.copy())]  # (time, velocity): v0 exact, then step means
        self.a0 = a0.copy()

    def estimate(self, t: float, h: float, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        mean = (q1 - q0) / h
        t_mid = t + 0.5 * h
        if len(self.points) == 1:
            t_a, v_a = self.points[0]
            span = t_mid - t_a
            second = 2.0 * (mean - v_a - self.a0 * span) / (span * span)
        else:
            (t_a, v_a), (t_b, v_b) = self.points[-2], self.points[-1]
            slope_ab = (v_b - v_a) / (t_b - t_a)
            slope_bc = (mean - v_b) / (t_mid - t_b)
            second = 2.0 * (slope_bc - slope_ab) / (t_mid - t_a)
        self._candidate = (t_mid, mean)
        return (self.coefficient * h * h * h) * second

    def accept(self) -> None:
        self.points = [*self.points[-1:], self._candidate]


class Newton:
    """Newton's method on r(q1) = 0 in the problem's matrix storage (LU, never Cholesky).

    full: a new matrix at every iteration; its test is on the increment (quadratic
    convergence leaves an error of about the increment squared). modified and auto keep the
    factorization across iterations and steps while the step size is unchanged, the iterate
    is near the solution (KEEP_BELOW) and the iteration contracts by at least CONTRACTION
    (auto: not for a stepper with auto_reuse False). A kept factorization converges linearly,
    so its test is Hairer's: the error left, eta |dq| with eta = rate / (1 - rate) (the rate
    of this step, or of the steps before at the first iteration, made cautious as eta^0.8),
    below kept_tolerance(): as small as full Newton leaves it. Where the iterations that this
    would still take exceed those left (modified), or the cost of a fresh factorization
    (auto: REFRESH_COST), the next iteration refactors.

    With error control (error_target > 0, for the steppers whose scheme allows it) a fresh
    iteration also ends a solve when its error left, per coordinate against the problem's
    error_scale, is below error_target = NEWTON_ERROR_FRACTION x error_tolerance, shrunk by
    (h / time_step)^2 below the largest step (:meth:`_within_error_target`): its increment
    after a first fresh iteration (a fresh Jacobian converges quadratically, so the error left
    is far below it), rate^2 / (1 - rate) times it after a fresh one (quadratic convergence,
    e_k+1 = K e_k^2 with K measured by the two increments; rate / (1 - rate) once an increment
    of the solve was above CONTRACTION of the one before). The iterations that would
    polish q1 below the step's own truncation error are saved. A kept
    factorization keeps its own test: it converges only linearly, and the error it would leave
    at the same target sits in the stiff axial modes (measured: the 4-element pendulum's tip
    error 8e-2 m instead of 1.5e-3 m at error_tolerance 1e-3).
    """

    def __init__(
        self,
        problem: DynamicProblem,
        options: DynamicOptions,
        stats: SolverStats,
        tightening: float = 1.0,
        auto_reuse: bool = True,
        error_target: float = 0.0,
    ) -> None:
        self.problem, self.options, self.stats = problem, options, stats
        self.tolerance = options.tolerance * tightening
        self.error_target = error_target
        self.kept_tolerance = kept_tolerance(self.tolerance)
        self.modified = reuses_factorization(options.newton, auto_reuse)
        self.refresh_cost = refresh_cost(options.newton)
        self._lu: Factorization | None = None
        self._lu_h: float | None = None
        self._eta: float | None = None  # the last measured eta of a kept factorization

    def _same_step(self, h: float) -> bool:
        """The kept factorization's step, up to round-off (the engines split sample intervals
        each in its own round-off)."""
        return self._lu_h is not None and abs(self._lu_h - h) <= SAME_STEP * h

    def solve(
        self,
        equations: Callable[[np.ndarray, bool], tuple[np.ndarray, np.ndarray | None]],
        q1: np.ndarray,
        h: float,
    ) -> tuple[np.ndarray | None, str]:
        """(solution, "") or (None, why Newton gave up); equations(q1, want_matrix). A solve
        that fails with a kept factorization is retried from the same start with fresh
        Jacobians, so that a step is only cut where full Newton fails too."""
        solution, reason, kept = self._iterate(equations, q1, h, self.modified)
        if solution is None and kept:
            solution, reason, _ = self._iterate(equations, q1, h, False)
        return solution, reason

    def _iterate(
        self,
        equations: Callable[[np.ndarray, bool], tuple[np.ndarray, np.ndarray | None]],
        q1: np.ndarray,
        h: float,
        reuse: bool,
    ) -> tuple[np.ndarray | None, str, bool]:
        """(solution or None, why not, whether a kept factorization was used)."""
        layout = self.problem.layout
        previous, kept = None, False
        previous_fresh = None  # the increment of the last iteration if it was fresh
        contracting = True  # every increment so far at most CONTRACTION of the one before
        if self._eta is not None:  # more cautious at every step that does not measure it
            self._eta = max(self._eta, EPSILON) ** 0.8
        carried = self._eta
        iterations = self.options.max_iterations
        for iteration in range(iterations):
            refactor = not reuse or self._lu is None or not self._same_step(h)
            fresh = refactor
            kept = kept or not fresh
            r, storage = equations(q1, refactor)
            if not np.all(np.isfinite(r)):
                return None, newton_failure("residual_not_finite", self.options), kept
            if refactor:
                try:
                    self._lu = layout.factor(storage)
                except SingularMatrix as error:
                    self._lu = None
                    return None, newton_failure("singular_matrix", self.options, str(error)), kept
                self._lu_h, self._eta = h, None  # a new factorization: its rate is unknown
                self.stats.factorizations += 1
            increment = -layout.solve(self._lu, r)
            self.stats.newton_iterations += 1
            size = float(np.max(np.abs(increment)))
            eta = None  # a kept factorization's error left per unit increment
            if fresh:
                pass
            elif previous:  # the rate of the kept factorization, which made both increments
                rate = size / previous
                if rate > CONTRACTION:
                    self._lu = None  # slow contraction: refactor at the next iteration
                eta = rate / (1.0 - rate) if rate < 1.0 else math.inf
                self._eta = eta
            else:
                eta = carried
            quadratic = contracting  # the iterations before converged fast: Newton's regime
            if previous is not None and size > CONTRACTION * previous:
                contracting = False  # slow or growing: still far from the solution
            previous = size
            q1 = q1 + increment
            if not np.all(np.isfinite(q1)):
                return None, newton_failure("iterate_not_finite", self.options), kept
            scale = max(1.0, float(np.max(np.abs(q1))))
            if reuse and size > KEEP_BELOW * scale:
                self._lu = None  # far from the solution: Newton's own steps converge faster
            if fresh:
                if size <= self.tolerance * scale or self._within_error_target(
                    increment, size, previous_fresh, h, quadratic
                ):
                    return q1, "", kept
                previous_fresh = size
                continue
            previous_fresh = None
            if eta is None:
                continue
            target, left = self.kept_tolerance * scale, eta * size
            if left <= target:
                return q1, "", kept
            if self._lu is not None:  # kept iterations still needed at this rate
                rate = eta / (1.0 + eta)
                needed = (
                    math.log(target / left) / math.log(rate)
                    if math.isfinite(eta) and rate > 0.0
                    else math.inf
                )
                if needed > self.refresh_cost or needed > iterations - iteration - 1:
                    self._lu = None  # a fresh factorization is cheaper, or needed in time
        self._lu = None
        return None, newton_failure("not_converged", self.options), kept

    def _within_error_target(
        self,
        increment: np.ndarray,
        size: float,
        previous_fresh: float | None,
        h: float,
        quadratic: bool,
    ) -> bool:
        """A fresh iteration's error left within the error target, per coordinate against
        error_scale: the increment itself after a first fresh iteration (quadratic convergence
        leaves far less), rate^2 / (1 - rate) times it after a fresh one before, rate = this
        increment / that one: fresh Jacobians converge quadratically, e_k+1 = K e_k^2, so with
        K = rate / |dq_k-1| the error after this increment is rate^2 |dq_k| (Hairer's linear
        rate / (1 - rate), a kept factorization's, cost a third iteration in 47 % of the steps
        of the 4-element pendulum at error_tolerance 1e-4, this one in 25 %: 1559 instead of 1421
        iterations over the same 620 steps of 2 s, tips within 1.3e-7 m). The quadratic model
        holds only once the iteration is in Newton's regime: quadratic is False after any
        increment above CONTRACTION of the one before (the solve is still on its way, as auto
        Newton's after a slow kept factorization often is, or full Newton's from a far
        predictor), and the estimate is the linear one (measured with the quadratic one
        there: errors left up to 12x the target, the tip 2e-4 m off at error_tolerance 1e-3
        with auto Newton; up to 7.8x with full Newton at 1e-4). False without an error
        target. The target shrinks as (h / time_step)^2: an error e of q1 is
        an error of about 2 e / h in v1 and e / (beta h^2) in the acceleration, so below the
        largest step a fixed target would feed energy into the motion (measured: the chain of
        three soft beams gained 0.9 J per step at h = 2e-10 s and failed at t = 7.25 s)."""
        if self.error_target <= 0.0:
            return False
        left = 1.0
        if previous_fresh is not None:
            rate = size / previous_fresh if previous_fresh > 0.0 else math.inf
            power = rate * rate if quadratic else rate
            left = power / (1.0 - rate) if rate < 1.0 else math.inf
        weighted = error_norm(increment, self.problem.error_scale, 1.0)
        ratio = h / self.options.time_step
        return left * weighted <= self.error_target * (ratio * ratio)


def error_target(options: DynamicOptions, allowed: bool) -> float:
    """Newton's error target with error control (NEWTON_ERROR_FRACTION of the local error
    tolerance), 0 (none) at fixed steps or for a scheme whose invariant needs Newton's full
    accuracy (allowed False)."""
    return NEWTON_ERROR_FRACTION * options.error_tolerance if allowed and options.adaptive else 0.0


def reuses_factorization(mode: str, auto_reuse: bool) -> bool:
    """Whether Newton keeps factorizations: modified always, auto where the stepper allows."""
    return mode == "modified" or (mode == "auto" and auto_reuse)


def kept_tolerance(tolerance: float) -> float:
    """The error a kept factorization may leave, relative to the state: what full Newton
    leaves after an increment at the tolerance (its convergence is quadratic: tolerance^2),
    but not below round-off (KEPT_FLOOR)."""
    return max(tolerance * tolerance, KEPT_FLOOR)


def refresh_cost(mode: str) -> float:
    """The kept iterations that one fresh factorization is worth (inf: modified keeps its
    factorization as long as it converges in the iterations left)."""
    return REFRESH_COST if mode == "auto" else math.inf
