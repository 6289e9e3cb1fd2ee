"""The `ancf` command: run a scene into a results folder, check a scene, run a sweep, compile
the shipped kernels, print the scene JSON Schema.

    ancf run scenes/paper_pendulum.toml                    # into out/paper_pendulum
    ancf check scenes/paper_pendulum.toml --set beams.arm.elements=8
    ancf sweep scenes/sweeps/paper_pendulum_E.toml --out results/sweep_E
    ancf compile                                           # once, after installing
    ancf schema > scene.schema.json

Exit codes: 0 ok, 2 a bad scene or bad arguments (one line on stderr), 3 a simulation that
failed (its partial results are written and summary.json says "failed"). Imports stay light:
the runtime loads after the arguments are read, matplotlib only when plotting.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from .. import __version__
from .progress import MODES
from .scene import SceneError, build_system, load_scene
from .scene.errors import one_line

if TYPE_CHECKING:
    from ..core.results import Result
    from .scene import Scene

EXIT_OK, EXIT_BAD_INPUT, EXIT_FAILED = 0, 2, 3
COMMANDS = ("run", "check", "sweep", "compile", "schema")
FAILURES_SHOWN = 5  # failed sweep cases listed on stderr
WARNING_LENGTH = 400  # characters of a warning line (a compiler's output can be long)


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad argument in one line instead of usage + exit."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(f"{message} (see `{self.prog} --help`)")


PROGRESS_HELP = "progress on stderr: a bar on a terminal, a line every few seconds in a log (auto)"


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="ancf", description="Planar ANCF flexible-beam simulator.")
    parser.add_argument("--version", action="version", version=f"ancf {__version__}")
    commands = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    run_command = commands.add_parser("run", help="run a scene and write its results")
    check_command = commands.add_parser("check", help="validate a scene and describe its model")
    for sub in (run_command, check_command):
        sub.add_argument("scene", type=Path, help="the scene file (TOML)")
        sub.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="override a scene value, e.g. solver.time_step=5e-4 or beams.arm.elements=8",
        )
        sub.add_argument("--backend", choices=("auto", "c", "numpy"), help="kernel backend")
    run_command.add_argument(
        "--out", help="results folder, created (default: out/<scene file name>)"
    )
    run_command.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    run_command.add_argument("--animate", action="store_true", help="also write animation.gif")
    run_command.add_argument(
        "--vtk", action="store_true", help="also write a ParaView time series in OUT/vtk/"
    )
    sweep_command = commands.add_parser("sweep", help="run a parameter sweep over a scene")
    sweep_command.add_argument("sweep", type=Path, help="the sweep file (TOML)")
    sweep_command.add_argument("--out", required=True, help="sweep folder (created)")
    sweep_command.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786"
    )
    sweep_command.add_argument(
        "--workers", type=int, metavar="N", help="local worker processes (default: the cores)"
    )
    sweep_command.add_argument(
        "--summary-only", action="store_true", help="only the table: no result folder per case"
    )
    for sub in (run_command, sweep_command):
        sub.add_argument("--progress", choices=MODES, default="auto", help=PROGRESS_HELP)
        sub.add_argument(
            "--quiet", action="store_true", help="no progress and no report line (--progress none)"
        )
    compile_command = commands.add_parser(
        "compile", help="compile the shipped C kernels and steppers into the cache (once)"
    )
    compile_command.add_argument(
        "--jobs", type=int, metavar="N", help="compilers at a time (default: the cores)"
    )
    schema_command = commands.add_parser(
        "schema", help="print the JSON Schema of scene files (for editors)"
    )
    schema_command.add_argument("--out", help="write it to this file instead")
    return parser


class _OncePerMessage:
    """warnings.showwarning for the command line: one line each, every message once."""

    def __init__(self) -> None:
        self.seen: set[str] = set()

    def __call__(self, message, category, filename, lineno, file=None, line=None) -> None:
        text = one_line(" ".join(str(message).split()), WARNING_LENGTH)
        if text not in self.seen:
            self.seen.add(text)
            print(f"ancf: warning: {text}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `ancf` console script; returns the exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except _UsageError as error:
        print(f"ancf: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SystemExit as exit_:  # --help and --version
        return int(exit_.code or 0)
    if args.command is None:  # `ancf` alone
        commands = ", ".join(COMMANDS[:-1]) + f" or {COMMANDS[-1]}"
        print(f"ancf: error: give a command: {commands} (see `ancf --help`)", file=sys.stderr)
        return EXIT_BAD_INPUT
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        warnings.showwarning = _OncePerMessage()
        try:
            if args.command == "check":
                return check(args.scene, args.set, args.backend)
            if args.command == "sweep":
                return sweep(args)
            if args.command == "compile":
                return compile_kernels(args.jobs)
            if args.command == "schema":
                return schema(args.out)
            return run(args)
        except SceneError as error:
            print(f"ancf: error: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except BrokenPipeError:  # e.g. `ancf check scene.toml | head -1`: the reader had enough
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())  # no second error when Python flushes stdout
            return EXIT_OK


# ---------------------------------------------------------------------------- run
def default_out(scene_path: Path) -> Path:
    """out/<scene file name without .toml>, in the working directory."""
    return Path("out") / scene_path.stem


def _command(args: argparse.Namespace) -> list[str]:
    """The command line that replays this run (in summary.json, with the working directory)."""
    command = ["ancf", "run", str(args.scene), "--out", str(args.out)]
    command += [f"--set={s}" for s in args.set]
    command += ["--backend", args.backend] if args.backend else []
    flags = (("--no-plots", args.no_plots), ("--animate", args.animate), ("--vtk", args.vtk))
    return command + [flag for flag, on in flags if on]


def run(args: argparse.Namespace) -> int:
    """`ancf run`: the pipeline into --out (default out/<scene name>); returns the exit code."""
    from ..kernels.artifacts import os_reason
    from .pipeline import execute
    from .progress import Progress

    started = time.perf_counter()
    if args.out is not None and not args.out.strip():
        raise SceneError(args.scene, "--out", "must name a folder, got an empty string")
    scene = load_scene(args.scene, args.set)
    args.out = Path(args.out) if args.out is not None else default_out(args.scene)
    progress = Progress(sys.stderr, mode="none" if args.quiet else args.progress)
    try:
        outcome = execute(
            scene,
            backend=args.backend,
            out=args.out,
            plots=scene.output.plots and not args.no_plots,
            animate=args.animate or scene.output.animate,
            progress=progress,
            command=_command(args),
            started=started,
            vtk=args.vtk,
            note=progress.note,
        )
    except OSError as error:  # even summary.json could not be written
        print(
            f"ancf: error: cannot write the results into {args.out}: {os_reason(error)}"
            " (summary.json not written)",
            file=sys.stderr,
        )
        return EXIT_FAILED
    if outcome.write_error:
        print(f"ancf: error: {outcome.write_error}; summary.json says so", file=sys.stderr)
        return EXIT_FAILED
    if outcome.status != "ok":
        print(f"ancf: simulation failed: {' '.join(outcome.message.split())}", file=sys.stderr)
        print(f"ancf: partial results in {args.out}", file=sys.stderr)
        return EXIT_FAILED
    if not args.quiet:
        print(_report(scene, outcome.result, outcome.analysis_time, args.out, outcome.files))
    return EXIT_OK


def _report(scene: Scene, result: Result, seconds: float, folder: Path, files: list[str]) -> str:
    from .output import VTK_FOLDER

    steps = result.stats.steps
    what = {
        "dynamic": f"{steps} steps",
        "static": f"{steps} load steps",
        "buckling": f"{len(result.extra.get('buckling_factors', []))} buckling factors",
    }.get(scene.analysis, f"{len(result.extra.get('frequencies_hz', []))} modes")
    note = f" ({result.message})" if result.message else ""
    series = [f for f in files if f.startswith(f"{VTK_FOLDER}/")]
    where = f"{len(files) - len(series)} files in {folder}"
    if series:
        where += f", the ParaView series in {folder / VTK_FOLDER / 'result.pvd'}"
    report = (
        f"ancf: {scene.analysis} ({result.method}) ok: {what}{note} in {seconds:.3g} s; {where}"
    )
    solver_note = result.extra.get("note")  # what happened on the way (e.g. a takeover)
    return f"{report}\nancf: note: {solver_note}" if solver_note else report


# ---------------------------------------------------------------------------- check
def check(path: Path, overrides: list[str], backend: str | None) -> int:
    """`ancf check`: validate a scene, build its system and describe it."""
    from .check import describe
    from .pipeline import check_model

    scene = load_scene(path, overrides)
    system = build_system(scene, backend)
    check_model(scene, system)
    print("\n".join(describe(scene, system)))
    print("scene ok")
    return EXIT_OK


# ---------------------------------------------------------------------------- sweep
def sweep(args: argparse.Namespace) -> int:
    """`ancf sweep`: run a sweep file into --out; returns the exit code."""
    from .sweep import SweepError, run_sweep

    if not args.out.strip():
        raise SweepError(args.sweep, "--out", "must name a folder, got an empty string")
    args.out = Path(args.out)
    if args.workers is not None and args.workers < 1:
        raise SweepError(
            args.sweep, "--workers", f"must be a whole number >= 1, got {args.workers}"
        )
    if args.workers is not None and args.scheduler:
        raise SweepError(
            args.sweep, "--workers", "is for the local pool; a Dask cluster has its own workers"
        )
    try:
        report = run_sweep(
            args.sweep,
            args.out,
            scheduler=args.scheduler,
            workers=args.workers,
            summary_only=args.summary_only,
            progress=not args.quiet,
            progress_mode=args.progress,
        )
    except KeyboardInterrupt:  # a second Ctrl-C while the running cases stopped
        print(f"ancf: sweep interrupted; finished cases are kept in {args.out}", file=sys.stderr)
        return EXIT_FAILED
    for case, message in report.failures[:FAILURES_SHOWN]:
        print(f"ancf: case {case} failed: {message}", file=sys.stderr)
    if len(report.failures) > FAILURES_SHOWN:
        print(
            f"ancf: and {len(report.failures) - FAILURES_SHOWN} more failed cases; see {report.tables[0]}",
            file=sys.stderr,
        )
    if report.interrupted:
        print(
            f"ancf: sweep interrupted: {report.pending} cases not run; rerun to complete it",
            file=sys.stderr,
        )
    if not args.quiet:
        print(
            f"ancf: sweep: {report.cases} cases, {report.ok} ok, {report.failed} failed"
            f"{f', {report.pending} pending' if report.pending else ''} ({report.skipped} done before) "
            f"in {report.seconds:.3g} s{f' on {report.where}' if report.where else ''}; "
            f"table {report.tables[0]}"
        )
    return EXIT_OK if report.ok == report.cases else EXIT_FAILED


# ---------------------------------------------------------------------------- compile, schema
def compile_kernels(jobs: int | None) -> int:
    """`ancf compile`: the shipped kernels and steppers into the cache; 0 also without a
    compiler (the runs then use NumPy, which this says)."""
    from ..kernels.compiler import CompilerUnavailable
    from .install import NUMPY_SLOWDOWN, precompile, report

    if jobs is not None and jobs < 1:
        print(f"ancf: error: --jobs must be a whole number >= 1, got {jobs}", file=sys.stderr)
        return EXIT_BAD_INPUT
    started = time.perf_counter()
    try:
        libraries = precompile(jobs)
    except CompilerUnavailable as error:
        print(
            f"ancf: no C compiler, nothing compiled: {error}. Runs use the NumPy kernels "
            f"({NUMPY_SLOWDOWN}); install a C compiler (gcc or clang) and run `ancf compile` again.",
            file=sys.stderr,
        )
        return EXIT_OK
    print("\n".join(report(libraries, time.perf_counter() - started)))
    return EXIT_OK if all(lib.status != "failed" for lib in libraries) else EXIT_FAILED


def schema(out: str | None) -> int:
    """`ancf schema`: the scene files' JSON Schema, on stdout or into a file."""
    from .scene.jsonschema import schema_text

    text = schema_text()
    if out is not None and not str(out).strip():
        print("ancf: error: --out: must name a file, got an empty string", file=sys.stderr)
        return EXIT_BAD_INPUT
    if out is None:
        sys.stdout.write(text)
        return EXIT_OK
    try:
        Path(out).write_text(text, encoding="utf-8")
    except OSError as error:
        print(
            f"ancf: error: {out}: --out: cannot write: {error.strerror or error}", file=sys.stderr
        )
        return EXIT_BAD_INPUT
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
