"""Newton's Jacobian reuse side by side: full, modified and auto Newton on the same runs.

    python -m benchmarks.newton_modes [--scenes pendulum4 pendulum16 ...] [--repeats 3]

Generalized-alpha (rho_inf 0.9) on the work-precision scenes (benchmarks/precision/scenes.py),
the C engine, at fixed steps and with error control. For every setting the three Newton modes
run round-robin (full, modified, auto, full, ...; one untimed warm-up each), and the table
gives the median wall time (solve only), the counts, the max tip error against the cached
reference of the work-precision benchmark, and the max tip difference from full Newton of the
same setting: the error that the Jacobian reuse adds. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import statistics
import sys

import numpy as np

from ancf_runtime import DynamicOptions, run_dynamic

from .machine import load_average
from .precision.reference import max_tip_error, reference
from .precision.runs import Measurement
from .precision.scenes import SCENES, build_ours

MODES = ("full", "modified", "auto")
STEPS = (4e-3, 1e-3, 2.5e-4, 6.25e-5)
ERROR_TOLERANCES = (1e-4, 1e-6, 1e-8)
FIRST_STEP = 4e-3  # with error control: the first and largest step (work-precision's)
OUTPUT_INTERVAL = 0.02


def _run(system, probes, scene, newton: str, step: float, error_tolerance: float | None):
    options = DynamicOptions(
        time_step=step,
        end_time=scene.end_time,
        adaptive=error_tolerance is not None,
        error_tolerance=error_tolerance or 1e-4,
        newton=newton,
        every=max(1, round(OUTPUT_INTERVAL / step)) if error_tolerance is None else 1,
    )
    return run_dynamic(system, options, probes[:1])


def measure(scene_key: str, repeats: int) -> list[dict]:
    """Rows of one scene: every setting x mode, medians of `repeats` round-robin runs."""
    scene = SCENES[scene_key]
    ref = reference(scene)
    system, probes = build_ours(scene, "c")
    settings = [(h, None) for h in STEPS] + [(FIRST_STEP, tol) for tol in ERROR_TOLERANCES]
    rows = []
    for step, tol in settings:
        results = {m: _run(system, probes, scene, m, step, tol) for m in MODES}  # warm-up
        walls: dict[str, list[float]] = {m: [] for m in MODES}
        for _ in range(repeats):
            for m in MODES:
                results[m] = _run(system, probes, scene, m, step, tol)
                walls[m].append(results[m].stats.wall_time)
        full_tip = np.asarray(results["full"].probes["tip"])
        for m in MODES:
            r = results[m]
            tip = np.asarray(r.probes["tip"])
            sample = Measurement(0.0, r.ok, 0, 0, 0, np.asarray(r.time), tip)
            same = tip.shape == full_tip.shape and r.ok and results["full"].ok
            rows.append(
                {
                    "scene": scene_key,
                    "setting": f"h={step:g}" if tol is None else f"err={tol:g}",
                    "newton": m,
                    "ok": r.ok,
                    "steps": r.stats.steps,
                    "rejected": r.stats.rejected_steps,
                    "iterations": r.stats.newton_iterations,
                    "factorizations": r.stats.factorizations,
                    "wall": statistics.median(walls[m]),
                    "ratio": statistics.median(walls[m]) / statistics.median(walls["full"]),
                    "error": max_tip_error(ref, sample),
                    "from_full": float(np.max(np.abs(tip - full_tip))) if same else float("nan"),
                }
            )
    return rows


def table(rows: list[dict]) -> str:
    head = (
        "| scene | setting | Newton | ok | steps | rejected | iterations | factorizations "
        "| wall median [s] | / full | max tip error [m] | max tip - full's [m] |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = [
        f"| {r['scene']} | {r['setting']} | {r['newton']} | {'yes' if r['ok'] else 'no'} "
        f"| {r['steps']} | {r['rejected']} | {r['iterations']} | {r['factorizations']} "
        f"| {r['wall']:.4f} | {r['ratio']:.2f} | {r['error']:.3e} | {r['from_full']:.1e} |"
        for r in rows
    ]
    return head + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=["pendulum4", "pendulum16", "berzeri"])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    print(f"load average at the start: {load_average():.2f}", flush=True)
    rows = []
    for key in args.scenes:
        rows += measure(key, args.repeats)
        print(table([r for r in rows if r["scene"] == key]), flush=True)
    print(f"load average at the end: {load_average():.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
