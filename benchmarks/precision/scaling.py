"""The cost per element and step from 4 to 16,384 elements, ours beside Exudyn's.

The model is benchmarks.cases.chain(N): the paper pendulum's element (0.45 m, aluminium) N
times (above 10,000, the API's limit per beam, two welded beams), pinned at its start and
falling from rest, engineering + reissner on both sides, fixed
h = 1 ms, generalized-alpha rho_inf 0.9. The cost per step is (wall(k) - wall(FIRST)) / (k -
FIRST): the first FIRST steps (set-up, the first factorizations) do not count; wall is the
solve only (ours: stats.wall_time of the C engine; Exudyn's: SolveDynamic), medians of
`repeats` runs of each length, k sized to about TARGET_SECONDS. Exudyn runs while its runs
succeed and stay within its budget.
"""

from __future__ import annotations

import functools
import gc
import math
import statistics
from dataclasses import dataclass

from ancf_runtime import DynamicOptions, run_dynamic

from ..cases import chain
from .scenes import FORMULATION, exudyn_of, peer, settings_for

# The API holds at most 10,000 elements per beam: 16,384 is a chain of two welded beams.
SIZES = (4, 16, 64, 256, 1024, 4096, 8192, 16384)
NEWTON = ("full", "modified", "auto")
QUICK_SIZES = (4, 64, 1024)
STEP = 1e-3
FIRST = 2  # steps of the short run, whose wall time is subtracted
TARGET_SECONDS = 0.3
MAX_STEPS = 20_000
EXUDYN_BUDGET = 60.0  # s: Exudyn's runs at a size beyond this end its column
#: Exudyn runs up to this size: beyond it its Newton needs ~N/8 iterations per step (483 at
#: 4,096, 1,028 at 8,192 elements: 21 s and 37 s per step, measured 2026-12-15), so one size
#: costs it 10-20 minutes and 16,384 elements over an hour.
EXUDYN_MAX_ELEMENTS = 1024


@dataclass
class Cost:
    """Seconds per step, Newton iterations per step, or why there is no number."""

    per_step: float = math.nan
    iterations: float = math.nan
    steps: int = 0
    note: str = ""


def _ours(system, steps: int, newton: str = "full"):
    options = DynamicOptions(
        time_step=STEP,
        end_time=steps * STEP,
        adaptive=False,
        newton=newton,
        every=max(steps, 1),
        engine="c",
    )
    result = run_dynamic(system, options)
    if not result.ok:
        raise RuntimeError(result.message)
    return result.stats.wall_time, result.stats.newton_iterations


def _exudyn(model, settings, steps: int):
    run = peer.solve(model, settings, STEP, steps * STEP, steps * STEP)
    if not run.ok:
        raise RuntimeError(run.message or "failed")
    return run.wall, run.newton_iterations


def _cost(run, repeats: int, budget: float = math.inf) -> Cost:
    """Per-step cost of run(steps) -> (wall, Newton iterations), set-up subtracted."""
    gc.collect()
    try:
        base_wall, base_iterations = run(FIRST)
        pilot = FIRST + 4
        wall, _ = run(pilot)
        while wall - base_wall < 0.05 and pilot < MAX_STEPS:
            pilot *= 4
            wall, _ = run(pilot)
        per_step = max(wall - base_wall, 1e-9) / (pilot - FIRST)
        steps = int(min(max(FIRST + TARGET_SECONDS / per_step, pilot), MAX_STEPS))
        if per_step * steps * repeats > budget:
            steps = max(FIRST + 2, int(budget / repeats / per_step))
        short, long, iterations = [], [], 0
        for _ in range(repeats):
            short.append(run(FIRST)[0])
            w, iterations = run(steps)
            long.append(w)
    except RuntimeError as error:
        return Cost(note=str(error)[:160])
    delta = statistics.median(long) - statistics.median(short)
    return Cost(delta / (steps - FIRST), (iterations - base_iterations) / (steps - FIRST), steps)


def measure(sizes: tuple[int, ...], repeats: int) -> list[dict]:
    """One row per size: ours (full, modified and auto Newton) and Exudyn's cost per step."""
    rows = []
    exudyn_stopped = "" if peer is not None else "Exudyn is not installed"
    for n in sizes:
        system = chain(n, formulation=FORMULATION)
        row = {"elements": n}
        for newton in NEWTON:
            row[newton] = _cost(functools.partial(_ours, system, newton=newton), repeats)
        if n > EXUDYN_MAX_ELEMENTS and not exudyn_stopped:
            exudyn_stopped = f"not run above {EXUDYN_MAX_ELEMENTS:,} elements (see scaling.py)"
        if exudyn_stopped:
            row["exudyn"] = Cost(note=exudyn_stopped)
        else:
            model = exudyn_of(system.model)
            settings = settings_for(system.model)
            row["exudyn"] = _cost(
                functools.partial(_exudyn, model, settings), repeats, EXUDYN_BUDGET
            )
            if row["exudyn"].note:
                exudyn_stopped = f"not run (it failed at {n} elements)"
        print(
            f"  {n:6d} elements: ours {row['full'].per_step / n * 1e6:.3g} us/el/step "
            f"(modified {row['modified'].per_step / n * 1e6:.3g}, "
            f"auto {row['auto'].per_step / n * 1e6:.3g}), Exudyn "
            f"{row['exudyn'].per_step / n * 1e6:.3g} {row['exudyn'].note}",
            flush=True,
        )
        rows.append(row)
    return rows


def table(rows: list[dict]) -> list[str]:
    from ..markdown import pipe_table

    def micro(cost: Cost, n: int) -> str:
        return f"{cost.per_step / n * 1e6:.3g}" if math.isfinite(cost.per_step) else "n/a"

    cells = []
    for row in rows:
        n, full, exu = row["elements"], row["full"], row["exudyn"]
        ratio = full.per_step / exu.per_step if math.isfinite(exu.per_step) else math.nan
        cells.append(
            [
                f"{n:,}",
                micro(full, n),
                f"{full.iterations:.2f}",
                micro(row["modified"], n),
                micro(row["auto"], n),
                f"{row['auto'].iterations:.2f}",
                micro(exu, n),
                f"{exu.iterations:.2f}" if math.isfinite(exu.iterations) else "n/a",
                f"{ratio:.3f}" if math.isfinite(ratio) else "n/a",
                exu.note or "",
            ]
        )
    headers = [
        "elements",
        "ours GA full Newton [us/el/step]",
        "Newton it/step",
        "ours GA modified Newton [us/el/step]",
        "ours GA auto Newton [us/el/step]",
        "auto it/step",
        "Exudyn GA [us/el/step]",
        "Exudyn Newton it/step",
        "ours (full) / Exudyn",
        "Exudyn note",
    ]
    return pipe_table(headers, cells)
