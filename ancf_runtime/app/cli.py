"""The `ancf` command: run a scene into a results folder, or check a scene.

    ancf run scenes/paper_pendulum.toml --out results/pendulum
    ancf check scenes/paper_pendulum.toml --set beams.arm.elements=8
    ancf sweep scenes/sweeps/paper_pendulum_E.toml --out results/sweep_E

Exit codes: 0 ok, 2 a bad scene or bad arguments (one line on stderr), 3 a simulation that
failed (its partial results are written and summary.json says "failed"). Imports stay light:
the runtime loads after the arguments are read, matplotlib only when plotting.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from .. import __version__
from .scene import SceneError, build_system, load_scene

if TYPE_CHECKING:
    from ..core.results import Result
    from .scene import Scene

EXIT_OK, EXIT_BAD_INPUT, EXIT_FAILED = 0, 2, 3
FAILURES_SHOWN = 5  # failed sweep cases listed on stderr


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad argument in one line instead of usage + exit."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(f"{message} (see `ancf {self.prog.split()[-1]} --help`)")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="ancf", description="Planar ANCF flexible-beam simulator.")
    parser.add_argument("--version", action="version", version=f"ancf {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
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
    run_command.add_argument("--out", type=Path, required=True, help="results folder (created)")
    run_command.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    run_command.add_argument("--animate", action="store_true", help="also write animation.gif")
    run_command.add_argument(
        "--quiet", action="store_true", help="no progress bar and no report line"
    )
    sweep_command = commands.add_parser("sweep", help="run a parameter sweep over a scene")
    sweep_command.add_argument("sweep", type=Path, help="the sweep file (TOML)")
    sweep_command.add_argument("--out", type=Path, required=True, help="sweep folder (created)")
    sweep_command.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786"
    )
    sweep_command.add_argument(
        "--workers", type=int, metavar="N", help="local worker processes (default: the cores)"
    )
    sweep_command.add_argument(
        "--summary-only", action="store_true", help="only the table: no result folder per case"
    )
    sweep_command.add_argument(
        "--quiet", action="store_true", help="no progress bar and no report line"
    )
    return parser


def _warn_one_line(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"ancf: warning: {' '.join(str(message).split())}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `ancf` console script; returns the exit code."""
    try:
        args = _parser().parse_args(argv)
    except _UsageError as error:
        print(f"ancf: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SystemExit as exit_:  # --help and --version
        return int(exit_.code or 0)
    with warnings.catch_warnings():
        warnings.showwarning = _warn_one_line
        try:
            if args.command == "check":
                return check(args.scene, args.set, args.backend)
            if args.command == "sweep":
                return sweep(args)
            return run(args)
        except SceneError as error:
            print(f"ancf: error: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT


# ---------------------------------------------------------------------------- run
def _command(args: argparse.Namespace) -> list[str]:
    """The command line that replays this run."""
    return ["ancf", "run", str(args.scene), *(f"--set={s}" for s in args.set)]


def run(args: argparse.Namespace) -> int:
    """`ancf run`: the pipeline into --out; returns the exit code."""
    from .pipeline import execute, prepare_folder
    from .progress import Progress

    started = time.perf_counter()
    scene = load_scene(args.scene, args.set)
    prepare_folder(args.out)
    try:
        outcome = execute(
            scene,
            backend=args.backend,
            out=args.out,
            plots=scene.output.plots and not args.no_plots,
            animate=args.animate or scene.output.animate,
            progress=Progress(sys.stderr, enabled=not args.quiet),
            command=_command(args),
            started=started,
        )
    except OSError as error:
        print(f"ancf: error: cannot write the results into {args.out}: {error}", file=sys.stderr)
        return EXIT_FAILED
    if outcome.status != "ok":
        print(f"ancf: simulation failed: {' '.join(outcome.message.split())}", file=sys.stderr)
        print(f"ancf: partial results in {args.out}", file=sys.stderr)
        return EXIT_FAILED
    if not args.quiet:
        print(_report(scene, outcome.result, outcome.analysis_time, args.out, outcome.files))
    return EXIT_OK


def _report(scene: Scene, result: Result, seconds: float, folder: Path, files: list[str]) -> str:
    steps = result.stats.steps
    what = {
        "dynamic": f"{steps} steps",
        "static": f"{steps} load steps",
        "buckling": f"{len(result.extra.get('buckling_factors', []))} buckling factors",
    }.get(scene.analysis, f"{len(result.extra.get('frequencies_hz', []))} modes")
    note = f" ({result.message})" if result.message else ""
    return f"ancf: {scene.analysis} ({result.method}) ok: {what}{note} in {seconds:.3g} s; {len(files)} files in {folder}"


# ---------------------------------------------------------------------------- check
def check(path: Path, overrides: list[str], backend: str | None) -> int:
    """`ancf check`: validate a scene, build its system and describe it."""
    from .check import describe

    scene = load_scene(path, overrides)
    system = build_system(scene, backend)
    print("\n".join(describe(scene, system)))
    print("scene ok")
    return EXIT_OK


# ---------------------------------------------------------------------------- sweep
def sweep(args: argparse.Namespace) -> int:
    """`ancf sweep`: run a sweep file into --out; returns the exit code."""
    from .sweep import SweepError, run_sweep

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


if __name__ == "__main__":
    sys.exit(main())
