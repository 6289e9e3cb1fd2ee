"""The time loop: one driver around any stepper, for every model (a DynamicProblem).

It owns step-size control (error control, or fixed steps with cuts), the sample times, the
work of the applied loads, the divergence monitor, the bounds on steps and wall time, progress,
Ctrl-C and the failure message. The C engine (:mod:`..cengine`) runs the same loop in C,
decision for decision, with the constants of :mod:`.control`.

Samples are stored at t_k = k * every * time_step and at the end: with error control the
steps are clipped to land on them, so a stored history is on the same grid at any tolerance.
"""

from __future__ import annotations

import math
import time as clock
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ...core.results import SolverStats
from ..failures import AT_SMALLEST_STEP
from ..failures import failure_message as wording
from ..settings import DynamicOptions
from . import control
from .monitor import DivergenceMonitor
from .problem import DynamicProblem
from .registry import stepper_class
from .stepper import Stepper

ProgressCallback = Callable[[float, float, int], None]


@dataclass
class Trajectory:
    """What a run produced: the stored samples of the reduced state, and how it ended."""

    times: list[float] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    v: list[np.ndarray] = field(default_factory=list)
    work: list[float] = field(default_factory=list)
    dissipated: list[float] = field(default_factory=list)
    status: str = "ok"
    message: str = ""
    note: str = ""
    #: a run that found no acceptable step down to the smallest one: the kind of the last
    #: rejection, else "". "energy_gain" (the monitor's bound on a step's energy gain, which
    #: takeover.py continues) in both engines; the other kinds are each engine's own codes
    stalled_on: str = ""

    def store(
        self, t: float, q: np.ndarray, v: np.ndarray, work: float, dissipated: float = 0.0
    ) -> None:
        self.times.append(t)
        self.q.append(q.copy())
        self.v.append(v.copy())
        self.work.append(work)
        self.dissipated.append(dissipated)


def integrate(
    problem: DynamicProblem,
    options: DynamicOptions,
    stats: SolverStats,
    progress: ProgressCallback | None = None,
    stepper: Stepper | None = None,
) -> Trajectory:
    """Integrate the problem from its initial state to options.end_time."""
    started = clock.perf_counter()
    stepper = stepper or stepper_class(options.integrator)(problem, options, stats)
    stepper.deadline = started + options.max_wall_time  # steppers with inner loops watch it
    out = Trajectory()
    t = float(getattr(problem, "start_time", 0.0))  # a restart continues its clock
    q0, v0 = problem.initial_state()
    stepper.initialize(t, q0, v0)
    fixed = control.is_fixed(options.adaptive, stepper.controls_step, stepper.estimates_error)
    monitor = DivergenceMonitor(problem, q0, v0, t, math.inf if fixed else options.error_tolerance)
    work = dissipated = 0.0
    # damped models: the work of the damping forces, so that the energy balance closes
    dissipation = getattr(problem, "dissipated_work", None)
    out.store(t, stepper.q, stepper.v, work)

    def failure_message(*args) -> str:
        diagnose = getattr(problem, "diagnose", None)
        return wording(*args, diagnose(stepper.q, stepper.v, t) if diagnose else "")

    interval = options.every * options.time_step
    end = options.end_time
    sample = math.floor(t / interval + 1e-9) + 1  # the next sample time k * interval after t
    h = options.time_step
    h_min = control.min_step(options.time_step, options.max_step_cuts, fixed)
    successes_since_cut = 0  # fixed steps: a cut step grows back after 4 successes
    previous_error, after_rejection = control.FIRST_ERROR, False  # the PI controller's memory
    last_report, attempts = started, 0
    try:
        while t < end:
            target = min(sample * interval, end)
            h_try = control.clip(h, target - t)
            attempts += 1
            if (
                attempts > options.max_steps
                or clock.perf_counter() - started > options.max_wall_time
            ):
                out.status = "failed"
                limit = (
                    f"max_steps = {options.max_steps} step attempts"
                    if attempts > options.max_steps
                    else f"max_wall_time = {options.max_wall_time:g} s"
                )
                out.message = failure_message(
                    options, t, stats.steps, h_try, f"the run reached {limit}", t
                )
                break
            outcome = stepper.attempt(t, h_try)
            rejected_reason = rejected_kind = ""
            if not outcome.converged:
                stats.rejected_newton += 1
                rejected_reason, rejected_kind = outcome.reason, "newton"
                h = (
                    outcome.h_next
                    if outcome.h_next is not None
                    else h_try * (control.CUT_FIXED if fixed else control.CUT_ADAPTIVE)
                )
            elif outcome.error is not None and outcome.error > 1.0:
                stats.rejected_error += 1
                rejected_kind = "error_too_large"
                rejected_reason = (
                    outcome.reason
                    or f"the local error estimate is {outcome.error:.3g} times the tolerance"
                )
                h = (
                    outcome.h_next
                    if outcome.h_next is not None
                    else control.rejected_step(h_try, outcome.error, stepper.order)
                )
            else:
                q1, v1 = stepper.candidate_state()
                step_work = problem.applied_work(stepper.q, t, q1, t + h_try)
                step_dissipated = 0.0
                if dissipation is not None:
                    step_dissipated = dissipation(
                        stepper.q, stepper.v, q1, v1, t, t + h_try, stepper.work_rule
                    )
                net = work + step_work - dissipated - step_dissipated
                bad = monitor.check(q1, v1, t + h_try, net)
                if bad:
                    if fixed or getattr(stepper, "final_on_check", False):
                        out.status = "failed"
                        out.message = failure_message(
                            options, t + h_try, stats.steps + 1, h_try, bad, t
                        )
                        break
                    stats.rejected_monitor += 1
                    rejected_reason, rejected_kind = bad, monitor.refusal
                    h = h_try * control.CUT_ADAPTIVE
            if rejected_reason:
                stats.rejected_steps += 1
                successes_since_cut, after_rejection = 0, True
                if h < h_min or outcome.h_next == 0.0:
                    reason = (
                        rejected_reason
                        if outcome.h_next == 0.0
                        else rejected_reason + AT_SMALLEST_STEP
                    )
                    out.status = "failed"
                    if outcome.h_next != 0.0:
                        out.stalled_on = rejected_kind
                    out.message = failure_message(options, t, stats.steps, h_try, reason, t)
                    break
                continue
            stepper.accept()
            monitor.accept()
            work += step_work
            dissipated += step_dissipated
            t = target if t + h_try >= target * (1 - 1e-15) else t + h_try
            stats.steps += 1
            if t >= target:
                out.store(t, stepper.q, stepper.v, work, dissipated)
                sample += 1
            if outcome.h_next is not None:
                h = min(outcome.h_next, options.time_step)
            elif not fixed:
                h = control.next_step(
                    h,
                    h_try,
                    outcome.error,
                    previous_error,
                    after_rejection,
                    stepper.order,
                    options.time_step,
                )
                previous_error = max(outcome.error, control.FIRST_ERROR)
            elif h_try < options.time_step and h_try >= h * (1.0 - control.SLIVER):
                successes_since_cut += 1
                if successes_since_cut >= control.REGROW_AFTER:
                    h, successes_since_cut = min(2 * h, options.time_step), 0
            after_rejection = False
            if progress is not None and clock.perf_counter() - last_report > 0.2:
                last_report = clock.perf_counter()
                progress(t, end, stats.steps)
    except KeyboardInterrupt:
        out.status = "failed"
        out.message = (
            f"interrupted by the user at t = {t:.6g} s, step {stats.steps}; results so far are kept"
        )
    out.note = stepper.note
    stats.wall_time = clock.perf_counter() - started
    return out
