"""What every stepper is: one attempted step of a DynamicProblem, and the shared Newton.

A stepper proposes a candidate state over one step (:meth:`Stepper.attempt`) and says whether
it converged and, with error control, how large its local error is against the tolerance; the
driver (:mod:`.driver`) decides, checks the candidate, and commits it (:meth:`Stepper.accept`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...core.linalg import Factorization, SingularMatrix
from ...core.results import SolverStats
from ..failures import newton_failure
from ..settings import DynamicOptions
from .problem import DynamicProblem

#: Modified Newton keeps its factorization while each increment is at most this fraction of
#: the one before (a linear contraction at least this fast); slower, it refactors.
CONTRACTION = 0.25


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
    #: How a step's work of the damping forces is summed: "trapezoidal" over the end states,
    #: or "midpoint" (the energy-conserving scheme, whose step equations hold at the midpoint).
    work_rule = "trapezoidal"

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

    full: a new matrix at every iteration. modified: the factorization is kept across
    iterations and steps while the step size is unchanged and each increment contracts by at
    least CONTRACTION; otherwise the next iteration refactors. An iteration with a kept (not
    fresh) factorization converges only linearly, so its test is Hairer's: the remaining error
    size * rate / (1 - rate) below the tolerance, with rate the last contraction; without a
    measured rate it takes another iteration.
    """

    def __init__(
        self,
        problem: DynamicProblem,
        options: DynamicOptions,
        stats: SolverStats,
        tightening: float = 1.0,
    ) -> None:
        self.problem, self.options, self.stats = problem, options, stats
        self.tolerance = options.tolerance * tightening
        self.modified = options.newton == "modified"
        self._lu: Factorization | None = None
        self._lu_h: float | None = None

    def converged(self, increment: np.ndarray, state: np.ndarray) -> bool:
        """Increment small relative to the state (never a test on the raw residual)."""
        return float(np.max(np.abs(increment))) <= self.tolerance * max(
            1.0, float(np.max(np.abs(state)))
        )

    def solve(
        self,
        equations: Callable[[np.ndarray, bool], tuple[np.ndarray, np.ndarray | None]],
        q1: np.ndarray,
        h: float,
    ) -> tuple[np.ndarray | None, str]:
        """(solution, "") or (None, why Newton gave up); equations(q1, want_matrix)."""
        layout = self.problem.layout
        previous = None
        for _ in range(self.options.max_iterations):
            refactor = not self.modified or self._lu is None or self._lu_h != h
            fresh = refactor
            r, storage = equations(q1, refactor)
            if not np.all(np.isfinite(r)):
                return None, newton_failure("residual_not_finite", self.options)
            if refactor:
                try:
                    self._lu = layout.factor(storage)
                except SingularMatrix as error:
                    self._lu = None
                    return None, newton_failure("singular_matrix", self.options, str(error))
                self._lu_h = h
                self.stats.factorizations += 1
            increment = -layout.solve(self._lu, r)
            self.stats.newton_iterations += 1
            size = float(np.max(np.abs(increment)))
            rate = size / previous if previous else None
            if self.modified and rate is not None and rate > CONTRACTION:
                self._lu = None  # slow contraction: refactor at the next iteration
            previous = size
            q1 = q1 + increment
            if not np.all(np.isfinite(q1)):
                return None, newton_failure("iterate_not_finite", self.options)
            if fresh:
                done = self.converged(increment, q1)
            else:  # a kept factorization: the error left is size * rate / (1 - rate)
                done = (
                    rate is not None
                    and rate < 1.0
                    and self.converged(increment * (rate / (1.0 - rate)), q1)
                )
            if done:
                return q1, ""
        self._lu = None
        return None, newton_failure("not_converged", self.options)
