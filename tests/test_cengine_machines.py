"""The C engine against the Python loop on models with machines: damping, bodies, follower and
distributed loads with time profiles; and the reasons for what runs in Python."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import Beam, DynamicOptions, Joint, Load, Model, Probe, System, run_dynamic
from ancf_runtime.core.bodies import Body
from ancf_runtime.core.damping import Damping
from ancf_runtime.core.motors import Motor
from ancf_runtime.core.profiles import Harmonic, RestToRest, SpinUp, Table
from ancf_runtime.solvers.cengine import library
from benchmarks import cases

pytestmark = needs_compiler
COUNTS = ("steps", "rejected_steps", "newton_iterations", "factorizations", "force_evaluations")


def machine_model(rigid: bool = True) -> tuple[System, Beam]:
    """A pendulum with every machine the C engine holds."""
    model = Model(gravity=(0.0, -9.81), mass_damping=0.5)
    material = cases.PAPER.stiffer(0.1)
    arm = model.add_beam(
        Beam("arm", (0.0, 0.0), (1.0, 0.0), 6, **material.params(), damping=Damping(1e-4, 2e-3))
    )
    model.add_joint(Joint("pin", arm.start_point))
    model.add_load(Load("follower", arm.at(0.5), (0.3, -2.0), time=Harmonic(2.0, mean=0.5)))
    model.add_load(
        Load(
            "distributed",
            None,
            (0.0, -1.0),
            beam="arm",
            frame="local",
            time=Table(((0, 0), (0.3, 1))),
        )
    )
    model.add_load(Load("distributed", None, (0.5, 0.0), beam="arm", time=RestToRest(1.0, 0.4)))
    model.add_load(Load("force", arm.end_point, (0.0, 3.0), time=SpinUp(1.0, 0.3)))
    model.add_body(Body("mid", arm.at(0.5), 0.1))
    if rigid:
        model.add_body(Body("tip", arm.end_point, 0.2, 1e-3, (0.05, 0.02)))
    return System(model), arm


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
@pytest.mark.parametrize("rigid", [False, True], ids=["point-masses", "rigid-body"])
def test_the_c_engine_runs_the_machines_as_the_python_loop(integrator, rigid) -> None:
    """0.3 s: the same steps, iterations and factorizations; states within 2e-12 of max |q|
    (measured 1.9e-13 to 3.2e-13); the same external and dissipated work within 1e-11 of the
    largest external work (measured at most 1.3e-12) and the same energy balance within 1e-11
    of the largest kinetic energy (measured at most 1.6e-12; against the external work, 55x
    smaller, it was 4.8e-11 and needed the old 1e-9)."""
    system, arm = machine_model(rigid)
    options = {"integrator": integrator, "time_step": 2e-3, "end_time": 0.3}
    probes = (Probe("tip", "position", arm.end_point),)
    python = run_dynamic(system, DynamicOptions(engine="python", **options), probes)
    c = run_dynamic(system, DynamicOptions(engine="c", **options), probes)
    assert python.ok and c.ok and c.extra["engine"] == "c"
    assert [getattr(c.stats, k) for k in COUNTS] == [getattr(python.stats, k) for k in COUNTS]
    assert np.abs(c.q - python.q).max() < 2e-12 * np.abs(python.q).max()
    for name, scale in (("external", "external"), ("dissipated", "external"), ("total", "kinetic")):
        scale = np.abs(python.energy[scale]).max()
        assert np.abs(c.energy[name] - python.energy[name]).max() < 1e-11 * scale
    assert python.energy["dissipated"][-1] > 0


def test_rk4_with_damping_and_loads_matches() -> None:
    """Without bodies RK4 runs in C too (its stability estimate is the beams')."""
    model = Model(gravity=(0.0, -9.81))
    arm = model.add_beam(
        Beam("arm", (0.0, 0.0), (1.0, 0.0), 3, **cases.BERZERI.params(), damping=Damping(0.0, 1e-3))
    )
    model.add_joint(Joint("pin", arm.start_point))
    model.add_load(Load("follower", arm.end_point, (0.0, -1.0)))
    system = System(model)
    options = {"integrator": "rk4", "time_step": 1e-4, "end_time": 0.02}
    python = run_dynamic(system, DynamicOptions(engine="python", **options))
    c = run_dynamic(system, DynamicOptions(engine="c", **options))
    assert c.extra["engine"] == "c" and c.stats.steps == python.stats.steps == 200
    assert np.abs(c.q - python.q).max() < 1e-14 * np.abs(python.q).max()  # measured 4.5e-17


def motor_model() -> tuple[System, Beam]:
    """Three links under gravity: a ground servo on a rest-to-rest move, a servo between the
    first and the third link (elements apart, so the band widens) on a harmonic, a torque
    motor between the second and third on a table, and one on the ground on a ramp; and two
    moment loads (a table and a harmonic), whose records the C engine keeps with the torque
    motors' moments."""
    model = Model(gravity=(0.0, -9.81))
    material = cases.PAPER.stiffer(0.1)
    links = [
        model.add_beam(Beam(name, (x, 0.0), (x + 0.5, 0.0), 2, **material.params()))
        for name, x in (("a", 0.0), ("b", 0.5), ("c", 1.0))
    ]
    a, b, c = links
    model.add_joint(Joint("pin", a.start_point))
    model.add_joint(Joint("revolute", a.end_point, b.start_point))
    model.add_joint(Joint("revolute", b.end_point, c.start_point))
    model.add_motor(
        Motor("shoulder", a.start_point, angle=RestToRest(0.5, 0.2), stiffness=300.0, damping=5.0)
    )
    model.add_motor(
        Motor(
            "span",
            c.at(0.25),
            a.at(0.25),
            angle=Harmonic(3.0, 0.2),
            stiffness=40.0,
            damping=0.5,
        )
    )
    model.add_motor(Motor("elbow", c.start_point, b.end_point, torque=Table(((0, 0), (0.1, 2.0)))))
    model.add_motor(Motor("hub", b.at(0.25), torque=SpinUp(5.0, 0.1)))
    model.add_load(Load("moment", c.at(0.2), 0.7, time=Table(((0, 0), (0.1, 1.0)))))
    model.add_load(Load("moment", c.end_point, -0.3, time=Harmonic(5.0)))
    return System(model), c


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_the_c_engine_runs_motors_and_servos_as_the_python_loop(integrator) -> None:
    """0.25 s with servos on the ground and between links, torque motors on the ground and
    between links (every profile's value and rate in C): the same steps and iterations,
    states within 2e-12 of max |q| (measured 6.0e-13 and 1.8e-13), the same external and
    dissipated work within 1e-11 of the largest external work (measured at most 5.8e-13) and
    the same energy balance within 1e-11 of the largest kinetic energy (measured 1.5e-12)."""
    system, c_link = motor_model()
    assert library.plan(system, DynamicOptions(integrator=integrator))[1] == ""
    options = {"integrator": integrator, "time_step": 2e-3, "end_time": 0.25}
    probes = (Probe("tip", "position", c_link.end_point),)
    python = run_dynamic(system, DynamicOptions(engine="python", **options), probes)
    c = run_dynamic(system, DynamicOptions(engine="c", **options), probes)
    assert python.ok and c.ok and c.extra["engine"] == "c"
    assert [getattr(c.stats, k) for k in COUNTS] == [getattr(python.stats, k) for k in COUNTS]
    assert np.abs(c.q - python.q).max() < 2e-12 * np.abs(python.q).max()
    for name, scale in (("external", "external"), ("dissipated", "external"), ("total", "kinetic")):
        scale = np.abs(python.energy[scale]).max()
        assert np.abs(c.energy[name] - python.energy[name]).max() < 1e-11 * scale
        assert scale > 0.1
    assert python.energy["dissipated"][-1] > 0


def test_what_runs_in_the_python_loop_says_why() -> None:
    system, _ = machine_model()
    rk4 = DynamicOptions(integrator="rk4")
    assert library.plan(system, rk4)[1] == (
        "rk4 with bodies runs in the Python loop (its stability estimate includes them)"
    )
    model = Model()
    beam = model.add_beam(cases.PAPER.beam("arm", (0.0, 0.0), (1.0, 0.0), 2))
    model.add_joint(Joint("pin", beam.start_point))
    model.add_motor(Motor("hub", beam.start_point, torque=lambda t: t))
    assert library.plan(System(model), DynamicOptions())[1] == (
        "a time profile is a Python callable, which the C engine cannot call"
    )
