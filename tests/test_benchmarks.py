"""The benchmark commands that README.md and docs/ cite start, as files and as modules."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import REPO

COMMANDS = [
    "report",
    "work_precision",
    "floating_frame_report",
    "bench_kernels",
    "bench_stepper",
    "bench_moments",
    "sweep_plot",
    "formulations",
    "hard_cases",
]


@pytest.mark.parametrize("name", COMMANDS)
@pytest.mark.parametrize("form", ["file", "module"])
def test_benchmark_command_starts(name: str, form: str) -> None:
    """`python benchmarks/<name>.py --help` and `python -m benchmarks.<name> --help`."""
    target = [f"benchmarks/{name}.py"] if form == "file" else ["-m", f"benchmarks.{name}"]
    done = subprocess.run(
        [sys.executable, *target, "--help"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: ")
