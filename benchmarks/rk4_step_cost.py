"""What an RK4 step and an RK4 start cost in the C engine, on issue 12's Berzeri pendulum.

    python -m benchmarks.rk4_step_cost [--repeats 15] [--against REV ...]

The work-precision benchmark's SCENES["berzeri"] (8 elements, 34 unknowns, banded mass), RK4
at h = 2 ms in the C engine, where RK4 is the fastest curve at a tip error of 1e-3 m. Two runs:
one step, and 1 s (500 steps). The fixed cost is the median wall time of the one-step run; the
cost per step is (median wall(1 s) - median wall(one step)) / 499 (and the same from the
minima, less sensitive to a loaded machine). Wall times are the solver's
own (stats.wall_time: creation, RK4's start estimate and the steps, not the result's energies
and probes), after a warm-up run (compilation). The table also counts the force evaluations
that the C run leaves to Python (the set-up's, which a C run should not have).

With --against REV the same measurement runs on each commit REV too (its tree extracted with
`git archive` into a temporary folder, never checked out, and measured by this file): one
worker process per tree, run by run in turn (one step on each tree, then 1 s on each, --repeats
times), so that all see the same machine load. Prints a Markdown table.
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


def serve() -> None:
    """The worker: warm up (compilation), count the Python-side force evaluations of a one-step
    C run, print {"module", "python_forces"}; then answer each line "one" or "full" of stdin
    with the solver's wall time of that run, until "quit"."""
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
    print(json.dumps({"module": ancf_runtime.__file__, "python_forces": calls[0]}), flush=True)
    for line in sys.stdin:
        if line.strip() == "quit":
            return
        print(wall(TIME_STEP if line.strip() == "one" else END_TIME), flush=True)


class Worker:
    """serve() in a subprocess that imports ancf_runtime from `tree`."""

    def __init__(self, tree: Path) -> None:
        environment = {**os.environ, "PYTHONPATH": str(tree), "OPENBLAS_NUM_THREADS": "1"}
        self.process = subprocess.Popen(
            [sys.executable, "-m", "benchmarks.rk4_step_cost", "--worker"],
            cwd=tree,
            env=environment,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        first = self.process.stdout.readline()
        if not first:
            raise SystemExit(f"the worker in {tree} failed (see its error above)")
        data = json.loads(first)
        if not str(data["module"]).startswith(str(tree)):
            raise SystemExit(f"{tree}: imported ancf_runtime from {data['module']}")
        self.python_forces = int(data["python_forces"])
        self.walls: dict[str, list[float]] = {"one": [], "full": []}

    def run(self, kind: str) -> None:
        self.process.stdin.write(kind + "\n")
        self.process.stdin.flush()
        self.walls[kind].append(float(self.process.stdout.readline()))

    def close(self) -> None:
        self.process.stdin.write("quit\n")
        self.process.stdin.close()
        self.process.wait(timeout=60)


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


def _row(name: str, worker: Worker) -> list[str]:
    one = statistics.median(worker.walls["one"])
    full = statistics.median(worker.walls["full"])
    steps = round(END_TIME / TIME_STEP) - 1
    per_step = (full - one) / steps
    fastest = (min(worker.walls["full"]) - min(worker.walls["one"])) / steps
    return [
        name,
        f"{1e3 * one:.3f}",
        f"{1e3 * full:.3f}",
        f"{1e6 * per_step:.2f}",
        f"{1e6 * fastest:.2f}",
        str(worker.python_forces),
        str(len(worker.walls["one"])),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="runs of each kind per tree")
    parser.add_argument("--against", metavar="REV", nargs="+", default=[], help="other commits")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        serve()
        return 0
    print(run_banner())
    with tempfile.TemporaryDirectory() as folder:
        trees = {"this checkout": Path(REPO_ROOT)}
        for k, revision in enumerate(args.against):
            trees[revision] = _extract(revision, Path(folder) / str(k))
        workers = {name: Worker(tree) for name, tree in trees.items()}
        try:
            for _ in range(args.repeats):  # run by run, every tree in turn
                for kind in ("one", "full"):
                    for worker in workers.values():
                        worker.run(kind)
        finally:
            for worker in workers.values():
                worker.close()
    headers = [
        "code",
        "wall(one step) ms",
        f"wall({END_TIME:g} s) ms",
        "per step us",
        "same from the minima",
        "forces in Python",
        "runs",
    ]
    print(f"\nBerzeri pendulum (8 elements), RK4 h = {TIME_STEP:g} s, engine c; medians")
    print("\n".join(pipe_table(headers, [_row(name, w) for name, w in workers.items()])))
    print(f"\nload average after: {load_average()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
