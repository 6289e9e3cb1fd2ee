"""Sliders: a point kept on a line, eliminated like the other joints; its reaction; the
slider-crank against the rigid mechanism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import SLENDER, SLENDER_LENGTH

from ancf_runtime import DynamicOptions, Joint, Model, Point, Probe, System, run_dynamic, run_static
from ancf_runtime.solvers.cengine import library
from benchmarks import cases
from benchmarks import machine_references as refs

L = SLENDER_LENGTH


def test_a_pinned_beam_on_a_roller_is_simply_supported() -> None:
    """Pin at the start, a slider along x at the end: under its weight, each support carries
    half of it (the slider's reaction is normal to its line) and the middle sags 5 q L^4 / 384 EI."""
    stiff = SLENDER.stiffer(1e3)
    g = 9.81
    model = Model(gravity=(0.0, -g))
    beam = model.add_beam(stiff.beam("beam", (0.0, 0.0), (L, 0.0), 8))
    model.add_joint(Joint("pin", beam.start_point))
    model.add_joint(Joint("slider", beam.end_point, direction=(1.0, 0.0)))
    system = System(model)
    result = run_static(system, load_steps=1, probes=(Probe("middle", "position", beam.at(L / 2)),))
    weight = stiff.density * stiff.area * L * g
    np.testing.assert_allclose(
        result.reactions["joint1"][-1], [0.0, weight / 2], atol=1e-9 * weight
    )
    np.testing.assert_allclose(
        result.reactions["joint0"][-1], [0.0, weight / 2], atol=1e-9 * weight
    )
    bending = stiff.youngs_modulus * stiff.second_moment
    sag = 5 * (weight / L) * L**4 / (384 * bending)
    assert result.probes["middle"][-1, 1] == pytest.approx(-sag, rel=1e-4)
    assert system.n_full - system.n == 3  # two rows of the pin, one of the slider


@pytest.mark.parametrize("direction", [(1.0, 1.0), (1.0, 2.0)])
def test_an_oblique_slider_keeps_its_point_on_the_line(direction) -> None:
    """A beam falls with its start sliding on a line through the origin. Along (1, 1) at a
    node the start's y is its x: a 0/1 map, which the C engine runs (and matches the Python
    loop); along (1, 2) it is a linear combination: the Python loop."""
    model = Model(gravity=(0.0, -9.81))
    beam = model.add_beam(SLENDER.stiffer(100).beam("beam", (0.0, 0.0), (L, 0.0), 4))
    model.add_joint(Joint("slider", beam.start_point, direction=direction))
    system = System(model)
    _, reason = library.plan(system, DynamicOptions())
    probes = (Probe("tip", "position", beam.start_point),)
    options = {"time_step": 1e-3, "end_time": 0.05}
    result = run_dynamic(system, DynamicOptions(**options), probes)
    assert result.ok
    x, y = result.probes["tip"].T
    np.testing.assert_allclose(y, direction[1] / direction[0] * x, atol=1e-12)
    assert x.max() - x.min() > 1e-4  # it did slide
    if direction == (1.0, 2.0):
        assert "linear combination" in reason and result.extra["engine"] == "python"
        return
    assert reason == "" and result.extra["engine"] == "c"
    python = run_dynamic(system, DynamicOptions(engine="python", **options), probes)
    assert np.abs(python.q - result.q).max() < 1e-12 * np.abs(python.q).max()  # measured 5.5e-14
    reaction = result.reactions["joint0"]  # the line's force: normal to it
    np.testing.assert_allclose(reaction @ np.array(direction), 0.0, atol=1e-9)
    assert np.abs(reaction).max() > 0.1


def test_the_slider_crank_with_a_stiff_rod_follows_the_rigid_mechanism() -> None:
    """scenes/flexible_slider_crank.toml with crank and rod 1000 x stiffer: through the
    spin-up, past a full turn, the slider stays within 2e-6 m of the rigid mechanism's
    a cos theta + sqrt(b^2 - a^2 sin^2 theta)."""
    scene, system = cases.scene_system(
        "flexible_slider_crank",
        "beams.rod.youngs_modulus=2e14",
        "beams.crank.youngs_modulus=2e14",
        "solver.end_time=0.1",
    )
    result = run_dynamic(system, scene.dynamic, scene.probes)
    assert result.ok, result.message
    theta = np.array([scene.model.joints[0].rotation.evaluate(t)[0] for t in result.t])
    expected = refs.slider_position(theta, 0.152, 0.304)
    slider = result.probes["slider"]
    assert np.abs(slider[:, 0] - expected).max() < 2e-6
    assert np.abs(slider[:, 1]).max() < 1e-12
    assert theta[-1] > 1.2 * math.pi  # past a dead centre
    reaction = result.reactions["joint2"]  # the slider's: normal to its line
    assert np.abs(reaction[:, 0]).max() < 1e-9 * np.abs(reaction).max()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"direction": None}, "a slider needs a direction"),
        ({"direction": (0.0, 0.0)}, "must not be zero"),
    ],
)
def test_bad_sliders(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        Joint("slider", Point("beam", 1.0), **kwargs)
    with pytest.raises(ValueError, match="only a slider takes a direction"):
        Joint("pin", Point("beam", 1.0), direction=(1.0, 0.0))
