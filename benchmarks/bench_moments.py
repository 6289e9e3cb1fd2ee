"""Benchmark concentrated moment loads: the C engine against the Python loop on the same runs.

Models (the ones tests/test_cengine_moments.py checks):

- ``cantilever``: a cantilever (the paper's aluminium section, L = 1 m, 8 elements) with
  Kelvin-Voigt bending damping (1 ms) and mass damping (25 1/s) under a constant tip moment
  M = (pi/2) EI / L applied at t = 0; it rolls into a quarter circle. Energy-conserving scheme,
  h = 1 ms with error control, 1.5 s.
- ``pendulum``: a pinned pendulum (E = 6.895 GPa, 4 elements) under gravity with a constant,
  a ramped and a harmonic moment; generalized-alpha, h = 2 ms with error control, 1 s.

For each model and engine the table gives the median over --repeats runs (default 3) of the
solver's own wall time (stats.wall_time: the time loop, not energies, probes or reactions) and
of the whole run_dynamic call, the engines run alternately in one process, and the ratio of the
medians. Steps and Newton iterations are those of the C run (the Python loop's are the same;
the tests check it), and the largest state difference between the engines relative to max |q|.

Run from the repository root: ``python benchmarks/bench_moments.py [--repeats N]`` (or
``python -m benchmarks.bench_moments``).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

if not __package__:  # run as a file: the repository root instead of benchmarks/ on the path
    sys.path[0] = str(Path(__file__).resolve().parent.parent)

import numpy as np

from ancf_runtime import Beam, DynamicOptions, Joint, Load, Model, System, run_dynamic
from ancf_runtime.core.damping import Damping
from ancf_runtime.core.profiles import Harmonic, Ramp
from benchmarks import cases
from benchmarks.machine import run_banner
from benchmarks.markdown import aligned_table, three_digits


def cantilever() -> tuple[System, DynamicOptions]:
    """The damped cantilever under a quarter-circle tip moment, and its options."""
    material, length = cases.PAPER, 1.0
    ei = material.youngs_modulus * material.second_moment
    model = Model(mass_damping=25.0)
    beam = model.add_beam(
        Beam("beam", (0.0, 0.0), (length, 0.0), 8, **material.params(), damping=Damping(0.0, 1e-3))
    )
    model.add_joint(Joint("clamp", beam.start_point))
    model.add_load(Load("moment", beam.end_point, 0.5 * math.pi * ei / length))
    options = DynamicOptions(integrator="energy-conserving", time_step=1e-3, end_time=1.5)
    return System(model), options


def pendulum() -> tuple[System, DynamicOptions]:
    """The pendulum with a constant, a ramped and a harmonic moment, and its options."""
    model = Model(gravity=(0.0, -cases.GRAVITY))
    arm = model.add_beam(Beam("arm", (0.0, 0.0), (1.0, 0.0), 4, **cases.PAPER_SOFT.params()))
    model.add_joint(Joint("pin", arm.start_point))
    model.add_load(Load("moment", arm.end_point, 2.0))
    model.add_load(Load("moment", arm.at(0.3), -1.5, time=Ramp(0.1)))
    model.add_load(Load("moment", arm.at(0.7), 1.0, time=Harmonic(3.0, 1.0, mean=0.5)))
    options = DynamicOptions(integrator="generalized-alpha", time_step=2e-3, end_time=1.0)
    return System(model), options


MODELS = {"cantilever": cantilever, "pendulum": pendulum}


def measure(name: str, repeats: int) -> list[str]:
    """One table row: medians of the solver and call wall times per engine, and their ratio."""
    system, options = MODELS[name]()
    solver: dict[str, list[float]] = {"c": [], "python": []}
    call: dict[str, list[float]] = {"c": [], "python": []}
    results = {}
    run_dynamic(system, replace(options, end_time=0.01))  # warm-up: compile, load
    for _ in range(repeats):
        for engine in ("c", "python"):
            engine_options = replace(options, engine=engine)
            started = time.perf_counter()
            result = run_dynamic(system, engine_options)
            call[engine].append(time.perf_counter() - started)
            solver[engine].append(result.stats.wall_time)
            assert result.ok and result.extra["engine"] == engine, result.message
            results[engine] = result
    c, python = results["c"], results["python"]
    difference = float(np.abs(c.q - python.q).max() / np.abs(python.q).max())
    median = {k: statistics.median(v) for k, v in solver.items()}
    median_call = {k: statistics.median(v) for k, v in call.items()}
    return [
        name,
        options.integrator,
        f"{c.stats.steps:,}",
        f"{c.stats.newton_iterations:,}",
        f"{1e3 * median['c']:.1f}",
        f"{1e3 * median['python']:.0f}",
        three_digits(median["python"] / median["c"]),
        f"{1e3 * median_call['c']:.0f}",
        f"{1e3 * median_call['python']:.0f}",
        f"{difference:.1e}",
    ]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs per engine (median)")
    parser.add_argument("--models", nargs="+", choices=sorted(MODELS), default=list(MODELS))
    arguments = parser.parse_args(argv)
    print(run_banner())
    headers = [
        "model",
        "integrator",
        "steps",
        "Newton it.",
        "C solver ms",
        "Python solver ms",
        "Python / C",
        "C call ms",
        "Python call ms",
        "max |dq| / max |q|",
    ]
    rows = [measure(name, arguments.repeats) for name in arguments.models]
    print(f"medians of {arguments.repeats} runs per engine")
    print("\n".join(aligned_table(headers, rows, right_from=2)))


if __name__ == "__main__":
    main()
