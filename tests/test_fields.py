"""Fields along the beams: strain, curvature, N and M at the Gauss points and smoothed at the
nodes, against beam theory, and where the physics says they vanish."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SLENDER, SLENDER_LENGTH, scene_system, slender_beam

from ancf_runtime import (
    Beam,
    DynamicOptions,
    Joint,
    Model,
    System,
    kernels,
    run_dynamic,
    run_static,
)
from ancf_runtime.core.fields import boundary_zeros, smooth

TIP_FORCE = 1e-3  # N: P L^2 / EI = 1.2e-3, small deflection


def test_field_points_are_the_two_point_gauss_rule() -> None:
    np.testing.assert_allclose(kernels.field_points(), [(3 - 3**0.5) / 6, (3 + 3**0.5) / 6])


@pytest.mark.parametrize("elements", [2, 5])
def test_cantilever_moment_is_the_tip_force_times_the_lever(elements: int) -> None:
    """M(s) = -P (L - s) (counter-clockwise positive) at every Gauss point, to 1 %."""
    system, _ = slender_beam(elements, "clamp", ("force", (0.0, -TIP_FORCE)))
    result = run_static(system, load_steps=1)
    s, moment = result.fields.along("beam", "M")
    assert len(s) == 2 * elements
    expected = -TIP_FORCE * (SLENDER_LENGTH - s)
    np.testing.assert_allclose(moment, expected, rtol=1e-2)
    _, curvature = result.fields.along("beam", "curvature")
    bending_stiffness = SLENDER.youngs_modulus * SLENDER.second_moment
    np.testing.assert_allclose(curvature, expected / bending_stiffness, rtol=1e-2)
    # smoothed: the same line through the nodes; M is 0 at the free end (a force carries no
    # moment there), N is not imposed (the tip force acts there)
    nodes, smoothed = result.fields.along("beam", "M", where="nodal")
    np.testing.assert_allclose(
        smoothed, -TIP_FORCE * (SLENDER_LENGTH - nodes), atol=1e-2 * TIP_FORCE
    )
    assert smoothed[-1] == 0.0


def test_simply_supported_moment_vanishes_at_both_pins() -> None:
    """Pinned at both ends under its weight: M = q s (L - s) / 2, 0 at the pins, from the Gauss
    values alone (their line through each end element meets zero at the pin)."""
    model = Model(gravity=(0.0, -0.01))
    beam = model.add_beam(SLENDER.beam("beam", (0.0, 0.0), (SLENDER_LENGTH, 0.0), 4))
    model.add_joint(Joint("pin", beam.start_point))
    model.add_joint(Joint("pin", beam.end_point))
    result = run_static(System(model), load_steps=1)
    s, moment = result.fields.along("beam", "M")
    load = SLENDER.density * SLENDER.area * 0.01
    expected = load * s * (SLENDER_LENGTH - s) / 2
    np.testing.assert_allclose(moment, expected, rtol=1e-2)
    # the Gauss values are exact (Barlow points); their line through an end element misses a
    # parabola at the pin by M'' le^2 Y1 Y2 / 2 = q le^2 / 12, which vanishes as le^2
    le, (y1, y2) = SLENDER_LENGTH / 4, kernels.field_points()
    for first, second, end in ((moment[0], moment[1], 0.0), (moment[-2], moment[-1], 1.0)):
        at_pin = first + (second - first) * (end - y1) / (y2 - y1)
        assert at_pin == pytest.approx(load * le**2 / 12, rel=1e-2)
    assert load * le**2 / 12 < 0.05 * expected.max()
    _, smoothed = result.fields.along("beam", "M", where="nodal")
    assert smoothed[0] == smoothed[-1] == 0.0


def test_pendulum_moment_goes_to_zero_at_the_pin_and_at_the_free_end() -> None:
    """The paper's pendulum: M at the pin from the first element's Gauss values converges to 0
    as the mesh is refined (nodal values of 4 elements miss it by a third of max |M|); the
    smoothed field is 0 at the pin and at the free end; N is 0 at the free end."""
    misses = []
    for elements in (4, 16):
        _, system = scene_system("paper_pendulum", f"beams.arm.elements={elements}")
        options = DynamicOptions(time_step=1e-3, end_time=0.4, adaptive=False)
        result = run_dynamic(system, options)
        gauss = result.fields.gauss["bending_moment"]
        y1, y2 = kernels.field_points()
        at_pin = gauss[:, 0] + (gauss[:, 1] - gauss[:, 0]) * (0.0 - y1) / (y2 - y1)
        misses.append(np.abs(at_pin).max() / np.abs(gauss).max())
        nodal = result.fields.nodal
        assert np.all(nodal["bending_moment"][:, [0, -1]] == 0.0)
        assert np.all(nodal["normal_force"][:, -1] == 0.0) and np.all(
            nodal["axial_strain"][:, -1] == 0.0
        )
        assert np.abs(nodal["normal_force"][-1, 0]) > 100.0  # the pin pulls: centripetal force
    assert misses[0] > 0.1 and misses[1] < 0.01


def test_gauss_fields_are_the_section_kernel_at_the_gauss_points(paper_pendulum) -> None:
    from ancf_runtime.core.model import Point
    from ancf_runtime.core.probes import section_values

    system, arm = paper_pendulum
    rng = np.random.default_rng(3)
    q = system.q_reference + 0.01 * rng.normal(size=(3, system.n_full))
    from ancf_runtime.core.fields import compute_fields

    fields = compute_fields(system, q)
    for k, s in enumerate(fields.gauss_arc_length[:3]):
        expected = section_values(system, q, Point(arm.name, s))
        got = np.stack([fields.gauss[n][:, k] for n in fields.gauss], axis=1)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_smoothing_reproduces_a_linear_field_and_honours_zeros() -> None:
    points = np.asarray(kernels.field_points())
    elements = 5
    y = (np.arange(elements)[:, None] + points[None, :]) / elements
    values = np.stack([3.0 - 2.0 * y, 1.0 - y])  # 2 samples, linear along the beam
    nodes = np.linspace(0.0, 1.0, elements + 1)
    np.testing.assert_allclose(smooth(values, points, False, False), [3 - 2 * nodes, 1 - nodes])
    pinned = smooth(values, points, True, True)
    assert pinned[0, 0] == pinned[0, -1] == 0.0


def test_natural_boundary_values_follow_the_joints_and_loads() -> None:
    model = Model()
    a = model.add_beam(Beam("a", (0, 0), (1, 0), 2, 1.0, 1.0, 1.0, 1.0))
    b = model.add_beam(Beam("b", (1, 0), (2, 0), 2, 1.0, 1.0, 1.0, 1.0))
    model.add_joint(Joint("clamp", a.start_point))
    model.add_joint(Joint("revolute", a.end_point, b.start_point))
    start, end = boundary_zeros(model, "a")
    assert start == set() and end == {"curvature", "bending_moment"}
    start, end = boundary_zeros(model, "b")
    assert start == {"curvature", "bending_moment"}
    assert end == {"curvature", "bending_moment", "axial_strain", "normal_force"}


def test_fields_round_trip_through_arrays_and_survive_many_beams() -> None:
    _, system = scene_system("paper_double_pendulum")
    result = run_dynamic(system, DynamicOptions(time_step=1e-3, end_time=0.05, adaptive=False))
    fields = result.fields
    assert fields.beams == ("arm1", "arm2")
    assert fields.gauss["bending_moment"].shape == (len(result.time), 2 * system.n_elements)
    assert fields.nodal["bending_moment"].shape == (len(result.time), system.n_full // 4)
    arrays = result.arrays()
    assert {"gauss_bending_moment", "nodal_normal_force", "gauss_arc_length"} <= set(arrays)
    with pytest.raises(ValueError, match="allowed: strain"):
        fields.along("arm1", "moment")
