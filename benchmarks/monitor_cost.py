"""What the in-loop divergence monitor costs the Python time loop.

    python -m benchmarks.monitor_cost [--repeats 7]

The paper pendulum (4 elements, green-lagrange + exact, 2 s at a fixed h = 1 ms, full Newton)
in the Python loop, three ways round-robin: the monitor as it runs (stretch, finiteness and the
energy balance at every step), the monitor without its energy balance, and no monitor (its
check replaced by one that accepts everything: a measurement only, never a setting). CPU time
of the solve (time.process_time, less sensitive to a shared machine than wall time) and the
solver's wall time, medians. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

from ancf_runtime import DynamicOptions, run_dynamic
from ancf_runtime.solvers.dynamics import monitor

from .cases import paper_pendulum
from .machine import load_average


def _stretch_only(self, q, v, t, work) -> str:
    return self.problem.check(q, v, t)


def _nothing(self, q, v, t, work) -> str:
    return ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    system, _ = paper_pendulum()
    options = DynamicOptions(
        time_step=1e-3, end_time=2.0, adaptive=False, engine="python", newton="full"
    )
    checks = {
        "monitor (stretch, finiteness, energy every step)": monitor.DivergenceMonitor.check,
        "monitor without the energy balance": _stretch_only,
        "no monitor": _nothing,
    }
    cpu: dict[str, list[float]] = {k: [] for k in checks}
    wall: dict[str, list[float]] = {k: [] for k in checks}
    print(f"load average at the start: {load_average():.2f}", flush=True)
    original = monitor.DivergenceMonitor.check
    try:
        for _ in range(args.repeats + 1):  # the first round warms up
            for name, check in checks.items():
                monitor.DivergenceMonitor.check = check
                start = time.process_time()
                result = run_dynamic(system, options)
                cpu[name].append(time.process_time() - start)
                wall[name].append(result.stats.wall_time)
    finally:
        monitor.DivergenceMonitor.check = original
    base = statistics.median(cpu["no monitor"][1:])
    print("| check | CPU [s] | share of the run | solver wall [s] |")
    print("|---|---|---|---|")
    for name in checks:
        c = statistics.median(cpu[name][1:])
        share = (c - base) / c
        print(f"| {name} | {c:.3f} | {share:.0%} | {statistics.median(wall[name][1:]):.3f} |")
    print(f"load average at the end: {load_average():.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
