"""The start state of a dynamic scene: a restart from a stored result, or the static
equilibrium under the loads and gravity, released at t = 0 ([initial] from / static)."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from .scene import Scene, SceneError

if TYPE_CHECKING:
    from ..core.initial_state import InitialState
    from ..core.results import Result
    from ..core.system import System


def prepare_start(scene: Scene, system: System) -> tuple[System, InitialState] | Result:
    """(the system to integrate, its start state), or the failed Result of a static start that
    did not converge. A restart that does not fit the model raises SceneError."""
    from ..core.initial_state import InitialState, from_result

    settings = scene.initial
    if settings.source is not None:
        try:
            start = from_result(settings.source, settings.at)
            start.reduced(system)
        except ValueError as error:
            raise SceneError(scene.path, "initial.from", str(error)) from None
        return system, start
    from ..core.system import System
    from ..solvers.analyses import solve_equilibrium

    static = solve_equilibrium(system, settings.static_options)
    if not static.ok:
        return _failed_start(scene, system, static)
    start = InitialState(static.final, np.zeros(system.n_full), 0.0)
    if settings.release and scene.model.loads:
        released = dataclasses.replace(scene.model, loads=[])
        system = System(released, system.backend)
    return system, start


def _failed_start(scene: Scene, system: System, static) -> Result:
    from ..core.results import SolverStats, build_result

    return build_result(
        "dynamic",
        system,
        [0.0],
        static.q[-1:],
        np.zeros((1, system.n_full)),
        SolverStats(),
        probes=scene.probes,
        status="failed",
        message=f"the initial static equilibrium ([initial] static = true) failed: {static.message}",
        method=scene.dynamic.integrator,
    )
