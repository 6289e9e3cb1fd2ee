"""Static equilibrium by Newton's method with adaptive load stepping.

The loads (and gravity) are scaled by a load factor lambda that climbs from 0 to 1; each step
solves f(qbar, lambda) = D^T (Q_elastic - lambda Q_applied) = 0 for the independent
coordinates. Large deflections need small steps where the geometry changes fast and allow big
ones elsewhere, so the step grows after easy convergence and halves on failure. The Newton
matrix is factored by LU (never Cholesky): it loses definiteness near buckling and under
compression.

Every converged state is checked (see :mod:`.equilibrium`): a stretch |r'| beyond the dynamic
solvers' limit stops the solve, and the number of negative eigenvalues of the tangent
stiffness is recorded. A step across which that number changes is halved until it is shorter
than STABILITY_RESOLUTION, so load stepping cannot jump over the knee of a path onto an
unstable branch, and the load factor where stability is lost is known to that resolution. An
unstable final state fails the solve unless `follow_unstable`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.linalg import SingularMatrix
from ..core.system import System
from .equilibrium import first_loss, negative_count, stretch_failure, unstable_final_message

EASY_ITERATIONS = 4  # a step that converges in at most this many iterations lets the step grow
GROWTH = 1.5
DIVERGENCE = 1.0e3  # a Newton increment this many state scales long means the iteration diverged
ROUND_OFF = 1.0e-12  # an increment this small relative to the state is round-off
END_SNAP = 1.0e-12  # a load factor this close to 1 is 1
STABILITY_RESOLUTION = 1.0e-4  # load increment below which a change of stability is accepted


@dataclass(frozen=True)
class StaticStats:
    """Work done by a static solve."""

    steps: int  # converged load steps (lambda = 0 is not a step)
    rejected_steps: int  # failed Newton solves, retried with half the increment
    newton_iterations: int  # all iterations, including those of rejected steps
    factorizations: int
    jacobian_evaluations: int
    force_evaluations: int
    wall_time: float  # s


@dataclass(frozen=True)
class StaticSolution:
    """Converged equilibria along the load path, from lambda = 0 (the reference) on.

    A failed solve keeps every state that converged before the failure.
    """

    load_factor: np.ndarray  # (n_samples,)
    qbar: np.ndarray  # (n_samples, n) independent coordinates
    q: np.ndarray  # (n_samples, n_full) full coordinates
    status: str  # "ok" or "failed"
    message: str
    stats: StaticStats
    records: tuple[Any, ...] = ()  # what `record` returned at every sample
    #: negative eigenvalues of the tangent stiffness at every sample (0: stable)
    negative_eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    #: arc-length continuation: the scaled path length at every sample (0 at the start)
    path_length: np.ndarray | None = None
    method: str = "newton-load-stepping"

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def final(self) -> np.ndarray:
        """Full coordinates of the last converged state."""
        return self.q[-1]

    def extra(self) -> dict[str, Any]:
        """What a Result keeps of the path: result.npz arrays and scalar notes."""
        out: dict[str, Any] = {"negative_eigenvalues": self.negative_eigenvalues}
        if self.path_length is not None:
            out["path_length"] = self.path_length
        loss = first_loss(self.load_factor, self.negative_eigenvalues)
        if loss is not None:
            out["stability_lost_at"] = loss.first_unstable
        return out


@dataclass
class NewtonOutcome:
    """Outcome of one Newton solve at a fixed load factor."""

    converged: bool
    qbar: np.ndarray
    iterations: int
    factorizations: int
    evaluations: int  # residual evaluations, each with its Jacobian
    reason: str = ""
    storage: np.ndarray | None = None  # the tangent stiffness at the converged state


def converged_increment(dq: np.ndarray, qbar: np.ndarray, tolerance: float) -> bool:
    """Increment small relative to the state: max|dq| <= tol * max(1, max|qbar|)."""
    return float(np.max(np.abs(dq))) <= tolerance * max(1.0, float(np.max(np.abs(qbar))))


def newton_at_load(
    system: System,
    qbar: np.ndarray,
    load_factor: float,
    tolerance: float,
    max_iterations: int,
) -> NewtonOutcome:
    """Newton iterations on f(qbar, lambda) = 0 from the predictor `qbar`.

    Converged when the increment is small relative to the state and the residual has dropped
    below the predictor's residual, so a tiny step of a stalled iteration does not pass for
    equilibrium. An increment at round-off level (the predictor was already the solution)
    counts as converged: no residual can then decrease further.
    """
    qbar = qbar.copy()
    force, storage = system.residual(qbar, 0.0, load_factor=load_factor, jacobian=True)
    evaluations, factorizations = 1, 0
    start_norm = float(np.linalg.norm(force))
    state_scale = max(1.0, float(np.max(np.abs(qbar))))

    def failed(iterations: int, reason: str) -> NewtonOutcome:
        return NewtonOutcome(False, qbar, iterations, factorizations, evaluations, reason)

    for iteration in range(1, max_iterations + 1):
        if not (np.all(np.isfinite(force)) and np.all(np.isfinite(storage))):
            return failed(iteration - 1, "the residual is not finite")
        factorizations += 1
        try:
            dq = -system.layout.solve(system.layout.factor(storage), force)
        except SingularMatrix as error:
            return failed(iteration, f"singular Newton matrix ({error})")
        if not np.all(np.isfinite(dq)):
            return failed(iteration, "the Newton increment is not finite")
        if float(np.max(np.abs(dq))) > DIVERGENCE * state_scale:
            return failed(iteration, "the Newton iteration diverged")
        qbar = qbar + dq
        force, storage = system.residual(qbar, 0.0, load_factor=load_factor, jacobian=True)
        evaluations += 1
        norm = float(np.linalg.norm(force))
        decreased = norm < start_norm or converged_increment(dq, qbar, ROUND_OFF)
        if math.isfinite(norm) and decreased and converged_increment(dq, qbar, tolerance):
            return NewtonOutcome(
                True, qbar, iteration, factorizations, evaluations, storage=storage
            )
    return failed(max_iterations, f"no convergence in {max_iterations} iterations")


def _predict(history: list[tuple[float, np.ndarray]], target: float) -> np.ndarray:
    """Secant predictor: linear extrapolation in lambda from the last two converged states."""
    lam, qbar = history[-1]
    if len(history) < 2:
        return qbar.copy()
    lam_prev, qbar_prev = history[-2]
    return qbar + (target - lam) / (lam - lam_prev) * (qbar - qbar_prev)


def _failure_message(load_factor: float, increment: float, reason: str, load_steps: int) -> str:
    hint = ""
    if "singular" in reason or "diverged" in reason:
        hint = " A singular or near-singular matrix can also mean that the joints leave a rigid-body motion free."
    return (
        f"static solve stopped at load factor {load_factor:.6g} of 1: {reason}, and the load "
        f"increment fell to {increment:.3g}, below min_increment. Try more load_steps (now {load_steps}), "
        "more elements, or reduced quadrature (Formulation(quadrature='reduced')) against locking, "
        'a larger max_iterations, or continuation = "arc-length" if the path has a limit point '
        f"there.{hint}"
    )


def stretch_message(load_factor: float, reason: str) -> str:
    """A converged state that no beam survives: the solve stops there."""
    return (
        f"static solve stopped at load factor {load_factor:.6g}: {reason}. The loads are too "
        "large for the beam's axial stiffness; results up to the last physical state are kept."
    )


def solve_static(
    system: System,
    *,
    load_steps: int = 10,
    tolerance: float = 1e-8,
    max_iterations: int = 25,
    min_increment: float = 1e-6,
    max_load_step: float = 1.0,
    follow_unstable: bool = False,
    max_steps: int = 10_000,
    record: Callable[[float, np.ndarray], Any] | None = None,
) -> StaticSolution:
    """Equilibrium path of `system` from the reference (lambda = 0) to the full loads (lambda = 1).

    Newton's method per load step, starting with increment 1/load_steps. A failed step (no
    convergence, non-finite values, singular matrix, divergence) is retried from the last
    converged state with half the increment; a step that converged in at most 4 iterations grows
    the next increment 1.5x, up to max_load_step. A step across which the number of negative
    eigenvalues of the tangent changes is halved too, down to STABILITY_RESOLUTION. Below
    `min_increment`, after max_steps steps, on a stretch |r'| beyond the limit, or (unless
    follow_unstable) at an unstable final state the solve stops with status "failed" and keeps what converged.
    `record(load_factor, qbar)`, if given, is called at every converged state and its results
    are kept in `records`.
    """
    if load_steps < 1:
        raise ValueError(f"load_steps must be >= 1, got {load_steps}")
    if not (tolerance > 0 and min_increment > 0 and max_iterations >= 1 and max_load_step > 0):
        raise ValueError(
            "tolerance, min_increment and max_load_step must be positive and max_iterations >= 1"
        )
    clock = time.perf_counter()
    qbar0 = system.initial_state()[0]
    history: list[tuple[float, np.ndarray]] = [(0.0, qbar0)]
    _, storage0 = system.residual(qbar0, 0.0, load_factor=0.0, jacobian=True)
    negative = [negative_count(system, storage0)]
    records = [record(0.0, qbar0.copy())] if record is not None else []
    lam, increment = 0.0, min(1.0 / load_steps, max_load_step)
    rejected = iterations = factorizations = evaluations = 0
    status, message = "ok", "converged to the full load"
    while lam < 1.0:
        if len(history) - 1 >= max_steps:
            status = "failed"
            message = (
                f"static solve stopped after {max_steps} load steps at load factor {lam:.6g} "
                "of 1. Try a larger max_steps or max_load_step."
            )
            break
        target = lam + increment
        if target > 1.0 - END_SNAP:
            target = 1.0
        result = newton_at_load(
            system, _predict(history, target), target, tolerance, max_iterations
        )
        iterations += result.iterations
        factorizations += result.factorizations
        evaluations += result.evaluations
        count = negative_count(system, result.storage) if result.converged else 0
        crossed = result.converged and count != negative[-1]
        if not result.converged or (crossed and target - lam > STABILITY_RESOLUTION):
            rejected += 1
            increment = (target - lam) / 2.0
            if increment < min_increment:
                status, message = (
                    "failed",
                    _failure_message(lam, increment, result.reason, load_steps),
                )
                break
            continue
        unphysical = stretch_failure(system, result.qbar)
        if unphysical:
            status, message = "failed", stretch_message(target, unphysical)
            break
        lam = target
        history.append((lam, result.qbar))
        negative.append(count)
        if record is not None:
            records.append(record(lam, result.qbar.copy()))
        if result.iterations <= EASY_ITERATIONS and not crossed:
            increment *= GROWTH
        increment = min(increment, max_load_step)
        increment = min(increment, 1.0 - lam) if lam < 1.0 else increment
    load_factor = np.array([h[0] for h in history])
    counts = np.array(negative, dtype=int)
    if status == "ok" and counts[-1] > 0 and not follow_unstable:
        status, message = "failed", unstable_final_message(load_factor, counts, "load")
    qbar = np.array([h[1] for h in history])
    q = np.array([system.expand(x, 0.0) for x in qbar])
    stats = StaticStats(
        steps=len(history) - 1,
        rejected_steps=rejected,
        newton_iterations=iterations,
        factorizations=factorizations,
        jacobian_evaluations=evaluations,
        force_evaluations=evaluations,
        wall_time=time.perf_counter() - clock,
    )
    return StaticSolution(
        load_factor, qbar, q, status, message, stats, tuple(records), negative_eigenvalues=counts
    )
