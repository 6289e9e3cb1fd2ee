"""Concentrated moment loads in the C engine: the same run as the Python loop, a cantilever
rolled into the circular arc of curvature M / EI, and the moment's work M theta."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import DynamicOptions, Probe, run_dynamic
from ancf_runtime.solvers.cengine import library
from benchmarks import cases

pytestmark = needs_compiler
COUNTS = ("steps", "rejected_steps", "newton_iterations", "factorizations", "force_evaluations")


@pytest.mark.parametrize(
    ("integrator", "time_step", "end_time"),
    [("generalized-alpha", 2e-3, 0.2), ("energy-conserving", 2e-3, 0.2), ("rk4", 2e-5, 0.03)],
)
def test_the_c_engine_runs_moment_loads_as_the_python_loop(integrator, time_step, end_time):
    """cases.moment_pendulum: a constant, a ramped and a harmonic moment. The same steps,
    Newton iterations and factorizations; states within 1e-12 of max |q| (measured 1.8e-13,
    1.8e-13 and 9.5e-15: round-off of a different order of summation); the same work of the
    moments within 5e-12 of the largest (measured at most 6.8e-13) and the same energy balance
    within 5e-12 of the largest kinetic energy (measured at most 1.0e-12)."""
    system, arm = cases.moment_pendulum()
    assert library.unsupported_reason(system, DynamicOptions(integrator=integrator)) == ""
    options = {"integrator": integrator, "time_step": time_step, "end_time": end_time}
    probes = (Probe("tip", "position", arm.end_point),)
    python = run_dynamic(system, DynamicOptions(engine="python", **options), probes)
    c = run_dynamic(system, DynamicOptions(engine="c", **options), probes)
    assert python.ok and c.ok and c.extra["engine"] == "c"
    assert [getattr(c.stats, k) for k in COUNTS] == [getattr(python.stats, k) for k in COUNTS]
    np.testing.assert_allclose(c.t, python.t, rtol=0, atol=1e-12)
    assert np.abs(c.q - python.q).max() < 1e-12 * np.abs(python.q).max()
    for name, scale in (("external", "external"), ("total", "kinetic")):
        scale = np.abs(python.energy[scale]).max()
        assert scale > 0.05  # the moments do work: the comparison is not of zeros
        assert np.abs(c.energy[name] - python.energy[name]).max() < 5e-12 * scale


def test_an_end_moment_rolls_a_damped_cantilever_into_the_arc_of_curvature_m_over_ei() -> None:
    """cases.rolled_cantilever (scenes/cantilever_rollup.toml as a damped dynamic run): the end
    moment M = (pi/2) EI / L applied at t = 0. After 0.4 s the C engine's beam is the quarter
    circle of radius EI / M: the tip at (EI/M) (sin(ML/EI), 1 - cos(ML/EI)) within 2e-5 m
    (measured 5.3e-6 m, 8 elements), the bending moment at every Gauss point M within 1e-4
    (measured 2.9e-5).
    A constant moment has the potential -M theta, so its work is M theta_tip at every sample
    (within 1e-4 of U, measured 3.0e-5), and a load applied at once dissipates half its work:
    at rest U = W / 2 = M^2 L / (2 EI), which the strain energy and the dissipated work equal
    within 1e-4 (measured 1.0e-5 and 1.2e-5). The balance closes within 2e-4 U (4.5e-5)."""
    scene, system = cases.rolled_cantilever()
    result = run_dynamic(system, replace(scene.dynamic, engine="c"), scene.probes)
    assert result.ok and result.extra["engine"] == "c"
    beam, moment = system.model.beam("beam"), system.model.loads[0].value
    ei, length = beam.youngs_modulus * beam.second_moment, beam.length
    radius = ei / moment
    arc = radius * np.array([math.sin(length / radius), 1.0 - math.cos(length / radius)])
    assert np.abs(result.probes["tip"][-1] - arc).max() < 2e-5
    _, bending_moment = result.fields.along("beam", "M")
    assert np.abs(bending_moment - moment).max() < 1e-4 * moment
    strain_energy = moment**2 * length / (2.0 * ei)
    work, angle = result.energy["external"], result.probes["tip_angle"][:, 0]
    assert np.abs(work - moment * angle).max() < 1e-4 * strain_energy
    elastic = result.energy["axial"][-1] + result.energy["bending"][-1]
    assert abs(elastic - strain_energy) < 1e-4 * strain_energy
    assert abs(result.energy["dissipated"][-1] - strain_energy) < 1e-4 * strain_energy
    assert np.abs(result.energy["total"]).max() < 2e-4 * strain_energy
