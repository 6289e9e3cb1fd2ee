"""One run of a benchmark setting, ours or Exudyn's: its wall time, statistics and tip."""

from __future__ import annotations

import dataclasses
import gc
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ancf_runtime import DynamicOptions, run_dynamic

from .scenes import Scene, build_exudyn, build_ours, exudyn_settings, peer

OUTPUT_INTERVAL = 0.02  # s; a multiple of every swept step
SPECTRAL_RADIUS = 0.9  # ours and Exudyn's generalized-alpha
NEWTON_TOLERANCE = 1e-8  # ours: DynamicOptions default (increment relative to the state)


@dataclass
class Measurement:
    """One run: timing, statistics and the tip samples."""

    wall: float
    ok: bool
    steps: int
    rejected: int | None
    newton: int | None
    time: np.ndarray
    tip: np.ndarray
    call: float | None = None
    nominal_steps: int | None = None
    jacobians: int | None = None
    engine: str = ""
    message: str = ""


def _has_engine_option() -> bool:
    return any(f.name == "engine" for f in dataclasses.fields(DynamicOptions))


def run_ours(
    scene: Scene,
    integrator: str,
    step: float,
    tolerance: float = NEWTON_TOLERANCE,
    backend: str = "c",
    engine: str | None = None,
    every: int | None = None,
    spectral_radius: float = SPECTRAL_RADIUS,
    tip_velocity: bool = False,
    error_tolerance: float | None = None,
    newton: str = "full",
) -> Measurement:
    """Build (untimed) and run our model once: fixed steps, or with error_tolerance the
    error-controlled scheme (adaptive-explicit always controls its step; `step` is then the
    first and largest step); newton: "full", "modified" or "auto"."""
    system, probes = build_ours(scene, backend)
    if every is None:
        every = max(1, round(OUTPUT_INTERVAL / step))
    kwargs: dict[str, Any] = {}
    if engine is not None and _has_engine_option():
        kwargs["engine"] = engine
    if integrator == "adaptive-explicit" and error_tolerance is None:
        error_tolerance, tolerance = tolerance, NEWTON_TOLERANCE
    options = DynamicOptions(
        integrator=integrator,
        time_step=step,
        end_time=scene.end_time,
        adaptive=error_tolerance is not None,
        error_tolerance=error_tolerance if error_tolerance is not None else 1e-4,
        tolerance=tolerance,
        spectral_radius=spectral_radius,
        every=every,
        newton=newton,
        **kwargs,
    )
    gc.collect()
    start = time.perf_counter()
    result = run_dynamic(system, options, probes if tip_velocity else probes[:1])
    call = time.perf_counter() - start
    stats = result.stats
    measurement = Measurement(
        wall=stats.wall_time,
        ok=result.ok,
        steps=stats.steps,
        rejected=stats.rejected_steps,
        newton=stats.newton_iterations,
        time=np.asarray(result.time),
        tip=np.asarray(result.probes["tip"]),
        call=call,
        engine=str(result.extra.get("engine", "python")),
        message=result.message,
    )
    if tip_velocity:
        measurement.jacobians = None
        measurement.tip = np.hstack([measurement.tip, result.probes["tip_velocity"]])
    return measurement


def run_exudyn(scene: Scene, step: float, settings: Any = None) -> Measurement:
    """Build and assemble (untimed), then one timed SolveDynamic."""
    model = build_exudyn(scene)
    gc.collect()
    run = peer.solve(
        model, settings or exudyn_settings(scene), step, scene.end_time, OUTPUT_INTERVAL
    )
    return Measurement(
        wall=run.wall,
        ok=run.ok,
        steps=run.steps,
        rejected=None,
        newton=run.newton_iterations,
        time=run.time,
        tip=run.tip,
        nominal_steps=run.nominal_steps,
        jacobians=run.jacobians,
        engine="exudyn",
        message=run.message,
    )


# ---------------------------------------------------------------------------------- reference
