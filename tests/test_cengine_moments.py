"""Concentrated moment loads in the C engine: the same run as the Python loop, a cantilever
rolled into the circular arc of curvature M / EI, and the moment's work M theta."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import Beam, DynamicOptions, Joint, Load, Model, Probe, System, run_dynamic
from ancf_runtime.core.damping import Damping
from ancf_runtime.core.profiles import Harmonic, Ramp
from ancf_runtime.solvers.cengine import library
from benchmarks import cases

pytestmark = needs_compiler
COUNTS = ("steps", "rejected_steps", "newton_iterations", "factorizations", "force_evaluations")


def moment_pendulum() -> tuple[System, Beam]:
    """A pinned pendulum under gravity with a constant moment at its tip, a ramped one at 0.3 L
    and a harmonic one at 0.7 L (mean 0.5 N m, amplitude 1 N m at 3 Hz)."""
    model = Model(gravity=(0.0, -9.81))
    arm = model.add_beam(Beam("arm", (0.0, 0.0), (1.0, 0.0), 4, **cases.PAPER_SOFT.params()))
    model.add_joint(Joint("pin", arm.start_point))
    model.add_load(Load("moment", arm.end_point, 2.0))
    model.add_load(Load("moment", arm.at(0.3), -1.5, time=Ramp(0.1)))
    model.add_load(Load("moment", arm.at(0.7), 1.0, time=Harmonic(3.0, 1.0, mean=0.5)))
    return System(model), arm


@pytest.mark.parametrize(
    ("integrator", "time_step", "end_time"),
    [("generalized-alpha", 2e-3, 0.2), ("energy-conserving", 2e-3, 0.2), ("rk4", 2e-5, 0.03)],
)
def test_the_c_engine_runs_moment_loads_as_the_python_loop(integrator, time_step, end_time):
    """Constant, ramped and harmonic moments: the same steps, Newton iterations and
    factorizations, states within 1e-11 of max |q| (measured 1.4e-12, 4.3e-13 and 2.7e-14: the
    round-off of a different order of summation, grown over 750, 680 and 1,500 steps), the same work of the moments (the external energy) and the same energy balance."""
    system, arm = moment_pendulum()
    assert library.unsupported_reason(system, DynamicOptions(integrator=integrator)) == ""
    options = {"integrator": integrator, "time_step": time_step, "end_time": end_time}
    probes = (Probe("tip", "position", arm.end_point),)
    python = run_dynamic(system, DynamicOptions(engine="python", **options), probes)
    c = run_dynamic(system, DynamicOptions(engine="c", **options), probes)
    assert python.ok and c.ok and c.extra["engine"] == "c"
    assert [getattr(c.stats, k) for k in COUNTS] == [getattr(python.stats, k) for k in COUNTS]
    np.testing.assert_allclose(c.t, python.t, rtol=0, atol=1e-12)
    assert np.abs(c.q - python.q).max() < 1e-11 * np.abs(python.q).max()
    for name, scale in (("external", "external"), ("total", "kinetic")):
        scale = np.abs(python.energy[scale]).max()
        assert scale > 1e-3  # the moments do work: the comparison is not of zeros
        assert np.abs(c.energy[name] - python.energy[name]).max() < 1e-11 * scale


def test_a_tip_moment_rolls_a_damped_cantilever_into_the_arc_of_curvature_m_over_ei() -> None:
    """A constant tip moment M = (pi/2) EI / L, applied at t = 0 to a cantilever with
    Kelvin-Voigt bending damping (1 ms) and mass damping near critical for the first mode
    (25 1/s): after 1.5 s the C engine's beam is the quarter circle of radius EI / M, tip at
    (EI/M) (sin(ML/EI), 1 - cos(ML/EI)) within 1e-5 m (measured 6.2e-6 m, 8 elements).
    A constant moment has the potential -M theta, so its work is M theta_tip at every sample
    (within 1e-5 of the largest, measured 5.2e-6), and a load applied at once dissipates half of
    its work: at rest U = W / 2 = M^2 L / (2 EI), which the dissipated work equals within 1e-4
    (measured 5e-7). The energy balance closes within 1e-4 of U (measured 1.5e-5)."""
    length, material = 1.0, cases.PAPER
    ei = material.youngs_modulus * material.second_moment
    moment = 0.5 * math.pi * ei / length
    model = Model(mass_damping=25.0)
    beam = model.add_beam(
        Beam("beam", (0.0, 0.0), (length, 0.0), 8, **material.params(), damping=Damping(0.0, 1e-3))
    )
    model.add_joint(Joint("clamp", beam.start_point))
    model.add_load(Load("moment", beam.end_point, moment))
    probes = (
        Probe("tip", "position", beam.end_point),
        Probe("angle", "slope_angle", beam.end_point),
    )
    options = DynamicOptions(
        engine="c", integrator="energy-conserving", time_step=1e-3, end_time=1.5
    )
    result = run_dynamic(System(model), options, probes)
    assert result.ok and result.extra["engine"] == "c"
    radius = ei / moment
    arc = radius * np.array([math.sin(length / radius), 1.0 - math.cos(length / radius)])
    assert np.abs(result.probes["tip"][-1] - arc).max() < 1e-5
    work, angle = result.energy["external"], result.probes["angle"][:, 0]
    assert np.abs(work - moment * angle).max() < 1e-5 * np.abs(work).max()
    strain_energy = moment**2 * length / (2.0 * ei)
    assert abs(result.energy["dissipated"][-1] - strain_energy) < 1e-4 * strain_energy
    elastic = result.energy["axial"][-1] + result.energy["bending"][-1]
    assert abs(elastic - strain_energy) < 1e-4 * strain_energy
    assert np.abs(result.energy["total"]).max() < 1e-4 * strain_energy
