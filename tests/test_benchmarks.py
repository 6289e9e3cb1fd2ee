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
    "rk4_step_cost",
    "reaction_cost",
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


def test_work_precision_runs_rk4_at_the_largest_step_a_user_would_take() -> None:
    """0.8 x RK4's stability limit, rounded down to 3 digits, leads the steps when it is above
    the swept ones below it: Berzeri's limit 3.89 ms adds 3.11 ms before 2 ms; a limit whose
    0.8 x is a swept step adds nothing; the stiff pendulum's 26.7 us adds 21.3 us."""
    from benchmarks.precision.sweep import STEPS, rk4_steps

    assert rk4_steps(STEPS, 3.89e-3) == [3.11e-3, *STEPS[1:]]
    assert rk4_steps(STEPS, 1.25e-3) == list(STEPS[2:])  # 0.8 x 1.25 ms = 1 ms, swept
    assert rk4_steps(STEPS, 2.67e-5) == [2.13e-5, 1.25e-4 / 8]


def test_a_front_bounds_our_time_beyond_its_runs_and_never_exudyns() -> None:
    """RK4's cheapest run (its largest stable step) may already be more accurate than the error
    compared at: that run's time bounds the time to reach the error (flagged an upper bound).
    Exudyn's time is never taken beyond its measured runs."""
    import numpy as np

    from benchmarks.precision.tables import Front

    front = Front(np.array([2e-8, 1.9e-4, 6.8e-4]), np.array([0.05, 0.0024, 0.0018]), 6.8e-4)
    assert front.time_at(1e-3, bound_beyond=True) == (0.0018, True)
    time, flat = front.time_at(1e-3)
    assert np.isnan(time) and not flat
    time, flat = front.time_at(6.8e-4)  # a measured point
    assert time == pytest.approx(0.0018) and not flat
    assert np.isnan(front.time_at(1e-9, bound_beyond=True)[0])  # below the front: no bound
