"""The three analyses behind one small API; each returns a :class:`~.results.Result`.

system = System(model)
result = run_dynamic(system, DynamicOptions(end_time=2.0), probes)
result = run_static(system, load_steps=10)
result = run_modes(system, modes=6)
"""

from __future__ import annotations

from ..core.probes import Probe, checked_probes
from ..core.results import Result, SolverStats, build_result, warn_if_failed
from ..core.system import System
from .dynamics import run_dynamic
from .settings import DynamicOptions, ModalOptions, StaticOptions

__all__ = [
    "DynamicOptions",
    "ModalOptions",
    "StaticOptions",
    "run_dynamic",
    "run_modes",
    "run_static",
]


def run_static(
    system: System,
    options: StaticOptions | None = None,
    *,
    probes: tuple[Probe, ...] = (),
    **settings: float,
) -> Result:
    """Static equilibrium under the full loads, by Newton with adaptive load stepping; a
    failure returns a failed Result and warns (RunFailedWarning).

    options, or its fields as keywords (load_steps, tolerance, max_iterations, min_increment).
    Raises ModelError before any load step when the joints do not hold the model.
    """
    from .held import require_held
    from .static import solve_static

    probes = checked_probes(probes)
    require_held(system)
    options = options or StaticOptions(**settings)
    solution = solve_static(
        system,
        load_steps=options.load_steps,
        tolerance=options.tolerance,
        max_iterations=options.max_iterations,
        min_increment=options.min_increment,
    )
    stats = SolverStats(
        **{
            k: getattr(solution.stats, k)
            for k in SolverStats().as_dict()
            if hasattr(solution.stats, k)
        }
    )
    result = build_result(
        "static",
        system,
        solution.load_factor,
        solution.q,
        None,
        stats,
        probes=probes,
        status=solution.status,
        message=solution.message,
        method="newton-load-stepping",
    )
    warn_if_failed(result)
    return result


def run_modes(
    system: System,
    options: ModalOptions | None = None,
    *,
    probes: tuple[Probe, ...] = (),
    **settings: int,
) -> Result:
    """Natural frequencies and mode shapes about the reference configuration."""
    import time

    from .modal import solve_modes

    probes = checked_probes(probes)
    options = options or ModalOptions(**settings)
    start = time.perf_counter()
    solution = solve_modes(system, modes=options.modes)
    q_reference = system.expand(system.initial_state()[0])[None, :]
    stats = SolverStats(steps=1, factorizations=1, wall_time=time.perf_counter() - start)
    extra = {
        "frequencies_hz": solution.frequencies_hz,
        "mode_shapes": solution.shapes,
        "axial_fraction": solution.axial_fraction,
    }
    if solution.damping_ratios is not None:
        extra["damping_ratio"] = solution.damping_ratios
    return build_result(
        "modes",
        system,
        [0.0],
        q_reference,
        None,
        stats,
        probes=probes,
        method="eigh",
        extra=extra,
    )
