"""Motors and servos on slope angles: torques against rigid-body dynamics, servos holding and
moving, their probes and the energy they put in."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import SLENDER, SLENDER_LENGTH

from ancf_runtime import DynamicOptions, Joint, Model, Point, Probe, System, run_dynamic, run_static
from ancf_runtime.core.bodies import Body
from ancf_runtime.core.motors import Motor
from ancf_runtime.core.profiles import Ramp, RestToRest
from ancf_runtime.solvers.cengine import library

L = SLENDER_LENGTH
STIFF = SLENDER.stiffer(1e3)
BEAM_MASS = STIFF.density * STIFF.area * L


def arm(*motors: Motor, gravity: float = 0.0, tip_mass: float = 0.0) -> System:
    model = Model(gravity=(0.0, -gravity))
    beam = model.add_beam(STIFF.beam("arm", (0.0, 0.0), (L, 0.0), 2))
    model.add_joint(Joint("pin", beam.start_point))
    if tip_mass:
        model.add_body(Body("tip", beam.end_point, tip_mass))
    for motor in motors:
        model.add_motor(motor)
    return System(model)


def test_a_constant_torque_spins_a_stiff_arm_as_a_rigid_body() -> None:
    """theta = tau t^2 / (2 J), J = m L^2 / 3 + M L^2 (to 1e-3 of the final angle: the slope at
    the hub also rings with the stiff arm's bending); the torque probe is the profile, and
    the motor's work is the kinetic energy."""
    torque, tip = 0.02, 0.05
    system = arm(Motor("hub", Point("arm", 0.0), torque=torque), tip_mass=tip)
    probes = (
        Probe("angle", "motor_angle", None, motor="hub"),
        Probe("torque", "motor_torque", None, motor="hub"),
    )
    result = run_dynamic(system, DynamicOptions(time_step=2e-3, end_time=0.4), probes)
    assert result.ok
    inertia = BEAM_MASS * L**2 / 3 + tip * L**2
    expected = torque * result.t**2 / (2 * inertia)
    np.testing.assert_allclose(result.probes["angle"][:, 0], expected, atol=1e-3 * expected[-1])
    np.testing.assert_allclose(result.probes["torque"][:, 0], torque)
    energy = {k: v[-1] for k, v in result.energy.items()}
    stored = energy["kinetic"] + energy["axial"] + energy["bending"]
    assert energy["external"] == pytest.approx(stored, rel=1e-4)  # the motor's work


def test_a_torque_between_two_arms_turns_them_apart() -> None:
    """Two stiff links joined by a revolute on a pin, no gravity: the internal torque keeps the
    total angular momentum zero, so they turn opposite ways; their relative angle grows."""
    model = Model()
    upper = model.add_beam(STIFF.beam("upper", (0.0, 0.0), (L, 0.0), 2))
    fore = model.add_beam(STIFF.beam("fore", (L, 0.0), (2 * L, 0.0), 2))
    model.add_joint(Joint("pin", upper.start_point))
    model.add_joint(Joint("revolute", upper.end_point, fore.start_point))
    model.add_motor(Motor("elbow", fore.start_point, upper.end_point, torque=Ramp(0.1, 0.01)))
    probes = (
        Probe("relative", "motor_angle", None, motor="elbow"),
        Probe("upper", "slope_angle", upper.start_point),
    )
    result = run_dynamic(System(model), DynamicOptions(time_step=2e-3, end_time=0.3), probes)
    assert result.ok
    assert result.probes["relative"][-1, 0] > 0.01 and result.probes["upper"][-1, 0] < 0


def test_a_servo_holds_its_angle_against_gravity_statically() -> None:
    """A ground servo to 0.3 rad with k = 50 N m/rad holds a stiff arm of weight W: the error
    is W L/2 cos(theta) / k, the torque W L/2 cos(theta) (a fixed point, solved here)."""
    stiffness, g = 50.0, 9.81
    system = arm(Motor("hub", Point("arm", 0.0), angle=0.3, stiffness=stiffness), gravity=g)
    probes = (
        Probe("angle", "motor_angle", None, motor="hub"),
        Probe("torque", "motor_torque", None, motor="hub"),
    )
    result = run_static(system, load_steps=4, probes=probes)
    assert result.ok
    weight = BEAM_MASS * g
    theta = 0.3
    for _ in range(50):
        theta = 0.3 - weight * L / 2 * math.cos(theta) / stiffness
    assert result.probes["angle"][-1, 0] == pytest.approx(theta, abs=1e-6)


def test_servos_track_rest_to_rest_moves_and_the_energy_balance_closes() -> None:
    """A stiff two-link arm with a ground and an elbow servo: both follow their moves to within
    1 % of the move at its end; T + U + U_g - W + W_d stays at zero (W: the servos' work)."""
    model = Model(gravity=(0.0, -9.81))
    upper = model.add_beam(STIFF.beam("upper", (0.0, 0.0), (L, 0.0), 2))
    fore = model.add_beam(STIFF.beam("fore", (L, 0.0), (2 * L, 0.0), 2))
    model.add_joint(Joint("pin", upper.start_point))
    model.add_joint(Joint("revolute", upper.end_point, fore.start_point))
    model.add_motor(
        Motor(
            "shoulder", upper.start_point, angle=RestToRest(0.8, 0.5), stiffness=400.0, damping=8.0
        )
    )
    model.add_motor(
        Motor(
            "elbow",
            fore.start_point,
            upper.end_point,
            angle=RestToRest(-0.6, 0.5),
            stiffness=100.0,
            damping=2.0,
        )
    )
    probes = (
        Probe("shoulder", "motor_angle", None, motor="shoulder"),
        Probe("elbow", "motor_angle", None, motor="elbow"),
        Probe("torque", "motor_torque", None, motor="elbow"),
    )
    system = System(model)
    assert library.plan(system, DynamicOptions())[1] == ""  # the C engine runs it
    result = run_dynamic(system, DynamicOptions(time_step=5e-3, end_time=0.8), probes)
    assert result.ok
    assert result.probes["shoulder"][-1, 0] == pytest.approx(0.8, abs=0.008)
    assert result.probes["elbow"][-1, 0] == pytest.approx(-0.6, abs=0.006)
    energy = result.energy
    scale = np.abs(energy["external"]).max()
    assert np.abs(energy["total"] - energy["total"][0]).max() < 1e-3 * scale
    assert np.all(np.isfinite(result.probes["torque"]))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, "give a torque profile or an angle profile"),
        ({"torque": 1.0, "angle": 0.1}, "give a torque profile or an angle profile"),
        ({"angle": 0.1}, "a servo needs a stiffness > 0"),
        ({"torque": 1.0, "stiffness": 2.0}, "stiffness and damping belong to a servo"),
        ({"angle": 0.1, "stiffness": 1.0, "damping": -1.0}, "damping must be a finite number >= 0"),
    ],
)
def test_bad_motors(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        Motor("m", Point("arm", 0.0), **kwargs)
