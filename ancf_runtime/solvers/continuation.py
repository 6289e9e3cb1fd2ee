"""Arc-length continuation: the static equilibrium path through limit points and snap-backs.

The unknowns are the independent coordinates qbar and the load factor lambda, on the path
f(qbar, lambda) = D^T (Q_elastic - lambda Q_applied) = 0. Each step moves a distance dl along
the path, measured (Crisfield 1981, with Riks's load term) as

    |dq|_W^2 + psi^2 dlambda^2 = dl^2,   |x|_W^2 = sum_i (x_i / s_i)^2,

with s_i the longest beam's length for positions and 1 for slopes, and psi^2 = |q'_0|_W^2
(q'_0 = dqbar/dlambda on the linear path at the start), so that load and displacement weigh
alike where the path is linear and the displacement takes over where the structure softens.

A step predicts along the tangent K t = p (p = -df/dlambda, the applied load), in the
direction of the previous step; the corrector is Newton on f = 0 with the constraint, by
bordering (two solves with one LU per iteration, Crisfield's quadratic for the load change,
the root that turns least from the step so far). The arc length adapts: 1.5x after a step of at
most EASY_ITERATIONS, half after a failure, and shorter where |dlambda| would exceed
max_load_step (which also sets how finely a path is sampled). When a
step crosses lambda = 1 the path ends there (Newton at lambda = 1 from the interpolated state).
Every converged state is checked as in load stepping (:mod:`.equilibrium`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..core.linalg import SingularMatrix
from ..core.system import System
from .equilibrium import negative_count, stretch_failure, unstable_final_message
from .static import (
    DIVERGENCE,
    EASY_ITERATIONS,
    END_SNAP,
    GROWTH,
    ROUND_OFF,
    StaticSolution,
    StaticStats,
    converged_increment,
    newton_at_load,
    stretch_message,
)

CAP_MARGIN = 0.9  # the predictor's load change stays below this share of max_load_step


@dataclass
class _Point:
    """A converged state on the path with its tangent stiffness."""

    qbar: np.ndarray
    load_factor: float
    storage: np.ndarray
    negative: int


@dataclass
class _Corrected:
    converged: bool
    qbar: np.ndarray
    load_factor: float
    iterations: int
    factorizations: int
    evaluations: int
    storage: np.ndarray | None = None
    reason: str = ""


@dataclass
class _Work:
    """Counters of the whole continuation."""

    iterations: int = 0
    factorizations: int = 0
    evaluations: int = 0
    rejected: int = 0

    def add(self, outcome) -> None:
        self.iterations += outcome.iterations
        self.factorizations += outcome.factorizations
        self.evaluations += outcome.evaluations


def path_weights(system: System) -> np.ndarray:
    """1/s_i^2 of the path norm: positions over the longest beam, slopes as they are."""
    length = max(beam.length for beam in system.model.beams)
    return np.where(system.independent % 4 < 2, 1.0 / length**2, 1.0)


def applied_load(system: System, qbar: np.ndarray, load_factor: float) -> np.ndarray:
    """p = -df/dlambda at qbar (f is linear in the load factor at fixed coordinates)."""
    f0, _ = system.residual(qbar, 0.0, load_factor=load_factor)
    f1, _ = system.residual(qbar, 0.0, load_factor=load_factor + 1.0)
    return f0 - f1


def _tangent(system: System, point: _Point) -> np.ndarray | None:
    """dqbar/dlambda at a converged point; None where K is singular (exactly at a limit)."""
    try:
        lu = system.layout.factor(point.storage)
        return system.layout.solve(lu, applied_load(system, point.qbar, point.load_factor))
    except SingularMatrix:
        return None


def _correct(
    system: System,
    start: _Point,
    dq: np.ndarray,
    dlam: float,
    arc: float,
    weights: np.ndarray,
    psi2: float,
    tolerance: float,
    max_iterations: int,
) -> _Corrected:
    """Newton with the arc-length constraint from the predictor (start + dq, start + dlam)."""
    qbar, lam = start.qbar + dq, start.load_factor + dlam
    force, storage = system.residual(qbar, 0.0, load_factor=lam, jacobian=True)
    evaluations, factorizations = 2, 0
    start_norm = float(np.linalg.norm(force))
    state_scale = max(1.0, float(np.max(np.abs(qbar))))

    def failed(iterations: int, reason: str) -> _Corrected:
        return _Corrected(False, qbar, lam, iterations, factorizations, evaluations, None, reason)

    for iteration in range(1, max_iterations + 1):
        if not (np.all(np.isfinite(force)) and np.all(np.isfinite(storage))):
            return failed(iteration - 1, "the residual is not finite")
        factorizations += 1
        try:
            lu = system.layout.factor(storage)
            load = applied_load(system, qbar, lam)
            evaluations += 2
            # two vector solves: getrs with two right-hand sides is far slower on small
            # matrices (OpenBLAS threading)
            du_r = system.layout.solve(lu, -force)
            du_t = system.layout.solve(lu, load)
        except SingularMatrix as error:
            return failed(iteration, f"singular Newton matrix ({error})")
        base = dq + du_r
        a = float(du_t @ (weights * du_t)) + psi2
        b = 2.0 * (float(base @ (weights * du_t)) + psi2 * dlam)
        c = float(base @ (weights * base)) + psi2 * dlam * dlam - arc * arc
        discriminant = b * b - 4.0 * a * c
        if not (a > 0 and discriminant >= 0 and math.isfinite(discriminant)):
            return failed(iteration, "no state at this arc length (the constraint has no root)")
        roots = ((-b + math.sqrt(discriminant)) / (2 * a), (-b - math.sqrt(discriminant)) / (2 * a))

        # the root whose step turns least from the step so far
        turns = [
            float((base + r * du_t) @ (weights * dq)) + psi2 * (dlam + r) * dlam for r in roots
        ]
        root = roots[int(np.argmax(turns))]
        delta = du_r + root * du_t
        if not np.all(np.isfinite(delta)):
            return failed(iteration, "the Newton increment is not finite")
        if float(np.max(np.abs(delta))) > DIVERGENCE * state_scale:
            return failed(iteration, "the Newton iteration diverged")
        qbar, lam, dq, dlam = qbar + delta, lam + root, dq + delta, dlam + root
        force, storage = system.residual(qbar, 0.0, load_factor=lam, jacobian=True)
        evaluations += 1
        norm = float(np.linalg.norm(force))
        decreased = norm < start_norm or converged_increment(delta, qbar, ROUND_OFF)
        small = converged_increment(delta, qbar, tolerance) and abs(root) <= tolerance * max(
            1.0, abs(lam)
        )
        if math.isfinite(norm) and decreased and small:
            return _Corrected(True, qbar, lam, iteration, factorizations, evaluations, storage)
    return failed(max_iterations, f"no convergence in {max_iterations} iterations")


def _failure(load_factor: float, arc: float, reason: str) -> str:
    return (
        f"arc-length continuation stopped at load factor {load_factor:.6g}: {reason}, and the "
        f"arc length fell to {arc:.3g}, below min_increment times the first. Try more load_steps "
        "(a shorter first arc), a smaller max_load_step, more elements, or a larger max_iterations."
    )


def solve_arc_length(
    system: System,
    *,
    load_steps: int = 10,
    tolerance: float = 1e-8,
    max_iterations: int = 25,
    min_increment: float = 1e-6,
    max_load_step: float = 1.0,
    follow_unstable: bool = False,
    max_steps: int = 10_000,
) -> StaticSolution:
    """The equilibrium path from the reference to the first state at the full loads (lambda = 1),
    by arc-length continuation; the first arc is the path length of the load increment
    1/load_steps on the linear path. Fails (keeping the path so far) when the arc length falls
    below min_increment times the first, after max_steps steps, on a stretch |r'| beyond the
    limit, or (unless follow_unstable) at an unstable final state."""
    if load_steps < 1 or max_steps < 1:
        raise ValueError("load_steps and max_steps must be >= 1")
    clock = time.perf_counter()
    weights = path_weights(system)
    qbar0 = system.initial_state()[0]
    _, storage0 = system.residual(qbar0, 0.0, load_factor=0.0, jacobian=True)
    start = _Point(qbar0, 0.0, storage0, negative_count(system, storage0))
    path = [start]
    lengths = [0.0]
    work = _Work(evaluations=1)
    tangent0 = _tangent(system, start)
    if tangent0 is None:
        return _finish(
            system,
            path,
            lengths,
            work,
            clock,
            "failed",
            _failure(0.0, 0.0, "the reference stiffness is singular (free rigid-body motion?)"),
            follow_unstable,
        )
    psi2 = max(float(tangent0 @ (weights * tangent0)), np.finfo(float).tiny)
    first_arc = min(1.0 / load_steps, max_load_step) * math.sqrt(2.0 * psi2)
    arc = first_arc
    previous: tuple[np.ndarray, float] | None = None
    status, message = "ok", "reached the full load"
    while True:
        if len(path) - 1 >= max_steps:
            status = "failed"
            message = (
                f"arc-length continuation stopped after {max_steps} steps at load factor "
                f"{path[-1].load_factor:.6g} without reaching the full load. Try a larger "
                "max_steps or more load_steps (a shorter first arc is not the fix: a longer one is)."
            )
            break
        point = path[-1]
        tangent = _tangent(system, point)
        if tangent is None and previous is None:
            status, message = "failed", _failure(point.load_factor, arc, "singular tangent")
            break
        if tangent is None:  # exactly at a limit point: continue along the last step
            dq_prev, dlam_prev = previous
            size = math.sqrt(float(dq_prev @ (weights * dq_prev)) + psi2 * dlam_prev**2)
            dq, dlam = dq_prev * (arc / size), dlam_prev * (arc / size)
        else:
            size = math.sqrt(float(tangent @ (weights * tangent)) + psi2)
            sign = 1.0
            if previous is not None:
                dq_prev, dlam_prev = previous
                sign = 1.0 if float(dq_prev @ (weights * tangent)) + psi2 * dlam_prev >= 0 else -1.0
            dlam = sign * arc / size
            limit = CAP_MARGIN * max_load_step  # room for the corrector to change dlambda
            if abs(dlam) > limit:
                arc *= limit / abs(dlam)
                dlam = math.copysign(limit, dlam)
            dq = dlam * tangent
        outcome = _correct(system, point, dq, dlam, arc, weights, psi2, tolerance, max_iterations)
        work.add(outcome)
        accepted = None
        change = abs(outcome.load_factor - point.load_factor)
        if outcome.converged and change > max_load_step * (1.0 + 1e-9):
            work.rejected += 1  # the corrector changed the load factor too much: a shorter arc
            arc *= 0.9 * max_load_step / change
            continue
        if outcome.converged:
            accepted = _Point(outcome.qbar, outcome.load_factor, outcome.storage, 0)
            if outcome.load_factor >= 1.0 - END_SNAP and point.load_factor < 1.0:
                accepted = _land(system, point, accepted, tolerance, max_iterations, work)
        if accepted is None:
            work.rejected += 1
            arc /= 2.0
            if arc < min_increment * first_arc:
                status, message = (
                    "failed",
                    _failure(point.load_factor, arc, outcome.reason or "no state at lambda = 1"),
                )
                break
            continue
        unphysical = stretch_failure(system, accepted.qbar)
        if unphysical:
            status, message = "failed", stretch_message(accepted.load_factor, unphysical)
            break
        accepted.negative = negative_count(system, accepted.storage)
        step_q, step_lam = accepted.qbar - point.qbar, accepted.load_factor - point.load_factor
        lengths.append(
            lengths[-1] + math.sqrt(float(step_q @ (weights * step_q)) + psi2 * step_lam**2)
        )
        path.append(accepted)
        previous = (step_q, step_lam)
        if accepted.load_factor == 1.0:
            break
        if outcome.iterations <= EASY_ITERATIONS:
            arc *= GROWTH
    return _finish(system, path, lengths, work, clock, status, message, follow_unstable)


def _land(
    system: System,
    point: _Point,
    beyond: _Point,
    tolerance: float,
    max_iterations: int,
    work: _Work,
) -> _Point | None:
    """The state at lambda = 1 between two converged points (Newton from their interpolation)."""
    share = (1.0 - point.load_factor) / (beyond.load_factor - point.load_factor)
    guess = point.qbar + share * (beyond.qbar - point.qbar)
    outcome = newton_at_load(system, guess, 1.0, tolerance, max_iterations)
    work.add(outcome)
    if not outcome.converged:
        return None
    return _Point(outcome.qbar, 1.0, outcome.storage, 0)


def _finish(
    system: System,
    path: list[_Point],
    lengths: list[float],
    work: _Work,
    clock: float,
    status: str,
    message: str,
    follow_unstable: bool,
) -> StaticSolution:
    load_factor = np.array([p.load_factor for p in path])
    counts = np.array([p.negative for p in path], dtype=int)
    if status == "ok" and counts[-1] > 0 and not follow_unstable:
        status, message = "failed", unstable_final_message(load_factor, counts, "arc-length")
    qbar = np.array([p.qbar for p in path])
    stats = StaticStats(
        steps=len(path) - 1,
        rejected_steps=work.rejected,
        newton_iterations=work.iterations,
        factorizations=work.factorizations,
        jacobian_evaluations=work.iterations + len(path),
        force_evaluations=work.evaluations,
        wall_time=time.perf_counter() - clock,
    )
    return StaticSolution(
        load_factor,
        qbar,
        np.array([system.expand(x, 0.0) for x in qbar]),
        status,
        message,
        stats,
        negative_eigenvalues=counts,
        path_length=np.array(lengths),
        method="arc-length",
    )
