"""Driven clamps as rotated nodes (core/frames.py): the root stretches unless stretch = false.

Checked against finite differences (the iteration matrices), a plain clamp (a constant angle),
the centripetal force of a spinning beam (rho A omega^2 L^2 / 2 at the root) and the closed form
of its root stretch 1 + N / EA.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import Beam, DynamicOptions, Joint, Model, Probe, Rotation, System, run_dynamic
from ancf_runtime.core.damping import Damping
from ancf_runtime.core.errors import ModelError
from ancf_runtime.core.model import Point
from ancf_runtime.core.profiles import Constant, Harmonic, RestToRest
from ancf_runtime.core.results import SolverStats
from ancf_runtime.solvers.cengine import library
from ancf_runtime.solvers.dynamics.machines import ancf_problem
from benchmarks import cases
from benchmarks.cases import PAPER


def driven(stretch: bool, rotation: Rotation, elements: int = 4, length: float = 1.0) -> System:
    system, _ = cases.clamped_beam(PAPER, length, elements, rotation=rotation)
    model = system.model
    model.joints[0] = replace(model.joints[0], stretch=stretch)
    return System(model)


def _state(system: System, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q0, _ = system.initial_state()
    n = system.n
    return q0 + 1e-2 * rng.standard_normal(n), rng.standard_normal(n), rng.standard_normal(n)


@pytest.mark.parametrize("stretch", [True, False])
def test_iteration_matrix_with_a_turning_node_matches_finite_differences(stretch: bool) -> None:
    """dr/da, dr/dv and dr/dq of M(t) a + f(q, t) + the frames' inertia, at t = 0.5 s in a
    spin-up (theta', theta'' both nonzero), against central differences (a unit step in a and
    v, in which r is linear, so that the large elastic forces do not drown the difference)."""
    system = driven(stretch, Rotation("spin-up", 3.0, 1.0))
    problem = ancf_problem(system)
    stats = SolverStats()
    q, v, a = _state(system, 1)
    t = 0.5
    for which, coefficients in enumerate(((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0))):
        eps = 1e-6 if which == 0 else 1.0
        _, storage = problem.residual(q, v, a, t, coefficients, stats)
        matrix = problem.layout.to_sparse(storage).toarray()
        numeric = np.empty_like(matrix)
        for k in range(system.n):
            step = np.zeros(system.n)
            step[k] = eps
            args = [[q, v, a][i] + (step if i == which else 0.0) for i in range(3)]
            back = [[q, v, a][i] - (step if i == which else 0.0) for i in range(3)]
            plus, _ = problem.residual(*args, t, None, stats)
            minus, _ = problem.residual(*back, t, None, stats)
            numeric[:, k] = (plus - minus) / (2 * eps)
        scale = np.abs(numeric).max()
        assert np.abs(matrix - numeric).max() <= 1e-6 * scale, coefficients


@pytest.mark.parametrize("stretch", [True, False])
def test_energy_conserving_step_matrix_matches_finite_differences(stretch: bool) -> None:
    """The midpoint step's matrix with the frames at t0, t_m and t1 (exact, so Newton stays
    quadratic), against central differences in q1."""
    system = driven(stretch, Rotation("spin-up", 3.0, 1.0))
    problem = ancf_problem(system)
    stats = SolverStats()
    q0, v0, _ = _state(system, 2)
    q1 = q0 + 1e-3 * np.random.default_rng(3).standard_normal(system.n)
    t, h, eps = 0.4, 1e-2, 1e-7
    problem.start_energy(q0, t)
    _, storage = problem.energy_residual(q0, v0, q1, t, h, True, stats)
    matrix = problem.layout.to_sparse(storage).toarray()
    numeric = np.empty_like(matrix)
    for k in range(system.n):
        step = np.zeros(system.n)
        step[k] = eps
        plus, _ = problem.energy_residual(q0, v0, q1 + step, t, h, False, stats)
        minus, _ = problem.energy_residual(q0, v0, q1 - step, t, h, False, stats)
        numeric[:, k] = (plus - minus) / (2 * eps)
    assert np.abs(matrix - numeric).max() < 1e-6 * np.abs(numeric).max()


def test_a_driven_clamp_between_nodes_is_refused_naming_the_joint() -> None:
    system, beam = cases.clamped_beam(PAPER, 1.0, 4)
    model = system.model
    model.joints[0] = Joint("clamp", Point(beam.name, 0.1), rotation=Rotation("constant", 0.0))
    with pytest.raises(ModelError, match=r"joint 0 \(clamp at .*\): a driven clamp must sit at a"):
        System(model)


def test_stretch_false_needs_a_driven_clamp() -> None:
    _, beam = cases.clamped_beam(PAPER, 1.0, 4)
    with pytest.raises(ValueError, match="stretch = false is for a driven clamp"):
        Joint("clamp", beam.start_point, stretch=False)


def _run(system: System, integrator: str, end: float = 0.2, h: float = 1e-3, rho: float = 0.9):
    options = DynamicOptions(
        integrator=integrator,
        time_step=h,
        end_time=end,
        adaptive=False,
        engine="python",
        spectral_radius=rho,
    )
    beam = system.model.beams[0]
    probes = (
        Probe("tip", "position", beam.end_point),
        Probe("root", "normal_force", beam.start_point),
    )
    return run_dynamic(system, options, probes)


def _gravity_cantilever(rotation: Rotation | None, stretch: bool = True) -> System:
    system, beam = cases.clamped_beam(PAPER, 1.0, 4, gravity=(0.0, -9.81))
    model = system.model
    if rotation is not None:
        model.joints[0] = Joint("clamp", beam.start_point, rotation=rotation, stretch=stretch)
    return System(model)


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_a_constant_angle_is_a_plain_clamp(integrator: str) -> None:
    """theta = 0 for ever: the stretching form is the plain clamp (T = I, the same row; bit
    for bit with generalized-alpha); theta = 2 pi (R = I to round-off) agrees to 1e-12. The rigid form holds the root's
    slope at (1, 0) exactly and differs from the plain clamp only by the root's axial strain
    under the swinging beam's load (N / EA ~ 1e-7 here)."""
    plain = _run(_gravity_cantilever(None), integrator)
    same = _run(_gravity_cantilever(Constant(0.0)), integrator)
    turned = _run(_gravity_cantilever(Constant(2 * np.pi)), integrator)
    rigid = _run(_gravity_cantilever(Constant(0.0), stretch=False), integrator)
    for result in (plain, same, turned, rigid):
        assert result.ok, result.message
    assert np.abs(plain.probes["tip"]).max() > 0.9  # it does swing down
    if integrator == "generalized-alpha":  # the same arithmetic
        np.testing.assert_array_equal(same.q, plain.q)
    else:  # the midpoint step of turning frames, its terms summed in another order
        np.testing.assert_allclose(same.q, plain.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(turned.q, plain.q, rtol=0, atol=1e-12)
    # reactions come from the balance of elastic forces of EA = 5e8 N: a 1e-15 m change of q
    # moves them by 1e-7 N (measured 1.0e-7 N of Fx, whose largest value is 5.6 N)
    reaction = plain.reactions["joint0"]
    scale = np.abs(reaction).max(axis=0)
    for result in (same, turned):
        assert np.all(np.abs(result.reactions["joint0"] - reaction) < 1e-6 * scale)
    root = rigid.q[:, 2:4]
    np.testing.assert_array_equal(root, np.tile([1.0, 0.0], (len(rigid.t), 1)))
    plain_root = np.hypot(plain.q[:, 2], plain.q[:, 3]) - 1.0
    assert 1e-6 < np.abs(plain_root).max() < 1e-4  # the plain clamp's root does stretch
    # measured with generalized-alpha: root strain 6.9e-5, tips 2.7e-4 m apart after 0.2 s
    assert np.abs(rigid.probes["tip"] - plain.probes["tip"]).max() < 1e-3


SPIN = dict(density=1000.0, youngs_modulus=1e7, area=1e-3, second_moment=1e-7)  # rho A = 1 kg/m


def _spinning(stretch: bool, omega: float) -> System:
    """A 1 m beam (EA = 1e4 N, EI = 1 N m^2) driven at theta = omega t, started in the rigid
    rotation at omega, without gravity. Axial Kelvin-Voigt damping (tau = 0.01 s, a damping
    ratio of 0.8 on the 25 Hz axial mode) lets the axial vibration that the start from the
    unstretched rigid rotation sets off die out; it does no work in the steady spin."""
    beam = Beam("beam", (0.0, 0.0), (1.0, 0.0), 4, **SPIN, damping=Damping(axial=0.01))
    joint = Joint("clamp", beam.start_point, rotation=Rotation("constant", omega), stretch=stretch)
    return System(Model(beams=[beam], joints=[joint], initial_angular_velocity=omega))


@pytest.mark.parametrize("stretch", [True, False])
def test_a_spinning_beam_pulls_its_root_with_the_centripetal_force(stretch: bool) -> None:
    """At omega = 10 rad/s the root carries N = rho A omega^2 L^2 / 2 = 50 N (the centripetal
    force of the beam's mass at L/2); the stretching root settles at |r'| = 1 + N / EA
    = 1.005, the rigid form holds |r'| = 1."""
    omega, rho_a, ea = 10.0, 1.0, 1e4
    centripetal = rho_a * omega**2 / 2
    result = _run(_spinning(stretch, omega), "generalized-alpha", end=1.0, h=1e-3, rho=0.5)
    assert result.ok, result.message
    late = result.t > 0.8
    reaction = result.reactions["joint0"][late, :2]
    theta = omega * result.t[late]
    outward = np.c_[np.cos(theta), np.sin(theta)]
    pull = -np.einsum("si,si->s", reaction, outward)  # the ground pulls the root inwards
    np.testing.assert_allclose(pull, centripetal, rtol=2e-2)
    stretch_root = np.hypot(result.q[late, 2], result.q[late, 3])
    if stretch:
        np.testing.assert_allclose(stretch_root - 1.0, centripetal / ea, rtol=5e-2)
        np.testing.assert_allclose(result.probes["root"][late, 0], centripetal, rtol=5e-2)
    else:
        np.testing.assert_allclose(stretch_root, 1.0, rtol=0, atol=1e-14)


@needs_compiler
@pytest.mark.parametrize("stretch", [True, False])
@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving", "rk4"])
def test_the_c_engine_turns_driven_nodes_as_the_python_loop(stretch: bool, integrator: str):
    """A spin-up under gravity (theta', theta'' and the gravity on the turning pair all
    nonzero): the C stepper equals the Python loop to 1e-12 (measured 2e-14 .. 7e-13 of
    |q| ~ 1 over 500 steps, with the same Newton iterations)."""
    system = driven(stretch, Rotation("spin-up", 3.0, 0.5))
    model = system.model
    model.gravity = (0.0, -9.81)
    system = System(model)
    h, end = (1e-5, 0.02) if integrator == "rk4" else (1e-3, 0.5)
    options = {"integrator": integrator, "time_step": h, "end_time": end, "adaptive": False}
    assert library.unsupported_reason(system, DynamicOptions(**options)) == ""
    c = run_dynamic(system, DynamicOptions(engine="c", **options))
    python = run_dynamic(system, DynamicOptions(engine="python", **options))
    assert c.ok and python.ok and c.extra["engine"] == "c"
    assert np.abs(c.q - python.q).max() < 1e-12 * np.abs(python.q).max()
    # rates carry more round-off: the energy-conserving v1 = 2 (q1 - q0)/h - v0 multiplies
    # q's by 2/h = 2000, RK4's accelerations hold that of the axial forces (EA = 5e8 N);
    # measured 3e-10 and 1e-9 of max |q'|
    assert np.abs(c.qd - python.qd).max() < 1e-8 * np.abs(python.qd).max()
    assert c.stats.newton_iterations == python.stats.newton_iterations
    root = np.hypot(c.q[:, 2], c.q[:, 3])
    assert (np.ptp(root) > 1e-9) if stretch else np.allclose(root, 1.0, rtol=0, atol=1e-15)


@needs_compiler
def test_the_flexible_slider_crank_runs_in_c_as_in_the_python_loop() -> None:
    """scenes/flexible_slider_crank.toml to 0.1 s (the spin-up to 100 rad/s, past the first
    dead centre) in the C engine equals the Python loop (measured 7e-14 m over 0.3 s)."""
    scene, system = cases.scene_system("flexible_slider_crank", "solver.end_time=0.1")
    c = run_dynamic(system, replace(scene.dynamic, engine="c"), scene.probes)
    python = run_dynamic(system, replace(scene.dynamic, engine="python"), scene.probes)
    assert c.ok and python.ok and c.extra["engine"] == "c"
    assert np.abs(c.q - python.q).max() < 1e-12
    reaction = python.reactions["joint0"]
    assert np.abs(c.reactions["joint0"] - reaction).max() < 1e-8 * np.abs(reaction).max()
    assert np.abs(python.probes["rod_midspan"][:, 1]).max() > 1e-5  # the rod does bend


@needs_compiler
@pytest.mark.parametrize(
    "rotation",
    [
        Rotation("constant", 2.0),  # the rate form theta = w t, in C a spin-up of duration 0
        Harmonic(frequency=2.0, amplitude=0.3),
        RestToRest(size=1.0, duration=0.3, start=0.05),
    ],
    ids=["rate-form", "harmonic", "rest-to-rest"],
)
def test_every_angle_profile_turns_the_c_node_as_the_python_loop(rotation) -> None:
    """The C profiles' second derivatives (profiles.h) give the frames' acceleration: measured
    2.8e-13 .. 4.0e-13 m apart over 0.4 s."""
    system, beam = cases.clamped_beam(PAPER, 1.0, 4)
    model = system.model
    model.joints[0] = Joint("clamp", beam.start_point, rotation=rotation)
    system = System(model)
    options = {"time_step": 1e-3, "end_time": 0.4, "adaptive": False}
    c = run_dynamic(system, DynamicOptions(engine="c", **options))
    python = run_dynamic(system, DynamicOptions(engine="python", **options))
    assert c.extra["engine"] == "c" and c.ok and python.ok
    assert np.abs(c.q - python.q).max() < 1e-12
