"""The energy-conserving scheme takes over where generalized-alpha stalls in a fold.

tests/data/berzeri32_fold.npz (t, q, qd of one sample, as a result.npz stores them) is the state
of the 32-element Berzeri-Shabana pendulum (scenes/berzeri_pendulum.toml, green-lagrange +
exact) at t = 11.254 s of a run with the defaults in the C engine (commit cc617de): its tip
element is folded (|r'| = 0.02 inside). Generalized-alpha started there with the defaults finds
no acceptable step down to the smallest one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ancf_runtime import run_dynamic
from ancf_runtime.app import cli
from ancf_runtime.core.initial_state import InitialState
from ancf_runtime.core.results import Result, SolverStats
from ancf_runtime.solvers.dynamics import takeover
from ancf_runtime.solvers.dynamics.driver import Trajectory
from ancf_runtime.solvers.failures import failure_message
from ancf_runtime.solvers.settings import DynamicOptions
from benchmarks import cases

FOLD = Path(__file__).parent / "data" / "berzeri32_fold.npz"
SCENES = Path(__file__).parent.parent / "scenes"
WINDOW = 0.1  # s of simulated time after the fold state


def fold_start() -> InitialState:
    return InitialState.from_result(FOLD)  # stored as a one-sample result.npz


def energy_numbers(result) -> tuple[float, float]:
    """(largest growth, largest |E - E0|) of the total energy, over max T."""
    total, kinetic = result.energy["total"], result.energy["kinetic"]
    scale = float(np.max(kinetic))
    return float(np.max(total - total[0])) / scale, float(np.max(np.abs(total - total[0]))) / scale


@pytest.mark.parametrize("engine", ["c", "python"])
def test_a_folded_soft_pendulum_completes_where_generalized_alpha_stalls(engine: str) -> None:
    system, _ = cases.berzeri_pendulum(32)
    start = fold_start()
    options = DynamicOptions(end_time=start.time + WINDOW, engine=engine)
    result = run_dynamic(system, options, (), start=start)
    assert result.ok, result.message
    assert result.stats.takeovers == 1
    ((t_from, t_to),) = result.extra["takeovers"]
    # from the last stored sample (here the start) over TAKEOVER_STEPS x time_step
    assert t_from == pytest.approx(start.time, abs=1e-12)
    assert t_to == pytest.approx(start.time + takeover.TAKEOVER_STEPS * options.time_step)
    assert "energy-conserving scheme took over" in result.extra["note"]
    # the samples stay on their 1 ms grid, none twice
    assert np.allclose(np.diff(result.t), options.time_step, rtol=0, atol=1e-12)
    assert result.t[-1] == pytest.approx(start.time + WINDOW)
    growth, drift = energy_numbers(result)
    assert growth <= 1e-3  # the bound for the defaults
    assert drift <= 1e-3
    # the state stays a beam: no stored sample is blown up
    assert np.max(np.abs(result.q)) < 10.0
    # result.npz and summary.json keep the windows and the count
    again = Result.from_arrays(result.arrays(), result.metadata(), "numpy")
    assert np.array_equal(again.extra["takeovers"], result.extra["takeovers"])
    assert again.stats.takeovers == 1
    assert result.quantities()["takeovers"].unit == "s"


def test_without_a_takeover_the_same_run_stalls_at_the_smallest_step(monkeypatch) -> None:
    monkeypatch.setattr(takeover, "MAX_TAKEOVERS", 0)
    system, _ = cases.berzeri_pendulum(32)
    start = fold_start()
    with pytest.warns(UserWarning):
        result = run_dynamic(system, DynamicOptions(end_time=start.time + WINDOW), (), start=start)
    assert not result.ok
    assert "at the smallest allowed step" in result.message
    assert result.t[-1] < start.time + 0.005


def test_fixed_steps_never_take_over() -> None:
    system, _ = cases.berzeri_pendulum(32)
    start = fold_start()
    options = DynamicOptions(end_time=start.time + WINDOW, adaptive=False)
    with pytest.warns(UserWarning):
        result = run_dynamic(system, options, (), start=start)
    assert not result.ok
    assert result.stats.takeovers == 0
    assert "takeovers" not in result.extra


# ----------------------------------------------------------------- the joining, on fake runs
def fake(times, status="ok", stalled_on="", work=None) -> Trajectory:
    n = len(times)
    work = list(np.arange(n, dtype=float)) if work is None else work
    return Trajectory(
        times=list(times),
        q=[np.full(2, t) for t in times],
        v=[np.zeros(2) for _ in times],
        work=work,
        dissipated=[0.5 * w for w in work],
        status=status,
        message="stalled here" if status != "ok" else "",
        stalled_on=stalled_on,
    )


class FakeSystem:
    """expand / expand_rate of a model without joints."""

    def expand(self, q, t):
        return q

    def expand_rate(self, v, t, q):
        return v


def stats_of(steps: int) -> SolverStats:
    return SolverStats(steps=steps, rejected_steps=1, newton_iterations=2 * steps)


def test_a_takeover_joins_runs_on_the_sample_grid_with_the_work_carried_on() -> None:
    options = DynamicOptions(end_time=0.1, time_step=1e-3)
    calls = []

    def run(segment_options, start):
        calls.append((segment_options.integrator, start.time, segment_options.end_time))
        t0 = start.time
        if segment_options.integrator == "energy-conserving":
            times = t0 + 1e-3 * np.arange(51)
            return fake(times), stats_of(50)
        times = t0 + 1e-3 * np.arange(round((0.1 - t0) / 1e-3) + 1)
        return fake(times), stats_of(len(times) - 1)

    first = fake([0.0, 1e-3, 2e-3], "failed", stalled_on="energy_gain")
    trajectory, stats, windows = takeover.through_folds(
        FakeSystem(), options, first, stats_of(2), run
    )
    assert calls[0][0] == "energy-conserving" and calls[0][1] == pytest.approx(2e-3)
    assert calls[0][2] == pytest.approx(52e-3)  # TAKEOVER_STEPS later, on the grid
    assert calls[1][0] == "generalized-alpha" and calls[1][1] == pytest.approx(52e-3)
    assert trajectory.status == "ok"
    assert windows == [pytest.approx((2e-3, 52e-3))]
    assert np.allclose(np.diff(trajectory.times), 1e-3)
    assert trajectory.times[-1] == pytest.approx(0.1)
    # the work continues: each run restarts its count at 0 from the previous run's last value
    assert np.all(np.diff(trajectory.work) > 0)
    assert trajectory.work[-1] == pytest.approx(2 + 50 + 48)
    assert trajectory.dissipated[-1] == pytest.approx(0.5 * trajectory.work[-1])
    assert stats.steps == 2 + 50 + 48 and stats.takeovers == 1
    assert stats.newton_iterations == 2 * stats.steps


def test_a_failed_takeover_says_where_generalized_alpha_stalled() -> None:
    """...and recommends neither integrator again (the issue: the advice never recommends the
    integrator that just failed)."""
    options = DynamicOptions(end_time=0.1, time_step=1e-3)

    def run(segment_options, start):
        failed = fake([start.time, start.time + 1e-3], "failed")
        failed.message = failure_message(segment_options, start.time, 1, 1e-10, "why", start.time)
        return failed, stats_of(1)

    first = fake([0.0, 1e-3], "failed", stalled_on="energy_gain")
    first.message = failure_message(options, 1e-3, 2, 1e-10, "it gained energy", 1e-3)
    trajectory, stats, windows = takeover.through_folds(
        FakeSystem(), options, first, stats_of(1), run
    )
    assert trajectory.status == "failed"
    message = trajectory.message
    assert message.startswith("energy-conserving failed at t = 0.001 s")
    assert "had taken over from generalized-alpha at t = 0.001 s, where generalized-alpha " in (
        message
    )
    assert "it gained energy" in message
    assert "integrator =" not in message  # neither scheme is recommended again
    assert "spectral_radius < 1" in message and "more elements" in message
    assert message.count("Results up to the last accepted state") == 1
    assert len(windows) == 1 and stats.takeovers == 1


@pytest.mark.parametrize(
    ("settings", "stalled_on"),
    [
        ({"adaptive": False}, "energy_gain"),
        ({"integrator": "energy-conserving"}, "energy_gain"),
        ({}, ""),  # failed, but not at the smallest step (max_steps, wall time, Ctrl-C)
        ({}, "state"),  # a stretch beyond any beam's or a NaN: a blow-up, no fold
        ({}, "energy_growth"),
    ],
)
def test_only_a_generalized_alpha_run_that_gains_energy_at_every_step_is_taken_over(
    settings: dict, stalled_on: str
) -> None:
    options = DynamicOptions(end_time=0.1, time_step=1e-3, **settings)

    def run(segment_options, start):  # pragma: no cover - must not be called
        raise AssertionError("no takeover expected")

    first = fake([0.0, 1e-3], "failed", stalled_on=stalled_on)
    trajectory, stats, windows = takeover.through_folds(
        FakeSystem(), options, first, stats_of(1), run
    )
    assert trajectory is first and windows == [] and stats.takeovers == 0


def test_a_run_out_of_steps_after_a_takeover_fails_and_says_so() -> None:
    # 150 attempts: 3 before the takeover, 51 in it; the 96 left cannot reach end_time
    options = DynamicOptions(end_time=0.1, time_step=1e-3, max_steps=150)

    def run(segment_options, start):
        assert segment_options.integrator == "energy-conserving"  # no budget left for more
        assert segment_options.max_steps == 150 - 3
        return fake(start.time + 1e-3 * np.arange(51)), stats_of(50)

    first = fake([0.0, 1e-3, 2e-3], "failed", stalled_on="energy_gain")
    trajectory, _, _ = takeover.through_folds(FakeSystem(), options, first, stats_of(2), run)
    assert trajectory.status == "failed"
    assert "max_steps = 150" in trajectory.message and "t = 0.052 s" in trajectory.message
    assert trajectory.times[-1] == pytest.approx(0.052)


def test_the_cli_says_where_the_energy_conserving_scheme_took_over(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    settings = ["beams.arm.elements=32", f"initial.from={FOLD}", "solver.end_time=11.31"]
    arguments = ["run", str(SCENES / "berzeri_pendulum.toml"), "--no-plots", "--out", str(out)]
    code = cli.main([*arguments, *(a for s in settings for a in ("--set", s))])
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "ancf: note: generalized-alpha found no acceptable step 1 time(s)" in printed
    assert "took over for 0.05 s in all (first from t = 11.254 to 11.304 s)" in printed
    with np.load(out / "result.npz") as data:
        assert np.allclose(data["takeovers"], [[11.254, 11.304]])
