"""The settings swept on a scene, and their measurement: warm-up, then round-robin timed runs."""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .reference import Reference, max_tip_error
from .runs import NEWTON_TOLERANCE, Measurement, run_exudyn, run_ours
from .scenes import Scene, build_ours, peer

STEPS = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5)  # 6.25e-5: to bracket 1e-5 m
QUICK_STEPS = (4e-3, 1e-3, 2.5e-4)
# Error control (generalized-alpha and energy-conserving, adaptive = true): the swept
# error_tolerance, and the first and largest step (the largest swept fixed step).
ERROR_TOLERANCES = (1e-3, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8)
# (measured: a tip error of 1e-5 m on the 4-element pendulum needs an error_tolerance near 1e-8)
QUICK_ERROR_TOLERANCES = (1e-3, 1e-4, 1e-5)
ADAPTIVE_LARGEST_STEP = STEPS[0]
ERROR_CONTROL_CURVES = {
    ("generalized-alpha", "full"): "ours GA error control",
    ("energy-conserving", "full"): "ours EC error control",
    ("generalized-alpha", "modified"): "ours GA error control, modified Newton",
    ("generalized-alpha", "auto"): "ours GA error control, auto Newton (defaults)",
}
DEFAULTS_CURVE = "ours GA error control, auto Newton (defaults)"
RK4_STABILITY = 2.785
RK4_SAFETY = 0.8
RK4_MAX_STEPS = 600_000
SLOW_SECONDS = 10.0
SLOW_REPEATS = 3
VERY_SLOW_SECONDS = 60.0  # a warm-up beyond this is the only run (keeps the full run < 15 min)
DIVERGED_METRES = 1e3  # a max tip error beyond this on a "successful" run: it diverged


@dataclass
class Point:
    """One setting of the sweep: how to run it, and what its runs measured."""

    scene: str
    code: str
    integrator: str
    setting: str
    step: float | None
    tolerance: float | None
    elements: int
    backend: str
    requested_engine: str
    runner: Callable[[], Measurement]
    curve: str
    walls: list[float] = field(default_factory=list)
    calls: list[float] = field(default_factory=list)
    repeats: int = 5
    first: Measurement | None = None
    error: float = math.nan
    note: str = ""
    diverged: bool = False

    @property
    def usable(self) -> bool:
        """A successful, non-diverged run with a finite error (goes into curves and ratios)."""
        return self.first is not None and self.first.ok and not self.diverged

    @property
    def wall(self) -> float:
        return statistics.median(self.walls) if self.walls else math.nan

    @property
    def call(self) -> float | None:
        return statistics.median(self.calls) if self.calls else None


def rk4_limit(scene: Scene) -> float:
    """2.785 / omega_max of the linearized model at the initial state (dense eigenproblem)."""
    import scipy.linalg

    system, _ = build_ours(scene)
    q0, _ = system.initial_state()
    _, storage = system.residual(q0, 0.0, jacobian=True)
    stiffness = system.layout.to_sparse(storage).toarray()
    mass = system.mass
    mass = mass.toarray() if hasattr(mass, "toarray") else np.asarray(mass)
    omega = math.sqrt(max(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)))
    return RK4_STABILITY / omega


def largest_rk4_step(limit: float) -> float:
    """RK4_SAFETY x the stability limit rounded down to 3 significant digits: the largest step
    a user would take."""
    step = RK4_SAFETY * limit
    unit = 10.0 ** (math.floor(math.log10(step)) - 2)
    return float(f"{math.floor(step / unit) * unit:.3g}")


def rk4_steps(steps: tuple[float, ...], limit: float) -> list[float]:
    """RK4's steps, largest first: the swept steps below RK4_SAFETY x the limit (else the
    largest h = 1.25e-4 / 2^k below it), led by largest_rk4_step when it is above them all."""
    stable = [h for h in steps if h <= RK4_SAFETY * limit]
    if not stable:
        candidates = [1.25e-4 / 2**k for k in range(1, 8)]
        stable = [h for h in candidates if h <= RK4_SAFETY * limit][:1]
    largest = largest_rk4_step(limit)
    on_ladder = bool(stable) and largest <= max(stable) * (1 + 1e-9)
    return stable if on_ladder else [largest, *stable]


def points_of(scene: Scene, steps: tuple[float, ...], quick: bool, repeats: int) -> list[Point]:
    """The sweep of one scene."""
    n = scene.elements
    out: list[Point] = []

    def ours(
        integrator: str,
        step: float,
        *,
        tolerance: float | None = None,
        error_tolerance: float | None = None,
        newton: str = "full",
        backend: str = "c",
        engine: str = "c",
        curve: str | None = None,
        note: str = "",
    ) -> None:
        setting = f"h={step:g}" if tolerance is None else f"tol={tolerance:g}"
        if error_tolerance is not None:
            setting = f"err={error_tolerance:g}"
        if newton != "full":
            setting += f", {newton} Newton"
        out.append(
            Point(
                scene.key,
                "ours",
                integrator,
                setting,
                step,
                tolerance,
                n,
                backend,
                engine,
                lambda: run_ours(
                    scene,
                    integrator,
                    step,
                    tolerance=NEWTON_TOLERANCE if tolerance is None else tolerance,
                    backend=backend,
                    engine=engine,
                    every=None if tolerance is None else 10,
                    error_tolerance=error_tolerance,
                    newton=newton,
                ),
                curve or f"ours {integrator}",
                repeats=repeats,
                note=note,
            )
        )

    for h in steps:
        ours("generalized-alpha", h)
        ours("energy-conserving", h)
        ours("generalized-alpha", h, newton="modified", curve="ours GA modified Newton")
        ours("generalized-alpha", h, newton="auto", curve="ours GA auto Newton")
        if peer is not None:
            out.append(
                Point(
                    scene.key,
                    "exudyn",
                    "generalized-alpha",
                    f"h={h:g}",
                    h,
                    None,
                    n,
                    "C++",
                    "exudyn",
                    lambda h=h: run_exudyn(scene, h),
                    "Exudyn generalized-alpha",
                    repeats=repeats,
                )
            )
    for (integrator, newton), curve in ERROR_CONTROL_CURVES.items():
        for tol in QUICK_ERROR_TOLERANCES if quick else ERROR_TOLERANCES:
            ours(
                integrator,
                ADAPTIVE_LARGEST_STEP,
                error_tolerance=tol,
                newton=newton,
                curve=curve,
            )
    if quick:
        return out
    # RK4 where stable: at 0.8 x its limit and at the swept steps below (rk4_steps).
    limit = rk4_limit(scene)
    for h in rk4_steps(steps, limit):
        if scene.end_time / h <= RK4_MAX_STEPS:
            largest = "0.8 x " if h == largest_rk4_step(limit) else ""
            ours("rk4", h, note=f"{largest}limit {limit:.3g} s")
    for tol in scene.adaptive_tolerances:
        ours("adaptive-explicit", 1e-3, tolerance=tol, engine="python")
    if scene.key == "pendulum4":  # one point on the Python loop and on the NumPy kernels
        ours("generalized-alpha", 1e-3, engine="python", curve="ours GA, python engine")
        ours(
            "generalized-alpha",
            1e-3,
            backend="numpy",
            engine="python",
            curve="ours GA, numpy backend",
        )
    return out


def measure(points: list[Point], ref: Reference) -> None:
    """Warm-up every point (error, statistics), then round-robin timed runs."""
    for p in points:
        m = p.runner()
        p.first = m
        p.error = max_tip_error(ref, m) if m.ok else math.nan
        notes = [p.note] if p.note else []
        if m.ok and not (p.error < DIVERGED_METRES):
            p.diverged = True
            notes.append("DIVERGED although the run reports status ok")
        if m.wall > SLOW_SECONDS or p.diverged:
            very_slow = m.wall > VERY_SLOW_SECONDS or p.diverged
            p.repeats = 1 if very_slow else min(p.repeats, SLOW_REPEATS)
            p.walls.append(m.wall)
            if m.call is not None:
                p.calls.append(m.call)
            notes.append(
                f"slow: {p.repeats} run{'s' if p.repeats > 1 else ''}, the warm-up "
                + ("is the only one" if p.repeats == 1 else "counts as the first")
            )
        p.note = "; ".join(notes)
        print(
            f"  warm-up {p.code:6s} {p.integrator:18s} {p.setting:12s} {p.backend:5s} "
            f"{m.engine:6s} wall {m.wall:8.4f} s  err {p.error:.3e}  steps {m.steps}"
            + ("" if m.ok else f"  FAILED: {m.message[:120]}"),
            flush=True,
        )
    rounds = max((p.repeats for p in points), default=0)
    for r in range(rounds):
        for p in points:
            if len(p.walls) >= p.repeats or not p.usable:
                continue
            m = p.runner()
            p.walls.append(m.wall)
            if m.call is not None:
                p.calls.append(m.call)
        print(f"  timed round {r + 1}/{rounds} done", flush=True)
