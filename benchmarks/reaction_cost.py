"""What the result assembly costs: build_result and ground_reactions of stored runs.

    python -m benchmarks.reaction_cost [--repeats 5] [--rounds 2] [--baseline REV]
                                       [--scenes ...] [--out FILE]

Each scene (the shipped flexible_slider_crank, two_link_arm, spin_up_beam and
cantilever_rollup) is run once; then the assembly of its Result from the stored samples is
timed: build_result (energies, probes, reactions) and ground_reactions alone, `repeats` times
each, and the whole analyse call (run, plus the assembly) and its stats.wall_time (the
integration) `rounds` times. Medians in ms.

--baseline REV measures the commit REV too (git archive into a temporary folder, run there in
a subprocess, as benchmarks.fixed_cost does), the two checkouts alternating round by round,
and prints them side by side with the ratio REV / this. The table goes to
benchmarks/results/reaction_cost.md (--out to write it elsewhere).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

if not __package__ and "--json" not in sys.argv:  # run as a file: the repository root on the
    sys.path[0] = str(Path(__file__).resolve().parent.parent)  # path (a --json run: the tree's)

SCENE_KEYS = ("flexible_slider_crank", "two_link_arm", "spin_up_beam", "cantilever_rollup")
PARTS = ("build_result", "ground_reactions", "analyse", "wall_time")
RESULTS = Path(__file__).resolve().parent / "results" / "reaction_cost.md"


def measure(keys: tuple[str, ...], repeats: int) -> dict[str, dict[str, list[float]]]:
    """Per scene: part -> times (s), and "samples": [stored samples]."""
    from ancf_runtime.app.pipeline import analyse
    from ancf_runtime.core.reactions import ground_reactions
    from ancf_runtime.core.results import build_result
    from benchmarks.cases import scene_system

    out: dict[str, dict[str, list[float]]] = {}
    for key in keys:
        scene, system = scene_system(key)
        start = time.perf_counter()
        result = analyse(scene, system)
        samples = {"analyse": [time.perf_counter() - start], "wall_time": [result.stats.wall_time]}
        dynamic = result.analysis == "dynamic"
        args = (system, result.time, result.q, dynamic, result.analysis == "static", result.qd)
        for _ in range(repeats):
            start = time.perf_counter()
            build_result(
                result.analysis,
                system,
                result.time,
                result.q,
                result.qd,
                result.stats,
                probes=scene.probes,
            )
            samples.setdefault("build_result", []).append(time.perf_counter() - start)
            start = time.perf_counter()
            ground_reactions(*args)
            samples.setdefault("ground_reactions", []).append(time.perf_counter() - start)
        samples["samples"] = [float(len(result.time))]
        out[key] = samples
    return out


def _measure_in(tree: Path, keys: tuple[str, ...], repeats: int) -> dict:
    """measure() of this file in a subprocess that imports ancf_runtime and benchmarks from
    tree (a commit from before this benchmark too)."""
    environment = {**os.environ, "PYTHONPATH": str(tree)}
    command = [sys.executable, str(Path(__file__).resolve()), "--json"]
    command += ["--repeats", str(repeats), "--scenes", *keys]
    done = subprocess.run(command, cwd=tree, env=environment, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"the measurement in {tree} failed:\n{done.stderr}")
    return json.loads(done.stdout)


def table(results: dict[str, dict], keys: tuple[str, ...]) -> str:
    """Markdown: a row per scene and part, a column per checkout (medians in ms), and the
    ratio of the first checkout to the last when there are two."""
    names = list(results)
    header = [name or "ms" for name in names] + (["ratio"] if len(names) == 2 else [])
    lines = [
        "| scene (samples) | part | " + " | ".join(header) + " |",
        "|---" * (len(header) + 2) + "|",
    ]
    for key in keys:
        count = int(results[names[-1]][key]["samples"][0])
        for part in PARTS:
            medians = [1e3 * statistics.median(results[n][key][part]) for n in names]
            cells = [f"{m:.2f}" for m in medians]
            if len(names) == 2:
                cells.append(f"{medians[0] / medians[1]:.1f}x")
            lines.append(f"| {key} ({count}) | {part} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="assembly timings per round")
    parser.add_argument("--rounds", type=int, default=2, help="runs of each scene")
    parser.add_argument("--scenes", nargs="+", default=list(SCENE_KEYS))
    parser.add_argument("--baseline", help="a commit to measure side by side (e.g. main)")
    parser.add_argument("--out", default=str(RESULTS), help="where to write the table")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    keys = tuple(args.scenes)
    if args.json:  # one measurement for a side-by-side run
        print(json.dumps(measure(keys, args.repeats)))
        return 0
    from benchmarks.fixed_cost import side_by_side

    load = os.getloadavg()[0]
    results = side_by_side(
        args.baseline, args.rounds, lambda tree: _measure_in(tree, keys, args.repeats)
    )
    for samples in results.values():  # the sample count, once
        for parts in samples.values():
            parts["samples"] = parts["samples"][:1]
    text = (
        f"{table(results, keys)}\n\nmedians of {args.rounds} x {args.repeats} assemblies "
        f"(build_result, ground_reactions) and of {args.rounds} runs (analyse, its wall_time) "
        f"per scene and checkout, C engine; load average at the start {load:.2f}, at the end "
        f"{os.getloadavg()[0]:.2f}\n"
    )
    print(text, end="")
    Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
