"""Benchmark concentrated moment loads: the C engine against the Python loop on the same runs.

Models (benchmarks/cases.py; tests/test_cengine_moments.py checks both):

- ``rollup``: scenes/cantilever_rollup.toml as a dynamic run (cases.rolled_cantilever): the end
  moment M = (pi/2) EI / L applied at t = 0 rolls a damped steel cantilever (8 elements,
  engineering + reissner) into a quarter circle; energy-conserving with error control, 0.4 s.
  From the command line: ``ancf run scenes/cantilever_rollup.toml --set 'analysis="dynamic"'
  --set loads[0].value=3141.592653589793 --set model.mass_damping=112 --set
  'beams.beam.damping={bending=1e-4}' --set beams.beam.elements=8 --set 'model.axial="engineering"'
  --set 'model.bending="reissner"' --set 'solver.integrator="energy-conserving"' --set
  solver.end_time=0.4``.
- ``pendulum``: the soft paper pendulum (4 elements) under gravity with a constant, a ramped and
  a harmonic moment (cases.moment_pendulum); generalized-alpha, h = 2 ms with error control, 1 s.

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
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

if not __package__:  # run as a file: the repository root instead of benchmarks/ on the path
    sys.path[0] = str(Path(__file__).resolve().parent.parent)

import numpy as np

from ancf_runtime import DynamicOptions, System, run_dynamic
from benchmarks import cases
from benchmarks.machine import run_banner
from benchmarks.markdown import aligned_table, three_digits


def rollup() -> tuple[System, DynamicOptions]:
    """The damped cantilever rolled into a quarter circle, and its scene's options."""
    scene, system = cases.rolled_cantilever()
    return system, scene.dynamic


def pendulum() -> tuple[System, DynamicOptions]:
    """The pendulum with a constant, a ramped and a harmonic moment, and its options."""
    system, _ = cases.moment_pendulum()
    return system, DynamicOptions(integrator="generalized-alpha", time_step=2e-3, end_time=1.0)


MODELS = {"rollup": rollup, "pendulum": pendulum}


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
