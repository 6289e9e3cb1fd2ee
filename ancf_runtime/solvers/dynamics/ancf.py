"""ANCF models in the Python loop: the System as a DynamicProblem, the samples as a Result."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...core.initial_state import InitialState
from ...core.probes import Probe
from ...core.results import Result, SolverStats, build_result
from ...core.system import System
from ..settings import DynamicOptions
from .driver import Trajectory, integrate
from .machines import ancf_problem


def full_states(
    system: System, times: np.ndarray, qbar: np.ndarray, vbar: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Full coordinates q = T(t) (D qbar + P b) and rates of stored reduced samples."""
    q = np.asarray((system.D @ qbar.T).T)
    qd = np.asarray((system.D @ vbar.T).T)
    if system.P.nnz:
        q += system.offset
    if system.rotating:  # the driven clamps' frames turn with time: every sample at once
        frames = system.frames
        qd = frames.to_full(qd, times) + frames.frame_velocity(q, times)
        q = frames.to_full(q, times)
    return q, qd


def trajectory_result(
    system: System,
    options: DynamicOptions,
    trajectory: Trajectory,
    stats: SolverStats,
    probes: tuple[Probe, ...],
    extra: dict,
) -> Result:
    """The Result of an ANCF run from its stored reduced samples."""
    times = np.array(trajectory.times)
    n = system.n
    qbar = np.array(trajectory.q).reshape(len(times), n)
    vbar = np.array(trajectory.v).reshape(len(times), n)
    q, qd = full_states(system, times, qbar, vbar)
    if trajectory.note:
        extra = {**extra, "note": trajectory.note}
    return build_result(
        "dynamic",
        system,
        times,
        q,
        qd,
        stats,
        probes=probes,
        external_work=np.array(trajectory.work),
        dissipated_work=np.array(trajectory.dissipated) if trajectory.dissipated else None,
        status=trajectory.status,
        message=trajectory.message,
        method=options.integrator,
        extra=extra,
    )


def run_segment_python(
    system: System,
    options: DynamicOptions,
    progress: Callable[[float, float, int], None] | None = None,
    start: InitialState | None = None,
) -> tuple[Trajectory, SolverStats]:
    """One run of an ANCF system in the Python loop (from `start`, or the reference)."""
    stats = SolverStats()
    return integrate(ancf_problem(system, start), options, stats, progress), stats
