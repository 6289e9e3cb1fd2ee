"""Where generalized-alpha finds no step, the energy-conserving scheme takes over for a while.

A very soft beam can fold inside an element (|r'| -> 0): its bending stiffness with the exact
curvature grows as 1/|r'|^6, and the motion has time scales of 1e-10 s there. The step
equations of generalized-alpha then gain energy at every step size that error control tries
(its energy balance is not a property of the scheme), and the run stalls at the smallest step
(measured: the 32-element Berzeri-Shabana pendulum at t = 11.25 s, the tip element folded to
|r'| = 0.003, every step down to 1.4e-10 s gaining more than error_tolerance x the energy
scale). The energy-conserving scheme cannot gain energy by construction: from the same state it
passes the fold (0.2 s in 5,101 steps, |dE| = 3.6e-9 J). So a run of generalized-alpha with
error control that stalls is continued by the energy-conserving scheme from its last stored
sample (not from the last accepted state: the accepted steps just before the stall already
carry the energy error, and from there the energy-conserving scheme finds no step either),
over TAKEOVER_STEPS x time_step to a sample time, and then by generalized-alpha again,
restarted there with the consistent acceleration. The samples stay on their grid. Fixed steps
never take over: they stop at their first bad step, as they must.
"""

from __future__ import annotations

import math
import time as clock
from collections.abc import Callable
from dataclasses import fields, replace

from ...core.errors import OptionError
from ...core.initial_state import InitialState
from ...core.results import SolverStats
from ...core.system import System
from ..failures import failure_words, hints, takeover_hints
from ..settings import DynamicOptions
from .driver import Trajectory

#: The takeover's window, in largest steps (time_step): a fold of the Berzeri-Shabana pendulum
#: lasts a few ms at time_step = 1 ms.
TAKEOVER_STEPS = 50
#: At most this many takeovers in a run; then the run fails with generalized-alpha's words.
MAX_TAKEOVERS = 50
TAKEOVER_INTEGRATOR = "energy-conserving"
#: The stall taken over: every step down to the smallest gained more energy than error control
#: allows (a stall for any other reason, a stretch beyond any beam's, a NaN, is no fold).
STALL = "energy_gain"

#: A segment runner: (options, start) -> the trajectory and statistics of one run.
Segment = Callable[[DynamicOptions, InitialState], tuple[Trajectory, SolverStats]]


def may_take_over(options: DynamicOptions) -> bool:
    """The runs that the energy-conserving scheme may continue: generalized-alpha with error
    control."""
    return options.integrator == "generalized-alpha" and options.adaptive


def through_folds(
    system: System,
    options: DynamicOptions,
    trajectory: Trajectory,
    stats: SolverStats,
    run: Segment,
) -> tuple[Trajectory, SolverStats, list[tuple[float, float]]]:
    """Continue a stalled generalized-alpha run (see the module) until it ends, or fails in a
    way no takeover helps; the joined trajectory, the summed statistics and the takeover
    windows (t_from, t_to)."""
    windows: list[tuple[float, float]] = []
    started = clock.perf_counter() - stats.wall_time
    interval = options.every * options.time_step
    while (
        may_take_over(options) and trajectory.stalled_on == STALL and len(windows) < MAX_TAKEOVERS
    ):
        t_from = float(trajectory.times[-1])
        t_to = min(
            options.end_time,
            math.ceil((t_from + TAKEOVER_STEPS * options.time_step) / interval - 1e-9) * interval,
        )
        budget = _remaining(options, stats, started)
        if budget is None:
            break
        stalled_words = failure_words(trajectory.message)
        rescue_options = replace(budget, integrator=TAKEOVER_INTEGRATOR, end_time=t_to)
        rescue, rescue_stats = run(rescue_options, _last_sample(system, trajectory))
        trajectory = _joined(trajectory, rescue)
        stats = _summed(stats, rescue_stats, takeovers=1)
        windows.append((t_from, float(trajectory.times[-1])))
        if rescue.status != "ok":
            advice = f"Try {hints(rescue_options)}."
            trajectory.message = (
                f"{rescue.message.replace(advice, f'Try {takeover_hints(options)}.')} The "
                f"energy-conserving scheme had taken over from generalized-alpha at "
                f"t = {t_from:.6g} s, where {stalled_words}."
            )
            break
        if t_to >= options.end_time:
            break
        budget = _remaining(options, stats, started)
        if budget is None:
            trajectory.status = "failed"
            trajectory.message = (
                f"the run has too little left of max_steps = {options.max_steps} step attempts "
                f"or max_wall_time = {options.max_wall_time:g} s at t = {t_to:.6g} s, where the "
                f"energy-conserving scheme had taken over from generalized-alpha (at "
                f"t = {t_from:.6g} s, where {stalled_words}); results so far are kept"
            )
            break
        resumed, resumed_stats = run(budget, _last_sample(system, trajectory))
        trajectory = _joined(trajectory, resumed)
        stats = _summed(stats, resumed_stats)
    if windows:
        trajectory.note = _note(windows, trajectory.note)
    return trajectory, stats, windows


def _remaining(options: DynamicOptions, stats: SolverStats, started: float):
    """The options with what is left of max_steps and max_wall_time (None: too little left,
    fewer steps than end_time / time_step, or no time)."""
    steps = options.max_steps - stats.steps - stats.rejected_steps
    wall = options.max_wall_time - (clock.perf_counter() - started)
    if steps <= 0 or wall <= 0.0:
        return None
    try:
        return replace(options, max_steps=steps, max_wall_time=wall)
    except OptionError:
        return None


def _last_sample(system: System, trajectory: Trajectory) -> InitialState:
    """The full state of the last stored sample."""
    t, q, v = trajectory.times[-1], trajectory.q[-1], trajectory.v[-1]
    return InitialState(system.expand(q, t), system.expand_rate(v, t, q), t)


def _joined(before: Trajectory, after: Trajectory) -> Trajectory:
    """`after`, a run from before's last sample, appended to `before`: its first row (that
    sample again) is dropped, and its work and dissipated work continue from before's."""
    work, dissipated = before.work[-1], before.dissipated[-1]
    return Trajectory(
        times=[*before.times, *after.times[1:]],
        q=[*before.q, *after.q[1:]],
        v=[*before.v, *after.v[1:]],
        work=[*before.work, *(w + work for w in after.work[1:])],
        dissipated=[*before.dissipated, *(d + dissipated for d in after.dissipated[1:])],
        status=after.status,
        message=after.message,
        note=after.note or before.note,
        stalled_on=after.stalled_on,
    )


def _summed(first: SolverStats, second: SolverStats, takeovers: int = 0) -> SolverStats:
    total = SolverStats(
        **{f.name: getattr(first, f.name) + getattr(second, f.name) for f in fields(SolverStats)}
    )
    total.takeovers += takeovers
    return total


def _note(windows: list[tuple[float, float]], note: str) -> str:
    span = sum(t_to - t_from for t_from, t_to in windows)
    first = windows[0]
    text = (
        f"generalized-alpha found no acceptable step {len(windows)} time(s) (where a beam "
        f"folds); the energy-conserving scheme took over for {span:.4g} s in all (first from "
        f"t = {first[0]:.6g} to {first[1]:.6g} s)"
    )
    return f"{note}; {text}" if note else text
