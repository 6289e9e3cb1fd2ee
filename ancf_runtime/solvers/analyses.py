"""The three analyses behind one small API; each returns a :class:`~.results.Result`.

system = System(model)
result = run_dynamic(system, DynamicOptions(end_time=2.0), probes)
result = run_static(system, load_steps=10)
result = run_modes(system, modes=6, about="static")
result = run_buckling(system, modes=4)
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np

from ..core.probes import Probe, checked_probes
from ..core.results import Result, SolverStats, build_result, warn_if_failed
from ..core.system import System
from .continuation import solve_arc_length
from .dynamics import run_dynamic
from .settings import BucklingOptions, DynamicOptions, ModalOptions, StaticOptions
from .static import StaticSolution, solve_static

__all__ = [
    "BucklingOptions",
    "DynamicOptions",
    "ModalOptions",
    "StaticOptions",
    "run_buckling",
    "run_dynamic",
    "run_modes",
    "run_static",
]


def solve_equilibrium(system: System, options: StaticOptions) -> StaticSolution:
    """The static equilibrium path under the full loads, by the options' path following."""
    solve = solve_arc_length if options.continuation == "arc-length" else solve_static
    return solve(
        system,
        load_steps=options.load_steps,
        tolerance=options.tolerance,
        max_iterations=options.max_iterations,
        min_increment=options.min_increment,
        max_load_step=options.max_load_step,
        follow_unstable=options.follow_unstable,
        max_steps=options.max_steps,
    )


def _static_stats(solution: StaticSolution) -> SolverStats:
    return SolverStats(
        **{
            k: getattr(solution.stats, k)
            for k in SolverStats().as_dict()
            if hasattr(solution.stats, k)
        }
    )


def run_static(
    system: System,
    options: StaticOptions | None = None,
    *,
    probes: tuple[Probe, ...] = (),
    **settings: Any,
) -> Result:
    """Static equilibrium under the full loads, by Newton with adaptive load stepping or
    arc-length continuation (continuation = "arc-length"); a failure returns a failed Result
    and warns (RunFailedWarning).

    options, or its fields as keywords (continuation, load_steps, tolerance, max_iterations,
    max_load_step, follow_unstable, max_steps, ...). The result holds the stability of every sample
    (extra["negative_eigenvalues"]). Raises ModelError before any load step when the joints do
    not hold the model.
    """
    from .held import require_held

    probes = checked_probes(probes)
    require_held(system)
    options = options or StaticOptions(**settings)
    solution = solve_equilibrium(system, options)
    result = build_result(
        "static",
        system,
        solution.load_factor,
        solution.q,
        None,
        _static_stats(solution),
        probes=probes,
        status=solution.status,
        message=solution.message,
        method=solution.method,
        extra=solution.extra(),
    )
    warn_if_failed(result)
    return result


def _base_state(
    system: System, about: str, options: StaticOptions
) -> tuple[np.ndarray, float, StaticSolution | None]:
    """(qbar, load factor, static solution) of the state that modes and buckling linearize
    about: the stress-free reference, or the static equilibrium under the full loads (whose
    stability the linearized analysis itself reports, so an unstable one is kept)."""
    if about == "reference":
        return system.initial_state()[0], 0.0, None
    solution = solve_equilibrium(system, replace(options, follow_unstable=True))
    return solution.qbar[-1], float(solution.load_factor[-1]), solution


def _static_failure(analysis: str, static: StaticSolution) -> str:
    return f"{analysis} about the static state: {static.message}"


def run_modes(
    system: System,
    options: ModalOptions | None = None,
    *,
    probes: tuple[Probe, ...] = (),
    **settings: Any,
) -> Result:
    """Natural frequencies and mode shapes about the reference or a static equilibrium.

    options, or its fields as keywords (modes, about). omega^2 keeps its sign: unstable modes
    are negative frequencies, counted in the message.
    """
    from .modal import solve_modes

    probes = checked_probes(probes)
    options = options or ModalOptions(**settings)
    start = time.perf_counter()
    qbar, load_factor, static = _base_state(system, options.about, options.static)
    if static is not None and not static.ok:
        return _failed_linearization("modes", system, static, probes, start)
    solution = solve_modes(system, modes=options.modes, qbar=qbar, load_factor=load_factor)
    unstable = int(np.count_nonzero(solution.unstable))
    message = ""
    if solution.negative_eigenvalues:
        message = (
            f"the state is unstable: {solution.negative_eigenvalues} mode(s) with omega^2 < 0 "
            "(reported as negative frequencies, their growth rates)"
        )
    stats = _linearization_stats(static, start)
    extra = {
        "frequencies_hz": solution.frequencies_hz,
        "omega_squared": solution.omega_squared,
        "mode_shapes": solution.shapes,
        "axial_fraction": solution.axial_fraction,
        "about": options.about,
        "unstable_modes": unstable,
        "negative_eigenvalues": solution.negative_eigenvalues,
    }
    if solution.damping_ratios is not None:
        extra["damping_ratio"] = solution.damping_ratios
    return build_result(
        "modes",
        system,
        [load_factor],
        system.expand(qbar)[None, :],
        None,
        stats,
        probes=probes,
        message=message,
        method="shift-invert",
        extra=extra,
    )


def run_buckling(
    system: System,
    options: BucklingOptions | None = None,
    *,
    probes: tuple[Probe, ...] = (),
    **settings: Any,
) -> Result:
    """Linear buckling: the lowest critical load factors of the loads and their mode shapes,
    about the reference or a static equilibrium under the full loads."""
    from .buckling import solve_buckling

    probes = checked_probes(probes)
    options = options or BucklingOptions(**settings)
    start = time.perf_counter()
    qbar, load_factor, static = _base_state(system, options.about, options.static)
    if static is not None and not static.ok:
        return _failed_linearization("buckling", system, static, probes, start)
    solution = solve_buckling(system, modes=options.modes, qbar=qbar, load_factor=load_factor)
    message = ""
    if not len(solution.factors):
        message = "no positive critical load factor: these loads buckle nothing"
    return build_result(
        "buckling",
        system,
        [load_factor],
        system.expand(qbar)[None, :],
        None,
        _linearization_stats(static, start),
        probes=probes,
        message=message,
        method="linear-buckling",
        extra={
            "buckling_factors": solution.factors,
            "buckling_modes": solution.shapes,
            "about": options.about,
            "negative_eigenvalues": solution.negative_eigenvalues,
        },
    )


def _linearization_stats(static: StaticSolution | None, start: float) -> SolverStats:
    stats = SolverStats(steps=1, factorizations=1)
    if static is not None:
        stats = _static_stats(static)
    stats.wall_time = time.perf_counter() - start
    return stats


def _failed_linearization(
    analysis: str, system: System, static: StaticSolution, probes: tuple[Probe, ...], start: float
) -> Result:
    """The failed result of modes or buckling whose static state was not found (it warns)."""
    result = build_result(
        analysis,
        system,
        static.load_factor[-1:],
        static.q[-1:],
        None,
        _linearization_stats(static, start),
        probes=probes,
        status="failed",
        message=_static_failure(analysis, static),
        method=static.method,
    )
    warn_if_failed(result, stacklevel=3)
    return result
