"""Time integration: the Python loop (:mod:`.driver`) with its steppers, or the C engine.

``run_dynamic`` runs a model in the generated C engine (:mod:`..cengine`) when the model
and integrator qualify, else in the Python loop; ``options.engine`` forces either.
"""

from __future__ import annotations

from collections.abc import Callable

from ...core.initial_state import InitialState
from ...core.probes import Probe, checked_probes
from ...core.results import Result, warn_if_failed
from ...core.system import System
from ..settings import DynamicOptions
from .ancf import run_python
from .budget import check_budget, system_budget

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
    engine_extra = {"engine": "python"}
    if options.engine != "python":
        from .. import cengine

        chosen, fallback = cengine.plan(system, options)
        if chosen is not None:
            return cengine.run_dynamic_c(system, options, probes, progress, start, chosen)
        if options.engine == "c":
            raise ValueError(f"engine 'c' cannot run this model: {fallback}")
        engine_extra["engine_fallback"] = fallback
    return run_python(system, options, probes, progress, engine_extra, start)
