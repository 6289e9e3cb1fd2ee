"""Benchmark the time loop: the C engine (generated C stepper) against the Python reference loop.

Model: a pendulum beam of N elements of the paper's element (aluminium, 0.45 m per element,
A = 25 cm^2, I = 1.3e-9 m^4; N = 4 is the paper's 1.8 m pendulum), pinned at its start,
falling from rest under gravity. The element length is the same at every N, so the physics per
element (and the Newton iterations per step) stays comparable and the cost per element shows the
scaling of the implementation. Integrators: generalized-alpha (full and modified Newton) and the
energy-conserving scheme at h = 1 ms, and RK4 at half its stability limit (RK4 is unstable at
1 ms on this beam: its limit is about 26 us at every N).

Per-step cost = (median wall time of a run of `steps` steps - median wall time of a run of zero
steps) / steps, so set-up (RK4's power iteration, compilation is excluded by a warm-up) does not
count; medians over --repeats runs (default 5). Runs store only the last state (every = steps),
and the time is the solver's own wall time (stats.wall_time): energies, probes and reactions
of the result are not part of it. Steps per run are sized from a pilot run to about 0.2 s (C)
and 0.5 s (Python), and to at least twice the set-up time.

Flop estimate per Newton iteration: 2.5 kflop per element for force and Jacobian (the issue's
figure; the generated count_ops of elastic_force is printed alongside) plus the banded LU and
solve of the reduced matrix (n unknowns, bandwidth b = 7: n (b + 2 b^2) for the LU, 6 n b for
the solve). "flop/cycle" is that estimate divided by the measured cycles at the nominal clock.

Run from the repository root: ``python benchmarks/bench_stepper.py [--quick]`` (or
``python -m benchmarks.bench_stepper``).
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

if not __package__:  # run as a file: the repository root instead of benchmarks/ on the path
    sys.path[0] = str(Path(__file__).resolve().parent.parent)

from ancf_runtime import DynamicOptions, Result, System
from ancf_runtime.solvers import cengine as cstepper
from ancf_runtime.solvers.dynamics import run_dynamic
from benchmarks.cases import chain
from benchmarks.machine import cpu_name, nominal_clock_hz, run_banner
from benchmarks.markdown import aligned_table, three_digits

DEFAULT_SIZES = (4, 64, 1_024, 16_384)
QUICK_SIZES = (4, 64, 1_024)
DEFAULT_REPEATS = 5
TIME_STEP = 1e-3
TARGET_SECONDS = {"c": 0.2, "python": 0.5}
MAX_STEPS = 50_000
ELEMENT_KFLOP = 2.5  # force + Jacobian per element (the estimate)
METHODS = (
    ("generalized-alpha", "full"),
    ("generalized-alpha", "modified"),
    ("energy-conserving", "full"),
    ("rk4", "full"),
)


def rk4_step(system: System) -> float:
    """Half the RK4 stability limit that the reference estimates at the start."""
    from ancf_runtime.core.results import SolverStats
    from ancf_runtime.solvers.dynamics.explicit import RungeKutta4
    from ancf_runtime.solvers.dynamics.machines import ancf_problem

    options = DynamicOptions(integrator="rk4")
    reference = RungeKutta4(ancf_problem(system), options, SolverStats())
    reference.initialize(0.0, *system.initial_state())
    return 0.5 * reference.guard.stable_step


@dataclass(frozen=True)
class Measurement:
    steps: int
    seconds_per_step: float
    iterations_per_step: float


def run(system: System, engine: str, integrator: str, newton: str, h: float, steps: int) -> Result:
    options = DynamicOptions(
        integrator=integrator,
        newton=newton,
        time_step=h,
        end_time=steps * h,
        every=max(steps, 1),
        engine=engine,
    )
    result = run_dynamic(system, options)
    assert result.ok, result.message
    assert result.extra["engine"] == engine, result.extra
    return result


def wall(system: System, engine: str, method: tuple[str, str], h: float, steps: int) -> float:
    return run(system, engine, *method, h, steps).stats.wall_time


def measure(
    system: System, engine: str, method: tuple[str, str], h: float, repeats: int
) -> Measurement:
    """Median per-step cost, set-up subtracted; runs last about max(target, 2 set-ups)."""
    wall(system, engine, method, h, 3)  # warm-up: compilation, caches
    base = statistics.median(wall(system, engine, method, h, 0) for _ in range(repeats))
    pilot_steps = 4  # grow the pilot until its steps clearly outlast the set-up
    while True:
        loop = wall(system, engine, method, h, pilot_steps) - base
        if loop > max(base, 0.02) or pilot_steps >= MAX_STEPS:
            break
        pilot_steps *= 4
    loop_seconds = max(TARGET_SECONDS[engine], 2 * base)
    steps = int(min(max(loop_seconds * pilot_steps / max(loop, 1e-9), 5), MAX_STEPS))
    samples, iterations = [], 0
    gc.disable()
    try:
        for _ in range(repeats):
            result = run(system, engine, *method, h, steps)
            samples.append(result.stats.wall_time)
            iterations = result.stats.newton_iterations
    finally:
        gc.enable()
    return Measurement(steps, (statistics.median(samples) - base) / steps, iterations / steps)


def iteration_kflop(system: System) -> float:
    """Flop estimate of one Newton iteration (kflop): elements, banded LU and solve."""
    n, b = system.n, system.layout.bandwidth
    return ELEMENT_KFLOP * system.n_elements + (n * (b + 2 * b * b) + 6 * n * b) / 1e3


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=None, help="element counts")
    parser.add_argument("--repeats", type=int, default=DEFAULT_REPEATS, help="runs per median")
    parser.add_argument("--quick", action="store_true", help=f"sizes {QUICK_SIZES}")
    parser.add_argument(
        "--no-python", action="store_true", help="time the C engine only (no Python loop)"
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    sizes = args.sizes or list(QUICK_SIZES if args.quick else DEFAULT_SIZES)
    engines = ("c",) if args.no_python else ("c", "python")
    clock_hz = nominal_clock_hz()
    print(run_banner())
    print(
        f"\nCPU {cpu_name()}, nominal clock {clock_hz / 1e9 if clock_hz else float('nan'):.2f} GHz."
    )
    rows, per_element = [], {}
    for elements in sizes:
        system = chain(elements)
        reason = cstepper.unsupported_reason(system, DynamicOptions())
        if reason:
            print(f"{elements} elements: the C engine does not run ({reason})")
            continue
        h_rk4 = rk4_step(system)
        kflop = iteration_kflop(system)
        for method in METHODS:
            h = h_rk4 if method[0] == "rk4" else TIME_STEP
            measured = {e: measure(system, e, method, h, args.repeats) for e in engines}
            c = measured["c"]
            per_element[(elements, method)] = c.seconds_per_step / elements
            label = method[0] + (" (modified)" if method[1] == "modified" else "")
            iteration_us = (
                c.seconds_per_step / c.iterations_per_step * 1e6 if c.iterations_per_step else None
            )
            flop_per_cycle = (
                kflop * 1e3 / (iteration_us * 1e-6 * clock_hz)
                if iteration_us and clock_hz and method[1] == "full" and method[0] != "rk4"
                else None
            )
            python = measured.get("python")
            rows.append(
                [
                    f"{elements:,}",
                    label,
                    f"{h:.3g}",
                    f"{c.iterations_per_step:.2f}" if c.iterations_per_step else "-",
                    three_digits(c.seconds_per_step * 1e6),
                    three_digits(c.seconds_per_step / elements * 1e6),
                    three_digits(iteration_us / elements) if iteration_us else "-",
                    three_digits(python.seconds_per_step * 1e6) if python else "-",
                    f"{python.seconds_per_step / c.seconds_per_step:.0f}x" if python else "-",
                    f"{kflop:.0f}" if flop_per_cycle else "-",
                    f"{flop_per_cycle:.2f}" if flop_per_cycle else "-",
                ]
            )
            print(f"  measured {elements} elements, {label}", file=sys.stderr)
    headers = [
        "elements",
        "integrator",
        "h (s)",
        "Newton it/step",
        "C us/step",
        "C us/step/el",
        "C us/it/el",
        "Python us/step",
        "Python/C",
        "kflop/it (est.)",
        "flop/cycle",
    ]
    print()
    print("\n".join(aligned_table(headers, rows, 2)))
    largest = max((n for n, _ in per_element), default=None)
    if largest and 64 in {n for n, _ in per_element}:
        print(f"\nC time per step per element, {largest:,} vs 64 elements:")
        for method in METHODS:
            if (largest, method) in per_element and (64, method) in per_element:
                ratio = per_element[(largest, method)] / per_element[(64, method)]
                print(f"  {method[0]} ({method[1]} Newton): {ratio:.2f}x")
    if sizes:
        counts = chain(4).groups[0].module.operation_counts["elastic_force"]
        print(
            f"\nGenerated elastic_force (count_ops): {counts['required']} force + "
            f"{counts['jacobian']} Jacobian operations per element; the estimate uses "
            f"{ELEMENT_KFLOP} kflop per element plus the banded LU and solve."
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
