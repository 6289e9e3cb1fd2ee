"""Newton with a kept factorization (modified, auto) against full Newton on the same runs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import DynamicOptions, Probe, run_dynamic
from ancf_runtime.core.errors import OptionError
from ancf_runtime.solvers.dynamics import stepper as stepper_module
from ancf_runtime.solvers.dynamics.stepper import (
    KEPT_FLOOR,
    error_target,
    kept_tolerance,
    refresh_cost,
)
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


def _controlled(
    system, arm, integrator: str, newton: str, engine: str, error_tolerance: float = 1e-3
):
    options = DynamicOptions(
        integrator=integrator,
        time_step=4e-3,
        end_time=1.0,
        error_tolerance=error_tolerance,
        newton=newton,
        every=5,
        engine=engine,
    )
    result = run_dynamic(system, options, (Probe("tip", "position", arm.end_point),))
    assert result.ok, result.message
    return result, np.asarray(result.probes["tip"])


@needs_compiler
def test_with_error_control_a_fresh_newton_step_stops_at_a_fraction_of_the_local_error(
    paper_pendulum, monkeypatch
) -> None:
    """4-element pendulum, generalized-alpha with error_tolerance 1e-3 (h <= 4 ms, 1 s): a fresh
    iteration whose error left (its increment, or rate^2 / (1 - rate) times it after a fresh
    iteration before) is below NEWTON_ERROR_FRACTION x error_tolerance, per coordinate against
    error_scale, ends the solve. Full Newton then needs fewer iterations for the same answer:
    the error a quadratic step leaves is far below the step's own local error. Measured: 504
    instead of 816 iterations, tips within 3.6e-7 m (the run's tip error is 1.5e-3 m). The C
    engine takes the same decisions: same iteration counts, tips within 1.3e-13 m. Without
    error control nothing changes."""
    system, arm = paper_pendulum
    targeted = {
        e: _controlled(system, arm, "generalized-alpha", "full", e) for e in ("c", "python")
    }
    for engine in ("c", "python"):
        monkeypatch.setattr(stepper_module, "NEWTON_ERROR_FRACTION", 0.0)
        untargeted, tip_untargeted = _controlled(system, arm, "generalized-alpha", "full", engine)
        monkeypatch.undo()
        result, tip = targeted[engine]
        assert result.stats.steps == untargeted.stats.steps
        assert result.stats.newton_iterations < 0.85 * untargeted.stats.newton_iterations
        assert float(np.max(np.abs(tip - tip_untargeted))) < 1e-6
    (c, tip_c), (python, tip_python) = targeted["c"], targeted["python"]
    assert c.stats.newton_iterations == python.stats.newton_iterations
    assert float(np.max(np.abs(tip_c - tip_python))) < 1e-12
    fixed = DynamicOptions(adaptive=False)
    assert error_target(fixed, True) == 0.0
    assert error_target(DynamicOptions(error_tolerance=1e-3), True) == pytest.approx(
        stepper_module.NEWTON_ERROR_FRACTION * 1e-3
    )


def test_the_energy_conserving_newton_keeps_its_full_accuracy_under_error_control(
    paper_pendulum, monkeypatch
) -> None:
    """Its energy balance holds only to the error Newton leaves, so it never stops at the
    error target: the same iterations and the same tip, bit for bit, with or without it."""
    system, arm = paper_pendulum
    result, tip = _controlled(system, arm, "energy-conserving", "full", "python")
    monkeypatch.setattr(stepper_module, "NEWTON_ERROR_FRACTION", 0.0)
    untargeted, tip_untargeted = _controlled(system, arm, "energy-conserving", "full", "python")
    assert result.stats.newton_iterations == untargeted.stats.newton_iterations
    assert np.array_equal(tip, tip_untargeted)


def test_the_error_target_shrinks_with_the_step_as_h_squared(paper_pendulum) -> None:
    """An error e of q1 is an error of about 2 e / h of v1, so a target fixed in q would feed
    energy into the motion at small steps (measured: the chain of three soft beams of the
    hard-case suite gained 0.9 J per step at h = 2e-10 s and failed at t = 7.25 s; with the
    target shrinking as (h / time_step)^2 it completes its 10 s). One increment, three steps."""
    from ancf_runtime.core.results import SolverStats
    from ancf_runtime.solvers.dynamics.problem import AncfProblem

    system, _ = paper_pendulum
    options = DynamicOptions(time_step=1e-3, error_tolerance=1e-3)
    problem = AncfProblem(system)
    newton = stepper_module.Newton(
        problem, options, SolverStats(), error_target=error_target(options, True)
    )
    target = newton.error_target  # 1e-5 of error_scale
    increment = 0.5 * target * problem.error_scale  # half the target, in every coordinate
    size = float(np.max(np.abs(increment)))
    assert newton._within_error_target(increment, size, None, 1e-3, True)
    assert newton._within_error_target(increment, size, None, 0.75e-3, True)  # 0.5 <= 0.5625
    assert not newton._within_error_target(increment, size, None, 0.5e-3, True)  # 0.5 > 0.25
    # after a fresh iteration with an increment 4x larger: rate 1/4, error left (quadratic
    # convergence) rate^2 / (1 - rate) = 1/12 of it: 6 x 1/12 = 0.5 of the target (the linear
    # estimate rate / (1 - rate) = 1/3 said 2 and iterated once more)
    assert newton._within_error_target(12 * increment, 12 * size, 48 * size, 1e-3, True)
    assert not newton._within_error_target(36 * increment, 36 * size, 144 * size, 1e-3, True)
    assert not newton._within_error_target(3 * increment, 3 * size, 4 * size, 1e-3, True)  # 3.4
    # after an increment of the solve grew: the linear estimate, 1/3 of it: 2 x the target
    assert not newton._within_error_target(12 * increment, 12 * size, 48 * size, 1e-3, False)
    assert newton._within_error_target(3 * increment, 3 * size, 12 * size, 1e-3, False)  # 0.5


@needs_compiler
def test_two_fresh_iterations_leave_the_error_of_quadratic_convergence(
    paper_pendulum, monkeypatch
) -> None:
    """4-element pendulum, generalized-alpha, error_tolerance 1e-4 (h <= 4 ms, 1 s): after two
    fresh iterations full Newton's error left is rate^2 / (1 - rate) times the last increment
    (e_k+1 = K e_k^2 with K from the two increments), not Hairer's linear rate / (1 - rate) of
    a kept factorization. The same 317 steps take 748 instead of 816 iterations (1038 without
    the error target); the tip stays within 7.4e-8 m of the runs without the target and with
    the linear rule (its tip error against h = 10 us is 5.1e-4 m). The C engine takes the same
    decisions: the same iteration counts, tips within 1e-11 m."""
    system, arm = paper_pendulum

    def run(engine: str):
        return _controlled(system, arm, "generalized-alpha", "full", engine, 1e-4)

    quadratic, tip = run("python")
    c, tip_c = run("c")
    within = stepper_module.Newton._within_error_target

    def linear_rule(self, increment, size, previous_fresh, h, contracting) -> bool:
        """The rule before: Hairer's linear rate / (1 - rate) after a fresh iteration."""
        return within(self, increment, size, previous_fresh, h, False)

    monkeypatch.setattr(stepper_module.Newton, "_within_error_target", linear_rule)
    linear, tip_linear = run("python")
    monkeypatch.setattr(stepper_module, "NEWTON_ERROR_FRACTION", 0.0)
    untargeted, tip_untargeted = run("python")
    assert quadratic.stats.steps == linear.stats.steps == untargeted.stats.steps == 317
    assert quadratic.stats.newton_iterations == 748
    assert linear.stats.newton_iterations == 816
    assert untargeted.stats.newton_iterations == 1038
    assert float(np.max(np.abs(tip - tip_untargeted))) < 2e-7
    assert float(np.max(np.abs(tip - tip_linear))) < 2e-7
    assert c.stats.newton_iterations == quadratic.stats.newton_iterations
    assert float(np.max(np.abs(tip_c - tip))) < 1e-10


@needs_compiler
def test_the_quadratic_model_waits_for_fast_contraction(paper_pendulum, monkeypatch) -> None:
    """auto Newton, error_tolerance 1e-3 (h <= 4 ms, 1 s): after a slow kept factorization its
    fresh iterations often start far from the solution (an increment grows before it shrinks),
    where two increments say nothing about quadratic convergence; once an increment of a solve
    was above CONTRACTION of the one before, the error left is the linear rate / (1 - rate)
    again. Measured: 1046 iterations, the tip within 9.3e-6 m of the run without the error
    target (1487 iterations); with the
    quadratic model everywhere 917 iterations and 3.4e-5 m (errors left up to 12 x the target
    on the work-precision pendulum). The C engine: the same iterations, tips within 1e-11 m."""
    system, arm = paper_pendulum
    result, tip = _controlled(system, arm, "generalized-alpha", "auto", "python")
    c, tip_c = _controlled(system, arm, "generalized-alpha", "auto", "c")
    within = stepper_module.Newton._within_error_target

    def always_quadratic(self, increment, size, previous_fresh, h, contracting) -> bool:
        return within(self, increment, size, previous_fresh, h, True)

    monkeypatch.setattr(stepper_module.Newton, "_within_error_target", always_quadratic)
    eager, tip_eager = _controlled(system, arm, "generalized-alpha", "auto", "python")
    monkeypatch.undo()
    monkeypatch.setattr(stepper_module, "NEWTON_ERROR_FRACTION", 0.0)
    untargeted, tip_untargeted = _controlled(system, arm, "generalized-alpha", "auto", "python")
    assert result.stats.steps == eager.stats.steps == untargeted.stats.steps
    assert result.stats.newton_iterations == 1046
    assert eager.stats.newton_iterations == 917
    assert untargeted.stats.newton_iterations == 1487
    assert float(np.max(np.abs(tip - tip_untargeted))) < 1.2e-5
    assert float(np.max(np.abs(tip_eager - tip_untargeted))) > 3e-5
    assert c.stats.newton_iterations == result.stats.newton_iterations
    assert float(np.max(np.abs(tip_c - tip))) < 1e-10
