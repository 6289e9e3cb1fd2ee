"""What an RK4 step and an RK4 start cost in the C engine, on issue 12's Berzeri pendulum.

    python -m benchmarks.rk4_step_cost [--repeats 7] [--rounds 3] [--against REV ...]

The work-precision benchmark's SCENES["berzeri"] (8 elements, 34 unknowns, banded mass), RK4
at h = 2 ms in the C engine, where RK4 is the fastest curve at a tip error of 1e-3 m. Two runs:
one step, and 1 s (500 steps). The fixed cost is the median wall time of the one-step run; the
cost per step is (median wall(1 s) - median wall(one step)) / 499. Wall times are the solver's
own (stats.wall_time: creation, RK4's start estimate and the steps, not the result's energies
and probes), after a warm-up run (compilation). The table also counts the force evaluations
that the C run leaves to Python (the set-up's, which a C run should not have).

With --against REV the same measurement runs on each commit REV too (its tree extracted with
`git archive` into a temporary folder, never checked out, and measured by this file),
round-robin with this checkout's:
--rounds rounds of --repeats runs each, every round in a fresh subprocess per tree, so all see
the same machine load. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

if not __package__:  # run as a file: the repository root instead of benchmarks/ on the path
    sys.path[0] = str(Path(__file__).resolve().parent.parent)

from benchmarks import REPO_ROOT
from benchmarks.machine import load_average, run_banner
from benchmarks.markdown import pipe_table

TIME_STEP = 2e-3
END_TIME = 1.0


def measure(repeats: int) -> dict[str, object]:
    """Wall times of `repeats` one-step and 1 s runs (alternating) and the Python-side force
    evaluations of one C run, in this process's ancf_runtime."""
    import ancf_runtime
    from ancf_runtime import DynamicOptions
    from ancf_runtime.solvers.dynamics import problem, run_dynamic
    from benchmarks.precision.scenes import SCENES

    system = SCENES["berzeri"].build("auto")
    calls = [0]
    forces = problem.AncfProblem.forces

    def counted(self, *args, **kwargs):
        calls[0] += 1
        return forces(self, *args, **kwargs)

    def wall(end_time: float) -> float:
        options = DynamicOptions(
            integrator="rk4", time_step=TIME_STEP, end_time=end_time, engine="c"
        )
        result = run_dynamic(system, options)
        assert result.ok and result.extra["engine"] == "c", result.message
        return result.stats.wall_time

    wall(END_TIME)  # warm-up: compiles the stepper on a first run
    problem.AncfProblem.forces = counted
    wall(TIME_STEP)
    problem.AncfProblem.forces = forces
    one, full = [], []
    for _ in range(repeats):
        one.append(wall(TIME_STEP))
        full.append(wall(END_TIME))
    return {"module": ancf_runtime.__file__, "one": one, "full": full, "python_forces": calls[0]}


def _worker(tree: Path, repeats: int) -> dict[str, object]:
    """measure() in a subprocess that imports ancf_runtime from `tree`."""
    environment = {**os.environ, "PYTHONPATH": str(tree), "OPENBLAS_NUM_THREADS": "1"}
    command = [sys.executable, "-m", "benchmarks.rk4_step_cost", "--worker", str(repeats)]
    done = subprocess.run(
        command, cwd=tree, env=environment, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        raise SystemExit(f"the measurement in {tree} failed:\n{done.stderr[-2000:]}")
    data = json.loads(done.stdout.strip().splitlines()[-1])
    if not str(data["module"]).startswith(str(tree)):
        raise SystemExit(f"{tree}: imported ancf_runtime from {data['module']}")
    return data


def _extract(revision: str, folder: Path) -> Path:
    """The tree of `revision` (git archive) in folder/tree, with this file in its benchmarks/
    (so that every tree is measured by the same code)."""
    folder.mkdir(parents=True)
    archive = folder / "tree.tar"
    with archive.open("wb") as out:
        subprocess.run(["git", "archive", revision], cwd=REPO_ROOT, stdout=out, check=True)
    tree = folder / "tree"
    with tarfile.open(archive) as tar:
        tar.extractall(tree, filter="data")
    (tree / "benchmarks" / Path(__file__).name).write_text(Path(__file__).read_text())
    return tree


def _row(name: str, runs: list[dict[str, object]]) -> list[str]:
    one = statistics.median(t for run in runs for t in run["one"])
    full = statistics.median(t for run in runs for t in run["full"])
    steps = round(END_TIME / TIME_STEP)
    per_step = (full - one) / (steps - 1)
    return [
        name,
        f"{1e3 * one:.3f}",
        f"{1e3 * full:.3f}",
        f"{1e6 * per_step:.2f}",
        str(runs[0]["python_forces"]),
        str(sum(len(run["one"]) for run in runs)),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="runs of each kind per round")
    parser.add_argument("--rounds", type=int, default=3, help="rounds (with --against)")
    parser.add_argument("--against", metavar="REV", nargs="+", default=[], help="other commits")
    parser.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker is not None:
        print(json.dumps(measure(args.worker)))
        return 0
    print(run_banner())
    trees = {"this checkout": Path(REPO_ROOT)}
    with tempfile.TemporaryDirectory() as folder:
        for k, revision in enumerate(args.against):
            trees = {**trees, revision: _extract(revision, Path(folder) / str(k))}
        rounds = args.rounds if args.against else 1
        runs: dict[str, list] = {name: [] for name in trees}
        for _ in range(rounds):
            for name, tree in trees.items():
                runs[name].append(_worker(tree, args.repeats))
    headers = [
        "code",
        "wall(one step) ms",
        f"wall({END_TIME:g} s) ms",
        "per step us",
        "forces in Python",
        "runs",
    ]
    print(f"\nBerzeri pendulum (8 elements), RK4 h = {TIME_STEP:g} s, engine c; medians")
    print("\n".join(pipe_table(headers, [_row(name, r) for name, r in runs.items()])))
    print(f"\nload average after: {load_average()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
