"""The hard-case suite: every case with every integrator, side by side with Exudyn.

    python -m benchmarks.hard_cases            # full: benchmarks/results/hard_cases.md, .json,
                                               # and sections 3.1-3.3 of docs/report.md
    python -m benchmarks.hard_cases --quick    # shortened windows: hard_cases_quick.md, .json

Every number is printed as it is measured. The cases, their closed forms and the integrators:
benchmarks/hard/cases.py and runs.py; the sections and the targets of issue 12:
benchmarks/verification/hard_cases.py and benchmarks/hard/tables.py.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from .. import REPO_ROOT
from ..machine import cpu_name, git_state, load_average
from ..verification.hard_cases import sections_of
from ..verification.section import Context
from .cases import CASES
from .runs import DEFAULT_INTEGRATORS, INTEGRATORS
from .suite import run_suite

RESULTS_DIR = REPO_ROOT / "benchmarks" / "results"
REPORT = REPO_ROOT / "docs" / "report.md"
FIRST, NEXT = "### 3.1 ", "### 3.4 "  # the report's part that the suite writes


def header(command: str, load: tuple[float | None, float | None], wall: float) -> list[str]:
    start, end = (f"{v:.2f}" if v is not None else "n/a" for v in load)
    return [
        "# The hard-case suite",
        "",
        f"- machine: {cpu_name()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; "
        f"1-minute load average {start} at the start and {end} at the end (other jobs shared the CPUs)",
        f"- date: {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M UTC}; commit "
        f"{git_state(' + uncommitted changes')}; Python {platform.python_version()}, numpy {np.__version__}",
        f"- command: `{command}`; total wall time {wall:.0f} s",
        "",
    ]


def splice(report: Path, markdown: str, wall: float) -> None:
    """Replace sections 3.1-3.3 of the report (up to 3.4) and their rows in its time table."""
    text = report.read_text()
    start, stop = text.index(FIRST), text.index(NEXT)
    text = text[:start] + markdown.rstrip() + "\n\n" + text[stop:]
    title = markdown.splitlines()[0].removeprefix("### ")
    rows = re.compile(r"^\| 3\.[123] .*\|\n", re.MULTILINE)
    first = rows.search(text)
    if first:
        text = rows.sub("", text)
        text = (
            text[: first.start()]
            + f"| {title} (with 3.2 and 3.3) | {wall:.1f} |\n"
            + text[first.start() :]
        )
    report.write_text(text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="shortened windows, fewer Exudyn steps"
    )
    parser.add_argument("--cases", nargs="+", choices=sorted(CASES), help="run only these cases")
    parser.add_argument(
        "--integrators", nargs="+", choices=list(INTEGRATORS), help="run only these integrators"
    )
    parser.add_argument("--no-exudyn", action="store_true", help="our side only")
    parser.add_argument(
        "--no-blow-ups", action="store_true", help="skip the runs that must blow up"
    )
    parser.add_argument(
        "--no-report", action="store_true", help="do not write sections 3.1-3.3 of docs/report.md"
    )
    args = parser.parse_args(argv)
    command = "python -m benchmarks.hard_cases" + (
        " " + shlex.join(sys.argv[1:]) if sys.argv[1:] else ""
    )
    started, load_start = time.perf_counter(), load_average()
    keys = tuple(args.cases or CASES)
    suite = run_suite(
        keys,
        tuple(args.integrators or DEFAULT_INTEGRATORS),
        args.quick,
        not args.no_exudyn,
        not args.no_blow_ups,
    )
    wall = time.perf_counter() - started
    suffix = "_quick" if args.quick else ""
    figures = (
        (REPO_ROOT / "docs" / "figures")
        if not args.quick
        else (REPO_ROOT / "out" / "hard-cases-quick")
    )
    figures.mkdir(parents=True, exist_ok=True)
    section = sections_of(suite, Context(args.quick, figures))
    section.wall_time = wall
    markdown = section.markdown()
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    lines = header(command, (load_start, load_average()), wall)
    (RESULTS_DIR / f"hard_cases{suffix}.md").write_text(
        "\n".join(lines)
        + markdown.replace(
            "](figures/", "](../../docs/figures/" if not args.quick else f"]({figures}/"
        )
        + "\n"
    )
    raw = {
        "command": command,
        "quick": args.quick,
        "wall": wall,
        "rows": [r.as_dict() for r in suite.rows],
        "exudyn": [r.as_dict() for r in suite.exudyn],
        "blow_ups": [r.as_dict() for r in suite.blow_ups],
        "delays": suite.delays,
    }
    (RESULTS_DIR / f"hard_cases{suffix}.json").write_text(json.dumps(raw, indent=1, default=str))
    complete = set(keys) == set(CASES) and not args.integrators
    if not args.quick and not args.no_report and complete:
        splice(REPORT, markdown, wall)
        print(f"wrote sections 3.1-3.3 of {REPORT.relative_to(REPO_ROOT)}")
    print(f"written: benchmarks/results/hard_cases{suffix}.md (.json) in {wall:.0f} s")
    return 0
