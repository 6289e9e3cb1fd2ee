"""Newton with a kept factorization (modified, auto) against full Newton on the same runs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import DynamicOptions, Probe, run_dynamic
from ancf_runtime.core.errors import OptionError
from ancf_runtime.solvers.dynamics.stepper import KEPT_FLOOR, kept_tolerance, refresh_cost
from benchmarks import cases


def _tip(system, arm, h: float, newton: str, end_time: float = 1.0):
    options = DynamicOptions(
        time_step=h, end_time=end_time, adaptive=False, newton=newton, every=round(0.01 / h)
    )
    result = run_dynamic(system, options, (Probe("tip", "position", arm.end_point),))
    assert result.ok, result.message
    return result, np.asarray(result.probes["tip"])


@needs_compiler
def test_a_kept_factorization_converges_as_far_as_full_newton_at_small_steps() -> None:
    """The 16-element paper pendulum (engineering + reissner) at h = 62.5 us for 1 s: with a
    kept factorization the tip stays within 2 % of the discretization error of full Newton's
    (estimated by full Newton at 2h). Measured: 2.8e-8 m (modified) and 3.3e-8 m (auto) against
    2.6e-6 m. While the error left was measured against the state's tolerance (1e-8), modified
    Newton's tip was 5.7e-5 m off (the Newton error feeds the accelerations as dq / (beta h^2))."""
    system, arm = cases.paper_pendulum(16, formulation=cases.EXUDYN_MODEL)
    h = 6.25e-5
    full, tip_full = _tip(system, arm, h, "full")
    _, tip_coarse = _tip(system, arm, 2 * h, "full")
    discretization = float(np.max(np.abs(tip_coarse - tip_full)))
    assert discretization > 1e-7
    for newton in ("modified", "auto"):
        reused, tip = _tip(system, arm, h, newton)
        assert reused.stats.factorizations < 0.2 * full.stats.factorizations
        assert float(np.max(np.abs(tip - tip_full))) < 0.02 * discretization, newton


def test_auto_refactors_where_kept_iterations_would_cost_more(paper_pendulum) -> None:
    """At h = 4 ms on the 4-element pendulum (Python loop: one home of the rule, the C engine
    mirrors it) the kept factorization contracts slowly: auto takes fresh Jacobians more often
    than modified and fewer Newton iterations, and both give full Newton's tip to 1e-9 m."""
    system, arm = paper_pendulum
    runs = {}
    for newton in ("full", "modified", "auto"):
        options = DynamicOptions(
            time_step=4e-3, end_time=0.4, adaptive=False, newton=newton, engine="python"
        )
        runs[newton] = run_dynamic(system, options, (Probe("tip", "position", arm.end_point),))
        assert runs[newton].ok
    full, modified, auto = runs["full"], runs["modified"], runs["auto"]
    assert modified.stats.factorizations < auto.stats.factorizations
    assert auto.stats.factorizations < full.stats.factorizations
    assert auto.stats.newton_iterations < modified.stats.newton_iterations
    for reused in (modified, auto):
        assert np.abs(reused.probes["tip"] - full.probes["tip"]).max() < 1e-9


def test_the_error_a_kept_factorization_may_leave() -> None:
    """tolerance^2 (what full Newton's quadratic step leaves), not below the round-off floor;
    auto prices a fresh factorization, modified keeps its factorization while it can."""
    assert kept_tolerance(1e-8) == KEPT_FLOOR == 1e-13
    assert kept_tolerance(1e-4) == pytest.approx(1e-8)
    assert math.isfinite(refresh_cost("auto")) and refresh_cost("modified") == math.inf
    with pytest.raises(OptionError, match="unknown newton mode 'chord'; allowed: full"):
        DynamicOptions(newton="chord")
