"""The floating-frame comparison's cases, settings and runs: ANCF or the floating frame."""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ancf_runtime import Beam, DynamicOptions, Probe, Result, System, run_dynamic
from ancf_runtime import floating_frame as ff

from ..cases import paper_pendulum, spin_up_beam

KANE_SPEEDS = (2.0, 4.0, 6.0, 10.0)  # rad/s, reached after T = 15 s


@dataclass(frozen=True)
class Case:
    """A scene of the comparison: how to build it, how long to run, what to record."""

    name: str
    title: str
    build: Callable[[int], tuple[System, Beam]]  # elements -> (system, beam)
    end_time: float

    def probes(self, beam: Beam) -> tuple[Probe, ...]:
        return (Probe("u", "deflection", beam.end_point),)


PENDULUM = Case("pendulum", "Paper pendulum, E = 68.95 GPa, 2 s", lambda n: paper_pendulum(n), 2.0)
SOFT = Case(
    "soft",
    "Paper pendulum, E = 6.895 GPa, 2 s",
    lambda n: paper_pendulum(n, youngs_modulus_factor=0.1),
    2.0,
)


def spin_up(speed: float) -> Case:
    """Kane's beam spun up to `speed` (rad/s) in 15 s, for 20 s."""
    return Case(
        f"kane{speed:g}",
        f"Kane spin-up to {speed:g} rad/s, 20 s",
        lambda n: spin_up_beam(speed, n),
        20.0,
    )


KANE6 = spin_up(6.0)


@dataclass(frozen=True)
class Setting:
    """One run: formulation (ancf or floating-frame variant) and its resolution."""

    formulation: str  # "ancf", "linear" or "stiffened"
    integrator: str
    time_step: float
    elements: int = 4  # ANCF mesh
    modes: int = 3  # floating frame
    spectral_radius: float = 0.9  # generalized-alpha (1: trapezoidal, used by the references)
    engine: str = "auto"  # the C stepping engine when the model qualifies, or "python"
    adaptive: bool = False  # fixed steps: the step is the knob of the sweep

    @property
    def label(self) -> str:
        engine = ", Python engine" if self.engine == "python" else ""
        if self.formulation == "ancf":
            return f"ANCF {self.elements} el, h={self.time_step:g}{engine}"
        modes = f"{self.modes} mode{'s' if self.modes > 1 else ''}"
        return f"FFR {self.formulation} {modes}, {self.integrator} h={self.time_step:g}{engine}"


def run(case: Case, setting: Setting, every_time: float) -> Result:
    """One simulation, sampled every `every_time` seconds."""
    every = max(1, round(every_time / setting.time_step))
    options = DynamicOptions(
        integrator=setting.integrator,
        time_step=setting.time_step,
        end_time=case.end_time,
        every=every,
        spectral_radius=setting.spectral_radius,
        engine=setting.engine,
        adaptive=setting.adaptive,
    )
    if setting.formulation == "ancf":
        system, beam = case.build(setting.elements)
        return run_dynamic(system, options, case.probes(beam))
    system, beam = case.build(4)
    return ff.simulate(
        system.model,
        modes=setting.modes,
        stiffening=setting.formulation == "stiffened",
        options=options,
        probes=case.probes(beam),
        backend=system.backend,
    )


def reference(case: Case, every_time: float) -> tuple[Result, float]:
    """Converged ANCF (32 elements, trapezoidal at a small step) and its estimated error."""
    step = 1e-4 if case.end_time <= 2 else 1e-3
    fine = run(
        case, Setting("ancf", "generalized-alpha", step, 32, spectral_radius=1.0), every_time
    )
    coarse = run(
        case, Setting("ancf", "generalized-alpha", 2 * step, 16, spectral_radius=1.0), every_time
    )
    return fine, deflection_error(coarse, fine)


def deflection_error(result: Result, ref: Result) -> float:
    """max |u2 - u2_ref| / max |u2_ref| over the reference's samples (inf if the run fails)."""
    u, u_ref = result.probes["u"][:, 1], ref.probes["u"][:, 1]
    if not result.ok or len(u) != len(u_ref) or not np.allclose(result.t, ref.t, atol=1e-9):
        return math.inf
    return float(np.abs(u - u_ref).max() / np.abs(u_ref).max())


def sweep(case: Case, quick: bool) -> list[Setting]:
    """The settings of the work-precision sweep of one case."""
    if case.end_time > 2:  # the spin-up
        ancf_steps, ffr_steps = (1e-2, 5e-3, 2e-3), (4e-2, 2e-2, 1e-2, 5e-3)
    else:
        ancf_steps, ffr_steps = (2e-3, 1e-3, 5e-4, 2.5e-4), (4e-3, 2e-3, 1e-3, 5e-4)
    elements = (2, 4, 8, 16)
    modes = (1, 2, 3, 4, 6)
    if quick:
        ancf_steps, ffr_steps, elements, modes = ancf_steps[1:3], ffr_steps[1:3], (4, 8), (2, 3)
    settings = [
        Setting("ancf", "generalized-alpha", h, elements=n, engine=engine)
        for engine in ("auto", "python")
        for n in elements
        for h in ancf_steps
    ]
    for variant, integrator in (
        ("stiffened", "energy-conserving"),
        ("stiffened", "rk4"),
        ("linear", "rk4"),
    ):
        settings += [Setting(variant, integrator, h, modes=n) for n in modes for h in ffr_steps]
    # the floating frame's Python loop, to compare with ANCF's Python engine (fewer modes)
    settings += [
        Setting("stiffened", "energy-conserving", h, modes=n, engine="python")
        for n in modes[1:4]
        for h in ffr_steps
    ]
    return settings


@dataclass(frozen=True)
class Measurement:
    setting: Setting
    error: float
    wall: float  # median of the integration wall times (SolverStats.wall_time)
    total: float  # median of the whole call (model setup, integration, results)
    engine: str  # the stepping loop that ran: "c" or "python"


def measure(case: Case, settings: list[Setting], repeat: int, every_time: float):
    ref, ref_error = reference(case, every_time)
    out = []
    for setting in settings:
        walls, totals, result, fallback = [], [], None, False
        for _ in range(repeat + 1):  # the first run warms up (compilation, caches)
            start = time.perf_counter()
            result = run(case, setting, every_time)
            totals.append(time.perf_counter() - start)
            walls.append(result.stats.wall_time)
            engine = result.extra.get("engine", "python")
            if setting.formulation == "ancf" and setting.engine == "auto" and engine == "python":
                fallback = True  # no C engine for this model: the python-engine settings cover it
                break
        if fallback:
            continue
        error = deflection_error(result, ref)
        out.append(
            Measurement(
                setting,
                error,
                statistics.median(walls[1:]),
                statistics.median(totals[1:]),
                engine,
            )
        )
        print(f"  {case.name}: {setting.label}: error {error:.3g}, wall {out[-1].wall:.4f} s")
    return out, ref_error
