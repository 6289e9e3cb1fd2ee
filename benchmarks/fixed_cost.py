"""The fixed cost of one run_dynamic call on the C engine, part by part.

    python -m benchmarks.fixed_cost [--calls 30] [--rounds 3] [--baseline REV] [--scenes ...]
                                    [--blas-threads N] [--fresh] [--out FILE]

A call of a single 1 ms step (generalized-alpha, rho_inf 0.9, full Newton, the tip probe, as
the work-precision benchmark runs ours) on the 4- and 16-element pendulums and on Berzeri's
(benchmarks.precision.scenes): almost all of it is what every call pays before and after the
steps. Each part is timed by a wrapper around the function that does it (plan, the packing
of the model's arrays, create(), the run, the Result's energies, probes and reactions);
"self" is the time of a parent outside its timed parts. The totals are measured apart,
without the wrappers: the whole call and stats.wall_time (which starts in run_segment_c),
repeated on one System and the first call on a freshly built System (its build untimed, as
the work-precision benchmark runs). The parts are timed on repeated calls, or with --fresh on
first calls. Medians over all calls of all rounds, in ms.

--baseline REV measures the commit REV too (git archive into a temporary folder, run there in
a subprocess), the two alternating round by round, and prints them side by side.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

SCENE_KEYS = ("pendulum4", "berzeri", "pendulum16")
STEP = 1e-3
EVERY = 20  # the work-precision benchmark's sample interval (20 ms) at h = 1 ms

# (label, parent label, [(module, attribute path), ...]): the timed parts. An attribute path
# "Class.name" wraps a method (or property, or classmethod); a part missing from a checkout
# (renamed, or not written yet) is left out there and printed as "-".
_R = "ancf_runtime.solvers"


def _both(name: str) -> tuple[tuple[str, str], ...]:
    """A function of the C engine's model packing, where it is before and after 2026-12-15."""
    return ((f"{_R}.cengine.binding", name), (f"{_R}.cengine.model_arrays", name))


PARTS: tuple[tuple[str, str, tuple[tuple[str, str], ...]], ...] = (
    ("call", "", (("ancf_runtime.solvers.dynamics", "run_dynamic"),)),
    ("budget", "call", ((f"{_R}.dynamics", "check_budget"), (f"{_R}.dynamics", "system_budget"))),
    (
        "plan",
        "call",
        tuple((f"{_R}.cengine{m}", "plan") for m in ("", ".library", ".binding")),
    ),
    ("CStepper", "call", ((f"{_R}.cengine.binding", "CStepper.__init__"),)),
    ("model arrays", "CStepper", ((f"{_R}.cengine.model_arrays", "_pack"),)),
    ("packer.point_loads", "CStepper", ((f"{_R}.cengine.machines", "Packer.point_loads"),)),
    ("packer.machines", "CStepper", ((f"{_R}.cengine.machines", "Packer.machines"),)),
    ("packer.profiles", "CStepper", ((f"{_R}.cengine.machines", "Packer.profiles"),)),
    ("extra_rows", "CStepper", _both("extra_rows")),
    ("system.reduce", "CStepper", (("ancf_runtime.core.system", "System.reduce"),)),
    ("ancf_problem", "CStepper", ((f"{_R}.cengine.binding", "ancf_problem"),)),
    ("start", "CStepper", ((f"{_R}.cengine.binding", "CStepper.start"),)),
    ("energy_floor", "start", ((f"{_R}.dynamics.problem", "AncfProblem.energy_floor"),)),
    ("guard start", "start", ((f"{_R}.stability", "StabilityGuard.start"),)),
    ("create()", "start", (("library", "create"),)),
    ("run", "call", ((f"{_R}.cengine.binding", "run_chunks"),)),
    ("result", "call", ((f"{_R}.cengine.binding", "trajectory_result"),)),
    ("full_states", "result", ((f"{_R}.dynamics.ancf", "full_states"),)),
    ("energies", "result", (("ancf_runtime.core.results", "energies"),)),
    ("probes", "result", (("ancf_runtime.core.results", "evaluate_probe"),)),
    ("reactions", "result", (("ancf_runtime.core.results", "ground_reactions"),)),
    ("balance", "reactions", (("ancf_runtime.core.reactions", "balance"),)),
)
TOTALS = (
    "call (no wrappers)",
    "wall_time (no wrappers)",
    "first call, fresh System",
    "its wall_time",
)


class Timer:
    """Inclusive and self times of the labelled parts of one call (a stack of open parts)."""

    def __init__(self) -> None:
        self.stack: list[list[Any]] = []  # [label, start, time in children]
        self.inclusive: dict[str, float] = {}
        self.children: dict[str, float] = {}

    def wrap(self, label: str, function: Callable) -> Callable:
        def timed(*args: Any, **kwargs: Any) -> Any:
            if any(frame[0] == label for frame in self.stack):  # recursion: time once
                return function(*args, **kwargs)
            self.stack.append([label, time.perf_counter(), 0.0])
            try:
                return function(*args, **kwargs)
            finally:
                _, start, inner = self.stack.pop()
                elapsed = time.perf_counter() - start
                self.inclusive[label] = self.inclusive.get(label, 0.0) + elapsed
                self.children[label] = self.children.get(label, 0.0) + inner
                if self.stack:
                    self.stack[-1][2] += elapsed

        return timed

    def reset(self) -> None:
        self.inclusive.clear()
        self.children.clear()


def _set(owner: Any, name: str, value: Any) -> None:
    """Set an attribute of a class, a module or a frozen dataclass (the Library)."""
    if isinstance(owner, type) or not hasattr(owner, "__dataclass_fields__"):
        setattr(owner, name, value)
    else:
        object.__setattr__(owner, name, value)


def _patch(timer: Timer, library: Any) -> list[Callable[[], None]]:
    """Wrap every part that this checkout has; the undo functions."""
    undo: list[Callable[[], None]] = []
    for label, _, targets in PARTS:
        for module_name, path in targets:
            if module_name == "library":
                owner, name = library, path
            else:
                try:
                    owner = importlib.import_module(module_name)
                except ImportError:  # not in this checkout
                    continue
                *classes, name = path.split(".")
                for part in classes:
                    owner = getattr(owner, part, None)
            if owner is None or not hasattr(owner, name):
                continue
            raw = owner.__dict__.get(name) if isinstance(owner, type) else None
            if isinstance(raw, property):
                new: Any = property(timer.wrap(label, raw.fget))
            elif isinstance(raw, classmethod):
                new = classmethod(timer.wrap(label, raw.__func__))
            else:
                new = timer.wrap(label, getattr(owner, name))
            old = raw if raw is not None else getattr(owner, name)
            _set(owner, name, new)
            undo.append(lambda o=owner, n=name, v=old: _set(o, n, v))
    return undo


def measure(
    keys: tuple[str, ...], calls: int, fresh: bool = False
) -> dict[str, dict[str, list[float]]]:
    """Per scene: label -> the times of `calls` calls (s); "self:" labels for the parents.
    The parts are timed on repeated calls on one System, or (fresh) each call on a freshly
    built System."""
    from ancf_runtime import DynamicOptions
    from ancf_runtime.solvers import dynamics
    from ancf_runtime.solvers.cengine.library import plan
    from benchmarks.precision.scenes import SCENES, build_ours

    options = DynamicOptions(
        integrator="generalized-alpha",
        time_step=STEP,
        end_time=STEP,
        adaptive=False,
        spectral_radius=0.9,
        every=EVERY,
        newton="full",
        engine="c",
    )
    out: dict[str, dict[str, list[float]]] = {}
    for key in keys:
        samples: dict[str, list[float]] = {}
        system, probes = build_ours(SCENES[key], "c")
        probes = probes[:1]
        run_dynamic = dynamics.run_dynamic  # looked up at each call: the wrapper times it
        run_dynamic(system, options, probes)  # warm: compiled, loaded, cached
        gc.collect()
        for _ in range(calls):  # without the wrappers
            start = time.perf_counter()
            result = run_dynamic(system, options, probes)
            samples.setdefault(TOTALS[0], []).append(time.perf_counter() - start)
            samples.setdefault(TOTALS[1], []).append(result.stats.wall_time)
        for _ in range(calls):
            new, new_probes = build_ours(SCENES[key], "c")
            gc.collect()
            start = time.perf_counter()
            result = run_dynamic(new, options, new_probes[:1])
            samples.setdefault(TOTALS[2], []).append(time.perf_counter() - start)
            samples.setdefault(TOTALS[3], []).append(result.stats.wall_time)
        timer = Timer()
        undo = _patch(timer, plan(system, options)[0].library)
        try:
            gc.collect()
            for _ in range(calls):
                if fresh:  # built untimed, as the work-precision benchmark does
                    system, probes = build_ours(SCENES[key], "c")
                    probes = probes[:1]
                    gc.collect()
                timer.reset()
                dynamics.run_dynamic(system, options, probes)
                for label, value in timer.inclusive.items():
                    samples.setdefault(label, []).append(value)
                    if timer.children.get(label):
                        self_time = value - timer.children[label]
                        samples.setdefault(f"self:{label}", []).append(self_time)
        finally:
            for step in reversed(undo):
                step()
        out[key] = samples
    return out


def _baseline_tree(revision: str, folder: Path) -> Path:
    """The files of a commit of this repository in folder (git archive)."""
    root = Path(__file__).resolve().parent.parent
    archive = folder / "tree.tar"
    with archive.open("wb") as handle:
        subprocess.run(["git", "archive", revision], cwd=root, stdout=handle, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(folder / "tree", filter="data")
    return folder / "tree"


def _measure_in(
    tree: Path, keys: tuple[str, ...], calls: int, blas_threads: int | None, fresh: bool
) -> dict:
    """measure() in a subprocess that imports ancf_runtime and benchmarks from tree (with
    OPENBLAS_NUM_THREADS = blas_threads, if given)."""
    environment = {**os.environ, "PYTHONPATH": str(tree)}
    if blas_threads is not None:
        environment["OPENBLAS_NUM_THREADS"] = str(blas_threads)
    command = [sys.executable, str(Path(__file__).resolve()), "--json", "--calls", str(calls)]
    command += ["--fresh"] if fresh else []
    done = subprocess.run(
        [*command, "--scenes", *keys], cwd=tree, env=environment, capture_output=True, text=True
    )
    if done.returncode != 0:
        raise SystemExit(f"the measurement in {tree} failed:\n{done.stderr}")
    return json.loads(done.stdout)


def side_by_side(
    baseline: str | None, rounds: int, measure_in: Callable[[Path], dict]
) -> dict[str, dict]:
    """Round-robin measurements (measure_in(tree): key -> label -> samples) of this checkout,
    and of the commit `baseline` (extracted by git archive) in turn with it: checkout name ->
    key -> label -> all samples ("" alone; baseline and "this" side by side)."""
    results: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as folder:
        checkouts = {"": Path(__file__).resolve().parent.parent}
        if baseline:
            checkouts = {baseline: _baseline_tree(baseline, Path(folder)), "this": checkouts[""]}
        for _ in range(rounds):
            for name, tree in checkouts.items():
                _merge(results.setdefault(name, {}), measure_in(tree))
    return results


def _merge(into: dict, part: dict) -> None:
    for key, samples in part.items():
        for label, values in samples.items():
            into.setdefault(key, {}).setdefault(label, []).extend(values)


def _rows() -> list[tuple[str, str]]:
    """(label, printed name) in print order: totals, then the parts as a tree."""
    depth = {"": -1}
    rows = [(label, label) for label in TOTALS]
    for label, parent, _ in PARTS:
        depth[label] = depth[parent] + 1
        rows.append((label, "  " * depth[label] + label))
        if label in {p for _, p, _ in PARTS}:
            rows.append((f"self:{label}", "  " * (depth[label] + 1) + f"{label}: self"))
    return rows


def _cell(samples: dict[str, list[float]], label: str) -> str:
    values = samples.get(label)
    return f"{1e3 * statistics.median(values):.3f}" if values else "-"


def table(results: dict[str, dict], keys: tuple[str, ...]) -> str:
    """Markdown: a row per part, a column per scene and checkout, medians in ms."""
    names = list(results)
    header = [f"{key} {name}".strip() for key in keys for name in names]
    lines = [
        "| part (ms) | " + " | ".join(header) + " |",
        "|---" * (len(header) + 1) + "|",
    ]
    for label, printed in _rows():
        cells = [_cell(results[name].get(key, {}), label) for key in keys for name in names]
        if all(c == "-" for c in cells):
            continue
        lines.append(f"| {printed} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=30, help="calls per round and scene")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--scenes", nargs="+", default=list(SCENE_KEYS))
    parser.add_argument("--baseline", help="a commit to measure side by side (e.g. main)")
    parser.add_argument(
        "--blas-threads",
        type=int,
        help="OPENBLAS_NUM_THREADS of the measurements (default: as set): the reactions' "
        "multi-column LU solve waits ~8 ms for a second OpenBLAS thread on a busy machine",
    )
    parser.add_argument(
        "--fresh", action="store_true", help="time the parts on first calls on fresh Systems"
    )
    parser.add_argument("--out", help="also write the table (Markdown) to this file")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    keys = tuple(args.scenes)
    if args.json:  # one measurement for a side-by-side run
        print(json.dumps(measure(keys, args.calls, args.fresh)))
        return 0
    load = os.getloadavg()[0]
    threads = args.blas_threads or os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    results = side_by_side(
        args.baseline,
        args.rounds,
        lambda tree: _measure_in(tree, keys, args.calls, args.blas_threads, args.fresh),
    )
    text = (
        f"{table(results, keys)}\n\n{args.rounds} rounds x {args.calls} calls per scene and "
        f"checkout; load average at the start {load:.2f}, at the end {os.getloadavg()[0]:.2f}; "
        f"OPENBLAS_NUM_THREADS {threads}; parts timed on "
        f"{'first calls on fresh Systems' if args.fresh else 'repeated calls on one System'}\n"
    )
    print(text, end="")
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
