"""The integration core against closed forms: the chord error is gone from generalized-alpha,
the energy-conserving scheme converges quadratically and keeps its energy, error control works,
and runs that blow up or cannot progress stop at once with a reason."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import Beam, DynamicOptions, Joint, Load, Model, Probe, System, run_dynamic
from benchmarks import cases
from benchmarks.cases import PAPER
from benchmarks.references import rigid_pendulum_max_pin_force, rotating_bar_tension

LENGTH = 1.8  # m, the paper pendulum
MASS = PAPER.mass_per_length * LENGTH


@pytest.mark.parametrize("adaptive", [False, True])
def test_stiff_pendulum_pulls_its_pin_like_the_rigid_compound_pendulum(adaptive: bool) -> None:
    """E x 1e4, h = 1 ms: the pin force at the bottom is 5/2 m g (measured 1.0009 x). The
    Chung-Hulbert form, with forces at q_{n+1-alpha_f}, reported 11,600 x this."""
    system, arm = cases.paper_pendulum(youngs_modulus_factor=1e4)
    options = DynamicOptions(time_step=1e-3, end_time=0.8, adaptive=adaptive)
    result = run_dynamic(system, options, (Probe("tip", "position", arm.end_point),))
    assert result.ok, result.message
    pin = result.reactions[system.model.joint_names()[0]]
    largest = float(np.hypot(pin[:, 0], pin[:, 1]).max())
    assert largest == pytest.approx(rigid_pendulum_max_pin_force(MASS, 9.81), rel=0.01)


def whirl(integrator: str, time_step: float) -> float:
    """Mean tension at the pin over 0.5 s of the paper beam turning at 20 rad/s, no gravity."""
    system, arm = cases.paper_pendulum(angular_velocity=20.0, settings=["model.gravity=[0.0, 0.0]"])
    options = DynamicOptions(
        integrator=integrator, time_step=time_step, end_time=0.5, adaptive=False
    )
    result = run_dynamic(system, options, (Probe("N", "normal_force", arm.start_point),))
    assert result.ok, result.message
    return float(result.probes["N"].mean())


def test_whirling_beam_tension_is_the_centripetal_force() -> None:
    """generalized-alpha at h = 1 ms: rho A w^2 L^2 / 2 within 1 % (measured 0.9988; the
    Chung-Hulbert form gave 2.9 x). The mean is over the axial vibration the rigid start
    excites (N(0) swings between 0 and 2 x its mean)."""
    assert whirl("generalized-alpha", 1e-3) == pytest.approx(
        rotating_bar_tension(PAPER.mass_per_length, 20.0, LENGTH), rel=0.01
    )


def test_the_midpoint_rule_stores_the_chord_strain_of_a_rotating_beam() -> None:
    """The energy-conserving scheme evaluates forces at the midpoint of a chord, so the stored
    states of a rotating stiff beam carry the extra strain (w h)^2 / 8: measured 8.6 kN over
    the rigid 4.48 kN at h = 1 ms, EA (w h)^2 / 8 = 8.6 kN. It falls as h^2."""
    rigid = rotating_bar_tension(PAPER.mass_per_length, 20.0, LENGTH)
    chord = PAPER.axial_stiffness * (20.0 * 1e-3) ** 2 / 8
    assert whirl("energy-conserving", 1e-3) - rigid == pytest.approx(chord, rel=0.05)
    assert whirl("energy-conserving", 1e-4) - rigid == pytest.approx(chord / 100, rel=0.3)


def test_energy_conserving_newton_converges_quadratically_and_keeps_the_energy() -> None:
    """Paper pendulum, fixed h = 1 ms: under 3 Newton iterations a step with the exact Jacobian
    of the element-wise discrete gradient (measured 2.93), energy kept to 1e-9 of max T."""
    system, _ = cases.paper_pendulum()
    options = DynamicOptions(
        integrator="energy-conserving", time_step=1e-3, end_time=2.0, newton="full"
    )
    result = run_dynamic(system, replace_adaptive(options, False))
    assert result.ok and result.stats.rejected_steps == 0, result.message
    assert result.stats.newton_iterations < 3 * result.stats.steps
    total, kinetic = result.energy["total"], result.energy["kinetic"]
    assert np.abs(total - total[0]).max() < 1e-9 * kinetic.max()


def replace_adaptive(options: DynamicOptions, adaptive: bool) -> DynamicOptions:
    from dataclasses import replace

    return replace(options, adaptive=adaptive)


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_error_control_follows_its_tolerance(integrator: str) -> None:
    """Berzeri-Shabana pendulum (8 elements) over 0.5 s: the tip error against a run 100 x
    tighter falls with the tolerance, and few steps are rejected."""
    system, arm = cases.berzeri_pendulum(8)
    probes = (Probe("tip", "position", arm.end_point),)

    def tip(tolerance: float):
        options = DynamicOptions(
            integrator=integrator, end_time=0.5, error_tolerance=tolerance, tolerance=1e-10
        )
        result = run_dynamic(system, options, probes)
        assert result.ok, result.message
        return result

    reference = tip(1e-8).probes["tip"]
    errors, steps = [], []
    for tolerance in (1e-4, 1e-5, 1e-6):
        result = tip(tolerance)
        errors.append(np.abs(result.probes["tip"] - reference).max())
        steps.append(result.stats.steps)
        assert result.stats.rejected_steps <= 0.05 * result.stats.steps
    assert errors[0] > errors[1] > errors[2] and steps[0] < steps[1] < steps[2]
    assert errors[2] < 1e-4  # m


@needs_compiler
@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_c_engine_and_python_loop_take_the_same_adaptive_steps(integrator: str) -> None:
    """Error control on (tolerance 1e-6): the same accepted and rejected steps, states equal to
    1e-10 of their size."""
    system, arm = cases.paper_pendulum()
    results = [
        run_dynamic(
            system,
            DynamicOptions(
                integrator=integrator, end_time=0.5, error_tolerance=1e-6, engine=engine
            ),
            (Probe("tip", "position", arm.end_point),),
        )
        for engine in ("python", "c")
    ]
    python, c = results
    assert python.extra["engine"] == "python" and c.extra["engine"] == "c"
    assert python.stats.steps == c.stats.steps > 500  # error control went below 1 ms
    assert python.stats.rejected_steps == c.stats.rejected_steps
    assert np.abs(python.q - c.q).max() < 1e-10 * np.abs(python.q).max()


def overloaded_cantilever(force: float) -> tuple[System, Beam]:
    model = Model()
    beam = model.add_beam(Beam("beam", (0.0, 0.0), (1.0, 0.0), 4, 1000.0, 1e9, 1e-3, 1e-8))
    model.add_joint(Joint("clamp", beam.start_point))
    model.add_load(Load("force", beam.end_point, (0.0, -force)))
    return System(model), beam


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving", "rk4"])
def test_a_blown_up_run_stops_at_its_first_bad_step(integrator: str) -> None:
    """A 1e12 N tip force on a 1e6 N axial stiffness (energy-conserving once needed 2.1 million
    steps to report this): every integrator stops within a few steps, naming the stretch."""
    system, _ = overloaded_cantilever(1e12)
    step = 1e-6 if integrator == "rk4" else 1e-3
    result = run_dynamic(
        system, DynamicOptions(integrator=integrator, time_step=step, end_time=1.0)
    )
    assert result.status == "failed"
    assert result.stats.steps + result.stats.rejected_steps < 100
    words = ("stretch |r'| = ", "Newton", "the state diverged")
    assert any(w in result.message for w in words), result.message
    slopes = result.q.reshape(len(result.t), -1, 4)[:, :, 2:]
    assert np.hypot(slopes[..., 0], slopes[..., 1]).max() <= 10.0


def test_radau_is_bounded_in_time_and_says_so() -> None:
    """A 1e9 N m tip moment: Radau once ran 300 s without finishing its first step. Every
    internal step is now counted and checked, and max_wall_time ends the run with a reason."""
    model = Model()
    beam = model.add_beam(Beam("beam", (0.0, 0.0), (1.0, 0.0), 4, 1000.0, 1e9, 1e-3, 1e-8))
    model.add_joint(Joint("clamp", beam.start_point))
    model.add_load(Load("moment", beam.end_point, 1e9))
    options = DynamicOptions(integrator="radau", time_step=1e-3, end_time=1.0, max_wall_time=2.0)
    result = run_dynamic(System(model), options)
    assert result.status == "failed"
    assert "Radau" in result.message or "max_wall_time" in result.message, result.message
    assert 'integrator = "generalized-alpha"' in result.message  # never "try radau" again


@pytest.mark.parametrize("engine", ["python", pytest.param("c", marks=needs_compiler)])
def test_energy_conserving_steps_start_from_the_accepted_state(engine: str) -> None:
    """Berzeri-Shabana pendulum, 4 elements, fixed h = 1e-5 s over 0.05 s: Newton stops after
    one iteration, so the last residual is evaluated before the last increment. Each step must
    take U(q_n) of the state it accepted, not that of the last iterate: the energy then stays
    within 1e-10 of max T (measured 7e-12 and 1.3e-11, Python and C; it drifted
    by 5.8e-10, and by 1.35e-6 over 20 s on 64 elements)."""
    system, _ = cases.berzeri_pendulum(4)
    options = DynamicOptions(
        integrator="energy-conserving",
        time_step=1e-5,
        end_time=0.05,
        adaptive=False,
        every=100,
        engine=engine,
    )
    result = run_dynamic(system, options)
    assert result.ok, result.message
    assert result.stats.newton_iterations < 1.2 * result.stats.steps  # one iteration a step
    total, kinetic = result.energy["total"], result.energy["kinetic"]
    assert np.abs(total - total[0]).max() < 1e-10 * kinetic.max()
