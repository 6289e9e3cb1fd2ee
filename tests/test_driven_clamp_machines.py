"""Machines on the element of a driven clamp's node in the C engine (stepper_machines.h).

The C engine turns the node for its damping, mass-proportional damping, loads, bodies and
motors as the Python loop does (forces with T^T, Jacobians T^T B T, velocities T v_t + T' q_t,
accelerations with 2 T' v_t + T'' q_t; works in full coordinates). Each case sits on a
one-element beam, with its points inside the element (at s = 0.6 L), where they couple with
the turning root slope (at the tip they would not: the Hermite shape functions of the root's
slope vanish there).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import DynamicOptions, Probe, System, run_dynamic
from ancf_runtime.solvers.cengine import library
from benchmarks.cases import driven_machines, spinning_beam

INTEGRATORS = ["generalized-alpha", "energy-conserving", "rk4"]


def _both(system: System, integrator: str):
    """(C, Python) runs: 0.3 s at h = 1 ms (RK4: 0.02 s at 10 us, inside its axial limit)."""
    h, end = (1e-5, 0.02) if integrator == "rk4" else (1e-3, 0.3)
    options = {"integrator": integrator, "time_step": h, "end_time": end, "adaptive": False}
    assert library.unsupported_reason(system, DynamicOptions(**options)) == ""
    c = run_dynamic(system, DynamicOptions(engine="c", **options))
    python = run_dynamic(system, DynamicOptions(engine="python", **options))
    assert c.ok and python.ok and c.extra["engine"] == "c"
    return c, python


def _assert_same(c, python, energies: tuple[str, ...]) -> None:
    """q to 3e-12 of |q|, q' to 1e-9 of |q'|, the same Newton iterations, and the works (J)
    to 1e-12 of the largest kinetic energy. The runs part by round-off alone: 1e-20 after a
    step, growing to the values measured below over the 300 steps."""
    assert np.abs(c.q - python.q).max() < 3e-12 * np.abs(python.q).max()
    assert np.abs(c.qd - python.qd).max() < 1e-9 * np.abs(python.qd).max()
    assert c.stats.newton_iterations == python.stats.newton_iterations
    scale = np.abs(python.energy["kinetic"]).max()
    for name in energies:
        assert np.abs(python.energy[name]).max() > 1e-6 * scale, name  # the work is there
        assert np.abs(c.energy[name] - python.energy[name]).max() < 1e-12 * scale, name


@needs_compiler
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_a_damped_beam_spun_up_by_its_clamp_runs_in_c_as_in_the_python_loop(integrator: str):
    """Kelvin-Voigt (axial and bending) and mass-proportional damping on the driven element:
    measured 0 (generalized-alpha, the same arithmetic), 1.1e-13 (energy-conserving) and
    1.7e-18 (RK4) of |q| apart, the dissipated work to 6e-14 of max T."""
    c, python = _both(driven_machines(damped=True, mass_damping=0.5), integrator)
    _assert_same(c, python, ("dissipated",))


@needs_compiler
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_loads_on_the_driven_element_run_in_c_as_in_the_python_loop(integrator: str):
    """A point force, a follower force, a moment and a global and a local distributed load on
    the driven element: measured 2.3e-12 (generalized-alpha), 4.1e-13 (energy-conserving) and
    3.5e-18 (RK4) of |q| apart, their work to 2.3e-13 of max T."""
    c, python = _both(driven_machines(loads=True), integrator)
    _assert_same(c, python, ("external",))


@needs_compiler
@pytest.mark.parametrize("integrator", INTEGRATORS[:2])
def test_a_body_and_motors_on_the_driven_element_run_in_c_as_in_the_python_loop(integrator: str):
    """A rigid body (offset, rotary inertia), a torque motor from the root and a damped servo
    to the ground on the driven element, with every machine above there too: measured 2.5e-14
    (generalized-alpha) and 5.4e-14 (energy-conserving) of |q| apart, the works to 6e-13 of
    max T."""
    system = driven_machines(damped=True, mass_damping=0.5, loads=True, bodies=True, motors=True)
    c, python = _both(system, integrator)
    _assert_same(c, python, ("external", "dissipated"))


@needs_compiler
def test_every_machine_on_a_rigid_driven_clamp_runs_in_c_as_in_the_python_loop() -> None:
    """stretch = false (the pair fixed in the drive's frame, no free slope row): the same
    machines, energy-conserving, measured 2e-14 of |q| apart."""
    system = driven_machines(
        damped=True, mass_damping=0.5, loads=True, bodies=True, motors=True, stretch=False
    )
    c, python = _both(system, "energy-conserving")
    _assert_same(c, python, ("external", "dissipated"))


@needs_compiler
def test_motors_on_the_driven_element_run_in_c_with_rk4() -> None:
    """RK4 with the motors (measured 6.9e-18 of |q| apart); bodies stay with the Python loop's
    RK4 (machines.unsupported: its stability estimate includes them)."""
    c, python = _both(driven_machines(motors=True), "rk4")
    _assert_same(c, python, ("external", "dissipated"))
    bodies = driven_machines(bodies=True)
    options = DynamicOptions(integrator="rk4", time_step=1e-5, end_time=0.02, adaptive=False)
    assert "rk4 with bodies" in library.unsupported_reason(bodies, options)


@needs_compiler
def test_a_damped_spinning_beam_with_a_block_settles_to_the_centripetal_pull_in_c() -> None:
    """A 1 m beam (rho A = 1 kg/m, EA = 1e4 N) spun at omega = 10 rad/s with a 1 kg block at
    s = 0.3 m, on the driven element of a 2-element beam, Kelvin-Voigt damped (tau = 0.01 s),
    in the C engine: the ground pulls the root with rho A omega^2 L^2 / 2 + m omega^2 r
    = 50 + 30 N (measured 0.9 % over: the radii stretch by 0.5 .. 0.8 %), and the root's
    |r'| - 1 at N / EA (measured 5.5 % over: the jump of N at the block, inside an element, is
    beyond the cubic element)."""
    omega, mass, radius, ea = 10.0, 1.0, 0.3, 1e4
    system = spinning_beam(omega, 2, block=(mass, radius))
    beam = system.model.beams[0]
    options = DynamicOptions(
        time_step=1e-3, end_time=1.0, spectral_radius=0.5, adaptive=False, engine="c"
    )
    probes = (Probe("N", "normal_force", beam.start_point),)
    result = run_dynamic(system, options, probes)
    assert result.ok and result.extra["engine"] == "c", result.message
    late = result.t > 0.8
    theta = omega * result.t[late]
    outward = np.c_[np.cos(theta), np.sin(theta)]
    pull = -np.einsum("si,si->s", result.reactions["joint0"][late, :2], outward)
    expected = omega**2 / 2 + mass * omega**2 * radius
    np.testing.assert_allclose(pull, expected, rtol=2e-2)
    stretch = np.hypot(result.q[late, 2], result.q[late, 3]) - 1.0
    np.testing.assert_allclose(stretch, expected / ea, rtol=1e-1)
