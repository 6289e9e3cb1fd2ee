"""Dynamics: energy, time-step order, backends, joints, prescribed motion, failure paths."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import Beam, DynamicOptions, Joint, Model, Probe, Rotation, System, run_dynamic
from benchmarks import cases
from benchmarks.cases import PAPER


def tip_probe(beam: Beam) -> tuple[Probe, ...]:
    return (
        Probe("tip", "position", beam.end_point),
        Probe("deflection", "deflection", beam.end_point),
    )


@pytest.mark.parametrize(
    ("integrator", "spectral_radius", "bound"),
    [("generalized-alpha", 1.0, 3e-5), ("energy-conserving", 1.0, 2e-8)],
)
def test_paper_pendulum_energy_stays_at_zero(
    paper_pendulum, integrator, spectral_radius, bound
) -> None:
    """T + U + U_g = 0 (the paper's check), relative to max T. Measured over 2 s at h = 1 ms:
    generalized-alpha (rho_inf = 1) 1.2e-5, energy-conserving 2.8e-9."""
    system, arm = paper_pendulum
    options = DynamicOptions(
        integrator=integrator, time_step=1e-3, end_time=2.0, spectral_radius=spectral_radius
    )
    result = run_dynamic(system, options, tip_probe(arm))
    assert result.ok, result.message
    assert result.stats.steps == 2000 and result.stats.rejected_steps == 0
    kinetic, total = result.energy["kinetic"], result.energy["total"]
    # At the bottom nearly all of m g L/2 = 109.9 J is kinetic; a little is strain energy.
    assert 105.0 < kinetic.max() < 109.9
    assert np.abs(total).max() < bound * kinetic.max()
    # The pendulum swings through the bottom: the tip passes y ~ -1.8 m.
    assert result.probes["tip"][:, 1].min() < -1.75


def test_dissipative_generalized_alpha_stays_bounded(paper_pendulum) -> None:
    """With rho_inf < 1 the axial vibration is damped; the total energy may fluctuate at the
    O(h^2) level of the swing but must not grow (measured max 7.8e-6 of max T over 1 s)."""
    system, arm = paper_pendulum
    result = run_dynamic(
        system, DynamicOptions(time_step=1e-3, end_time=1.0, spectral_radius=0.6), tip_probe(arm)
    )
    total, kinetic = result.energy["total"], result.energy["kinetic"]
    assert np.abs(total).max() < 2e-5 * kinetic.max()


def test_the_three_implicit_variants_agree_on_the_tip(paper_pendulum) -> None:
    system, arm = paper_pendulum
    tips = []
    for integrator, rho in (
        ("generalized-alpha", 1.0),
        ("generalized-alpha", 0.8),
        ("energy-conserving", 1.0),
    ):
        options = DynamicOptions(
            integrator=integrator, time_step=5e-4, end_time=1.0, spectral_radius=rho
        )
        tips.append(run_dynamic(system, options, tip_probe(arm)).probes["tip"])
    for other in tips[1:]:
        assert np.abs(other - tips[0]).max() < 2e-3  # m, over 1 s


@pytest.mark.parametrize(
    ("integrator", "rho"),
    [("generalized-alpha", 0.8), ("generalized-alpha", 1.0), ("energy-conserving", 1.0)],
)
def test_second_order_in_time_on_a_smooth_case(integrator, rho) -> None:
    """Soft Berzeri pendulum over 0.3 s (every mode resolved): measured orders 2.03-2.10."""
    system, arm = cases.berzeri_pendulum(4)
    probes = (Probe("tip", "position", arm.end_point),)

    def tip(steps: int) -> np.ndarray:
        options = DynamicOptions(
            integrator=integrator,
            time_step=0.3 / steps,
            end_time=0.3,
            adaptive=False,
            spectral_radius=rho,
            tolerance=1e-12,
        )
        return run_dynamic(system, options, probes).probes["tip"][-1]

    reference = tip(3200)
    errors = [np.linalg.norm(tip(n) - reference) for n in (50, 100, 200)]
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all((orders > 1.85) & (orders < 2.3)), orders


@needs_compiler
def test_numpy_and_c_backends_give_the_same_trajectory() -> None:
    results = []
    for backend in ("numpy", "c"):
        system, arm = cases.paper_pendulum(backend=backend)
        assert system.backend == backend
        results.append(
            run_dynamic(system, DynamicOptions(time_step=1e-3, end_time=0.5), tip_probe(arm))
        )
    scale = np.abs(results[1].q).max()
    assert np.abs(results[0].q - results[1].q).max() < 1e-9 * scale
    assert results[0].stats.newton_iterations == results[1].stats.newton_iterations


def test_welded_segments_move_like_one_beam() -> None:
    """A weld shares position and slope: two welded 2-element beams equal one 4-element beam."""
    one, arm = cases.paper_pendulum()
    single = run_dynamic(one, DynamicOptions(time_step=1e-3, end_time=0.3), tip_probe(arm))
    welded = Model(gravity=(0.0, -9.81))
    a = welded.add_beam(PAPER.beam("a", (0.0, 0.0), (0.9, 0.0), 2))
    b = welded.add_beam(PAPER.beam("b", (0.9, 0.0), (1.8, 0.0), 2))
    welded.add_joint(Joint("pin", a.start_point))
    welded.add_joint(Joint("weld", a.end_point, b.start_point))
    system = System(welded)
    assert system.n == one.n
    result = run_dynamic(
        system,
        DynamicOptions(time_step=1e-3, end_time=0.3),
        (Probe("tip", "position", b.end_point),),
    )
    assert np.abs(result.probes["tip"] - single.probes["tip"]).max() < 1e-9


def _double_pendulum(elements: int):
    system, a, b = cases.double_pendulum(elements)
    probes = (
        Probe("B1", "position", a.end_point),
        Probe("B2", "position", b.start_point),
        Probe("M1", "bending_moment", a.end_point),
        Probe("M2", "bending_moment", b.start_point),
        Probe("Mmid", "bending_moment", a.at(0.9)),
        Probe("slope1", "slope_angle", a.end_point),
        Probe("slope2", "slope_angle", b.start_point),
    )
    options = DynamicOptions(integrator="energy-conserving", time_step=1e-3, end_time=1.0)
    return run_dynamic(system, options, probes)


def test_double_pendulum_revolute_keeps_the_joint_and_passes_no_moment() -> None:
    """The end moments at the pin vanish as the mesh is refined (measured ratio to the moment
    inside the beam: 0.35, 0.032, 0.0060 for 4, 8, 16 elements per beam)."""
    result = _double_pendulum(8)
    assert result.ok
    assert np.abs(result.probes["B1"] - result.probes["B2"]).max() < 1e-12
    # Slopes are independent: the two beams fold against each other.
    assert np.abs(result.probes["slope1"] - result.probes["slope2"]).max() > 0.3
    ratios = []
    for r in (result, _double_pendulum(16)):
        inside = np.abs(r.probes["Mmid"]).max()
        ratios.append(max(np.abs(r.probes["M1"]).max(), np.abs(r.probes["M2"]).max()) / inside)
    assert ratios[1] < 0.015 and ratios[1] < 0.3 * ratios[0], ratios
    assert np.abs(result.energy["total"]).max() < 1e-7 * result.energy["kinetic"].max()


def test_pin_between_nodes_holds_its_point() -> None:
    """A joint at an arbitrary arc length stays linear: r(s) = S(Y) e."""
    system, arm = cases.paper_pendulum(settings=[cases.setting("joints[0].at", "arm@0.3")])
    assert not system.selection
    result = run_dynamic(
        system,
        DynamicOptions(time_step=1e-3, end_time=0.5),
        (Probe("pivot", "position", arm.at(0.3)),),
    )
    assert result.ok
    np.testing.assert_allclose(
        result.probes["pivot"], np.tile([0.3, 0.0], (len(result.t), 1)), atol=1e-12
    )
    assert max(np.abs(system.constraint_residual(q)).max() for q in result.q) < 1e-12


def test_prescribed_clamp_rotation_drives_the_slope() -> None:
    rotation = Rotation("spin-up", angular_velocity=2.0, ramp_time=1.0)
    system, beam = cases.clamped_beam(PAPER, 1.0, 4, rotation=rotation)
    probes = (
        Probe("root", "slope_angle", beam.start_point),
        Probe("tip", "slope_angle", beam.end_point),
    )
    result = run_dynamic(system, DynamicOptions(time_step=2e-3, end_time=1.5), probes)
    assert result.ok, result.message
    expected = np.array([rotation.angle(t)[0] for t in result.t])
    np.testing.assert_allclose(result.probes["root"][:, 0], expected, atol=1e-12)
    # theta(T) = w T / 2 - w T / (2 pi)^2 * 0 ... = w (T/2) at the end of the ramp; then w (t - T/2)
    assert rotation.angle(1.5)[0] == pytest.approx(2.0 * 1.0)
    # The beam is stiff and short: the tip follows the hub within a small lag.
    assert np.abs(result.probes["tip"][:, 0] - expected).max() < 0.1


def test_initial_angular_velocity_is_a_rigid_rotation() -> None:
    omega = 3.0
    gravity_off = cases.setting("model.gravity", [0.0, 0.0])
    system, arm = cases.paper_pendulum(angular_velocity=omega, settings=[gravity_off])
    result = run_dynamic(
        system,
        DynamicOptions(integrator="energy-conserving", time_step=1e-3, end_time=0.5),
        tip_probe(arm),
    )
    mass = PAPER.density * PAPER.area * 1.8
    assert result.energy["kinetic"][0] == pytest.approx(
        0.5 * mass * 1.8**2 / 3 * omega**2, rel=1e-12
    )
    angle = np.unwrap(np.arctan2(result.probes["tip"][:, 1], result.probes["tip"][:, 0]))
    assert angle[-1] == pytest.approx(omega * 0.5, rel=2e-3)
    assert (
        np.abs(result.energy["total"] - result.energy["total"][0]).max()
        < 1e-8 * result.energy["kinetic"][0]
    )


def test_newton_failure_cuts_and_counts_steps_then_fails_clearly() -> None:
    system, arm = cases.paper_pendulum()
    options = DynamicOptions(
        time_step=0.05, end_time=1.0, max_iterations=2, tolerance=1e-14, max_step_cuts=3
    )
    result = run_dynamic(system, options, tip_probe(arm))
    assert result.status == "failed"
    assert result.stats.rejected_steps >= 4
    assert "generalized-alpha failed at t = " in result.message
    assert "step" in result.message and "Try" in result.message
    assert len(result.t) >= 1 and np.all(np.isfinite(result.q))


def test_modified_newton_reuses_factorizations_and_matches_full_newton(paper_pendulum) -> None:
    system, arm = paper_pendulum
    full = run_dynamic(
        system,
        DynamicOptions(time_step=1e-3, end_time=0.5, tolerance=1e-10, newton="full"),
        tip_probe(arm),
    )
    modified = run_dynamic(
        system,
        DynamicOptions(time_step=1e-3, end_time=0.5, newton="modified", tolerance=1e-10),
        tip_probe(arm),
    )
    assert modified.stats.factorizations < 0.5 * full.stats.factorizations
    assert np.abs(modified.probes["tip"] - full.probes["tip"]).max() < 1e-6


def test_results_keep_every_nth_step_and_the_last(paper_pendulum) -> None:
    system, arm = paper_pendulum
    result = run_dynamic(
        system, DynamicOptions(time_step=1e-3, end_time=0.0105, every=4), tip_probe(arm)
    )
    assert result.stats.steps == 11
    np.testing.assert_allclose(result.t, [0.0, 0.004, 0.008, 0.0105], atol=1e-15)
    assert math.isclose(result.t[-1], 0.0105)


def test_a_failure_names_the_smallest_stretch_inside_an_element() -> None:
    """One free element, ends 0.5 L apart with unit slopes along the chord: the cubic's slope
    r'(x) = 1 - 3 x + 3 x^2 (x = s / L) dips to 0.25 at mid-element while both ends hold
    |r'| = 1. The diagnosis samples the element, as a fold of the Berzeri-Shabana pendulum's tip
    element showed |r'| = 0.003 inside where its ends held 0.66."""
    from ancf_runtime.solvers.dynamics.problem import AncfProblem

    model = Model(gravity=(0.0, 0.0))
    model.add_beam(Beam("arm", (0.0, 0.0), (1.0, 0.0), 1, 1000.0, 1e9, 1e-3, 1e-8))
    system = System(model)
    q = np.array([0.0, 0.0, 1.0, 0.0, 0.5, 0.0, 1.0, 0.0])
    text = AncfProblem(system).diagnose(q, np.zeros(8), 0.0)
    assert text.startswith("the smallest stretch is |r'| = 0.25 at beam arm at s = 0.5 m"), text


def test_a_fixed_step_that_cannot_resolve_a_fold_stops_with_where_and_why() -> None:
    """Generalized-alpha at a fixed h = 1 ms on the 32-element Berzeri-Shabana pendulum: where
    the soft beam folds, no cut step converges (measured: t = 3.50 s). The run stops, says where
    the state is extreme and what to change, and keeps only sound states. With error control
    (the default) the same run completes (the hard-case suite). Full Newton: with auto, the
    run's Newton path differs at the 1e-13 level and this chaotic run fails at 2.55 s."""
    system, _ = cases.berzeri_pendulum(32)
    options = DynamicOptions(time_step=1e-3, end_time=6.0, adaptive=False, newton="full")
    result = run_dynamic(system, options)
    assert result.status == "failed"
    assert "generalized-alpha failed at t = 3.4" in result.message, result.message
    assert "At the last accepted state the smallest stretch is |r'| = " in result.message
    assert "beam arm at s = " in result.message and "m/s at beam arm" in result.message
    assert "Try adaptive = true (error control)" in result.message
    slopes = result.q.reshape(len(result.t), -1, 4)[:, :, 2:]
    assert np.hypot(slopes[..., 0], slopes[..., 1]).max() <= 10.0  # no blown-up sample kept
    assert len(result.energy["total"]) == len(result.t) and 3.4 < result.t[-1] < 3.5


@pytest.mark.parametrize("stretch", [False, True])
def test_energy_conserving_runs_a_driven_clamp_and_agrees_with_generalized_alpha(stretch) -> None:
    """Found by the verification report: the discrete gradient compared U(q1, t + h) with
    U(q0, t) in reduced coordinates, so the moving clamp broke Newton at the first step.
    With a stretching root (the default) the 1 rad kink at t = 0 costs one step cut."""
    system, beam = cases.clamped_beam(PAPER, 1.0, 10, rotation=Rotation("constant", 1.0))
    model = system.model
    model.joints[0] = replace(model.joints[0], stretch=stretch)
    system = System(model)
    tips = []
    for integrator in ("energy-conserving", "generalized-alpha"):
        options = DynamicOptions(
            integrator=integrator, time_step=2e-3, end_time=1.0, adaptive=False
        )
        result = run_dynamic(system, options, (Probe("tip", "slope_angle", beam.end_point),))
        assert result.ok and result.stats.rejected_steps <= int(stretch), result.message
        tips.append(result.probes["tip"][:, 0])
    assert tips[0][-1] == pytest.approx(1.0, abs=0.03)  # the tip follows the hub, with a small lag
    assert np.abs(tips[0] - tips[1]).max() < 2e-3
