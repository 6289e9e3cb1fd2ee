"""Time integration: the Python loop (:mod:`.driver`) with its steppers, or the C engine.

``run_dynamic`` runs a model in the generated C engine (:mod:`..cengine`) when the model
and integrator qualify, else in the Python loop; ``options.engine`` forces either.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...core.initial_state import InitialState
from ...core.probes import Probe, checked_probes
from ...core.results import Result, warn_if_failed
from ...core.system import System
from ..settings import DynamicOptions
from .ancf import run_segment_python, trajectory_result
from .budget import check_budget, system_budget
from .takeover import Segment, through_folds

__all__ = ["DynamicOptions", "run_dynamic"]


def run_dynamic(
    system: System,
    options: DynamicOptions,
    probes: tuple[Probe, ...] = (),
    progress: Callable[[float, float, int], None] | None = None,
    start: InitialState | None = None,
) -> Result:
    """Integrate from the initial state (the reference, or `start`: full coordinates, rates
    and the start time) to options.end_time; a failure returns a failed Result and warns
    (RunFailedWarning). A run whose stored samples would exceed options.max_stored_mb is
    refused before it starts (OptionError naming every)."""
    probes = checked_probes(probes)
    check_budget(system_budget(system, options, probes), options)
    result = _integrate(system, options, probes, progress, start)
    warn_if_failed(result)
    return result


def _integrate(
    system: System,
    options: DynamicOptions,
    probes: tuple[Probe, ...],
    progress: Callable[[float, float, int], None] | None,
    start: InitialState | None,
) -> Result:
    run, extra = _segments(system, progress, options.end_time)
    trajectory, stats = run(options, start)
    trajectory, stats, windows = through_folds(system, options, trajectory, stats, run)
    if windows:
        extra["takeovers"] = np.array(windows)  # (windows, 2): from, to (s)
    return trajectory_result(system, options, trajectory, stats, probes, extra)


def _segments(
    system: System, progress: Callable[[float, float, int], None] | None, end_time: float
) -> tuple[Segment, dict]:
    """A runner of one run of the system, in the C engine when the model and integrator
    qualify (options.engine forces either), and the extra of the Result that it fills: the
    engine of the first run, the C calls, why not C. Progress is reported against the end
    of the whole run (end_time), whatever the run's own end."""
    extra: dict = {}

    def overall(t: float, end: float, steps: int) -> None:
        progress(t, end_time, steps)

    report = overall if progress is not None else None

    def run(options: DynamicOptions, start: InitialState | None):
        fallback = ""
        if options.engine != "python":
            from .. import cengine

            chosen, fallback = cengine.plan(system, options)  # found once per System
            if chosen is not None:
                trajectory, stats, calls = cengine.run_segment_c(
                    system, options, chosen, report, start
                )
                extra.setdefault("engine", "c")
                extra["engine_calls"] = extra.get("engine_calls", 0) + calls
                return trajectory, stats
            if options.engine == "c":
                raise ValueError(f"engine 'c' cannot run this model: {fallback}")
        if not extra:
            extra.update(engine="python", **({"engine_fallback": fallback} if fallback else {}))
        return run_segment_python(system, options, report, start)

    return run, extra
