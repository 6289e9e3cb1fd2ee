"""The floating-frame model on the one integration core: its DynamicProblem, the C engine
against the Python loop, and the engine choice."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler
from test_floating_frame import pendulum, spin_up, tip_deflection

from ancf_runtime import DynamicOptions, Joint, Rotation
from ancf_runtime import floating_frame as ff
from ancf_runtime.core.results import Result, SolverStats
from ancf_runtime.floating_frame.problem import FloatingFrameProblem

COUNTS = (
    "steps",
    "rejected_steps",
    "rejected_monitor",
    "newton_iterations",
    "factorizations",
    "jacobian_evaluations",
    "force_evaluations",
)


def _driven(speed: float = 3.0, ramp: float = 1.0):
    """Kane's beam driven to `speed` (rad/s) in `ramp` s, then at constant spin; its model."""
    model, beam = spin_up(speed)
    model.joints[0] = Joint("clamp", beam.start_point, rotation=Rotation("spin-up", speed, ramp))
    return model, beam


@pytest.mark.parametrize("driven", [False, True])
@pytest.mark.parametrize("stiffening", [False, True])
def test_the_energy_step_matrix_is_the_exact_derivative_of_its_residual(driven, stiffening):
    """Newton's matrix of the discrete-gradient step in momenta against central differences
    of its residual, at a random state (measured: 4e-11 relative)."""
    model, _ = _driven() if driven else pendulum()
    problem = FloatingFrameProblem(ff.FloatingFrameBeam(model, modes=3, stiffening=stiffening))
    rng = np.random.default_rng(1)
    q0, v0 = problem.initial_state()
    q0, v0 = q0 + rng.normal(0, 0.1, problem.n), v0 + rng.normal(0, 0.5, problem.n)
    t, h, stats = 0.4, 1e-2, SolverStats()
    q1 = q0 + h * v0 + rng.normal(0, 1e-3, problem.n)
    _, storage = problem.energy_residual(q0, v0, q1, t, h, True, stats)
    matrix = storage.reshape(problem.n, problem.n).T
    differences = np.empty_like(matrix)
    for k in range(problem.n):
        step = np.zeros(problem.n)
        step[k] = 1e-7
        plus = problem.energy_residual(q0, v0, q1 + step, t, h, False, stats)[0]
        minus = problem.energy_residual(q0, v0, q1 - step, t, h, False, stats)[0]
        differences[:, k] = (plus - minus) / 2e-7
    assert np.abs(matrix - differences).max() < 1e-8 * np.abs(matrix).max()


def both(model, beam, stiffening: bool, **options) -> tuple[Result, Result]:
    """(Python loop, C engine) runs of the same 3-mode model and options."""
    runs = [
        ff.simulate(
            model,
            modes=3,
            stiffening=stiffening,
            options=DynamicOptions(engine=engine, **options),
            probes=tip_deflection(beam),
        )
        for engine in ("python", "c")
    ]
    assert [r.extra["engine"] for r in runs] == ["python", "c"]
    return runs[0], runs[1]


def assert_same_run(python: Result, c: Result, bound: float = 1e-12) -> None:
    """Same samples, statistics, status and message; states within bound of max |x|."""
    assert c.status == python.status and c.message == python.message
    assert [getattr(c.stats, k) for k in COUNTS] == [getattr(python.stats, k) for k in COUNTS]
    np.testing.assert_allclose(c.t, python.t, rtol=0, atol=1e-12)
    for key in ("modal_state", "modal_rate"):
        x, y = python.extra[key], c.extra[key]
        assert np.abs(x - y).max() <= bound * np.abs(x).max(), key


@needs_compiler
@pytest.mark.parametrize(
    ("integrator", "time_step", "end_time"),
    [("generalized-alpha", 1e-3, 2.0), ("energy-conserving", 1e-3, 2.0), ("rk4", 1e-4, 0.5)],
)
def test_c_engine_matches_the_python_loop_on_the_paper_pendulum(integrator, time_step, end_time):
    """The pinned pendulum (stiffened, 3 modes) with error control: measured equal to 3e-13
    (energy-conserving) and to the last bit (generalized-alpha, rk4), identical counts; the
    energy-conserving Newton takes 2 iterations a step (its matrix is exact)."""
    model, arm = pendulum()
    python, c = both(
        model, arm, True, integrator=integrator, time_step=time_step, end_time=end_time
    )
    assert python.ok and python.stats.steps == round(end_time / time_step)
    assert_same_run(python, c)
    if integrator == "energy-conserving":
        assert python.stats.newton_iterations == 2 * python.stats.steps
        assert np.abs(c.energy["total"]).max() < 1e-6 * c.energy["kinetic"].max()


@needs_compiler
@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_c_engine_matches_the_python_loop_on_a_driven_beam(integrator):
    """Kane's beam spun up to 3 rad/s in 1 s, 4 s (stiffened): the drive, its frozen
    energy-conserving step and the Jacobian of the clamped modes, equal to 1e-12."""
    model, beam = _driven()
    python, c = both(model, beam, True, integrator=integrator, time_step=1e-2, end_time=4.0)
    assert python.ok
    assert_same_run(python, c)


@needs_compiler
def test_the_linear_models_divergence_is_worded_alike_by_both_engines():
    """The linear model spun up to 10 rad/s fails in both engines with the same message: the
    C engine reports the deflection and the spin rate, the Python words them."""
    model, beam = spin_up(10.0)
    python, c = both(
        model, beam, False, integrator="energy-conserving", time_step=1e-2, end_time=8.0
    )
    assert python.status == "failed"
    assert "exceeds 1 x the beam length" in c.message and "above its critical speed" in c.message
    assert_same_run(python, c)


@needs_compiler
def test_auto_runs_the_c_engine_and_falls_back_where_it_has_no_stepper():
    model, _ = pendulum()
    options = {"time_step": 1e-3, "end_time": 0.01}
    result = ff.simulate(model, modes=2, options=DynamicOptions(**options))
    assert result.extra["engine"] == "c" and "engine_fallback" not in result.extra
    for integrator in ("adaptive-explicit", "radau"):
        auto = ff.simulate(model, modes=2, options=DynamicOptions(integrator=integrator, **options))
        assert auto.ok and auto.extra["engine"] == "python"
        assert "has no C stepper" in auto.extra["engine_fallback"]
    with pytest.raises(ValueError, match="engine 'c' cannot run this model"):
        ff.simulate(model, options=DynamicOptions(integrator="radau", engine="c", **options))
    numpy = ff.simulate(model, modes=2, options=DynamicOptions(**options), backend="numpy")
    assert numpy.extra["engine"] == "python" and "NumPy" in numpy.extra["engine_fallback"]
