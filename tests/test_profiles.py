"""Time profiles: values and rates, the scene forms, static settling, and the C engine's copy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import DynamicOptions, Joint, Load, Model, Probe, Rotation, System, run_dynamic
from ancf_runtime.app.scene import SceneError, parse_scene
from ancf_runtime.core.profiles import (
    Constant,
    Function,
    Harmonic,
    Ramp,
    RestToRest,
    SpinUp,
    Table,
    as_profile,
    make_profile,
)
from benchmarks import cases

PROFILES = [
    Constant(2.5),
    Ramp(0.4, value=3.0),
    SpinUp(rate=6.0, duration=0.5),
    Harmonic(frequency=2.0, amplitude=1.5, phase=0.3, mean=0.2),
    RestToRest(size=1.2, duration=0.6, start=0.1),
    Table(((0.0, 0.0), (0.2, 1.0), (0.5, -0.5), (0.9, 0.25))),
]


@pytest.mark.parametrize("profile", PROFILES, ids=lambda p: p.kind)
def test_rates_are_the_derivatives_of_the_values(profile) -> None:
    """Central differences of p and p' away from the kinks give p' and p''."""
    h = 1e-6
    for t in np.linspace(0.013, 1.3, 37):
        p, rate, acceleration = profile.evaluate(t)
        assert p == profile(t)
        assert (profile(t + h) - profile(t - h)) / (2 * h) == pytest.approx(rate, abs=1e-6)
        if profile.kind != "table":  # piecewise linear: no acceleration
            forward = profile.evaluate(t + h)[1] - profile.evaluate(t - h)[1]
            assert forward / (2 * h) == pytest.approx(acceleration, abs=1e-4, rel=1e-6)


def test_closed_forms() -> None:
    assert Ramp(0.4, 3.0).evaluate(0.1) == pytest.approx((0.75, 7.5, 0.0))
    assert Ramp(0.0).evaluate(0.0)[0] == 1.0  # duration 0: a step
    move = RestToRest(size=1.2, duration=0.6, start=0.1)
    assert move(0.1) == 0.0 and move(0.7) == 1.2 and move(0.4) == pytest.approx(0.6)
    assert move.evaluate(0.1)[1:] == (0.0, 0.0) and move.evaluate(0.7)[1:] == (0.0, 0.0)
    # the spin-up angle of a driven clamp, as Rotation("spin-up") defines it
    rotation = Rotation("spin-up", 6.0, 0.5)
    for t in (0.1, 0.3, 0.7):
        assert SpinUp(6.0, 0.5).evaluate(t) == pytest.approx(rotation.angle(t), rel=1e-14)
    assert Harmonic(2.0, amplitude=1.5).evaluate(0.125)[0] == pytest.approx(1.5)
    table = Table(((0.0, 0.0), (0.2, 1.0), (0.5, -0.5)))
    assert table(0.1) == pytest.approx(0.5) and table(-1) == 0.0 and table(9) == -0.5


def test_settled_values_and_functions() -> None:
    assert [p.settled for p in PROFILES] == [2.5, 3.0, None, 0.2, 1.2, 0.25]
    f = Function(lambda t: t**3)
    assert f.evaluate(2.0) == pytest.approx((8.0, 12.0, 12.0), rel=1e-6)
    g = as_profile(lambda t: (t, 1.0, 0.0))
    assert g.evaluate(0.5) == (0.5, 1.0, 0.0) and as_profile(4.0) == Constant(4.0)
    with pytest.raises(ValueError, match="never settles"):
        Load("force", Point_end(), (0.0, 1.0), time=SpinUp(1.0, 1.0)).static_factor()


def Point_end():
    from ancf_runtime import Point

    return Point("arm", 1.0)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Ramp(-1.0), "duration must be >= 0"),
        (lambda: Harmonic(0.0), "frequency must be positive"),
        (lambda: RestToRest(1.0, 0.0), "duration must be positive"),
        (lambda: Table(((0.0, 1.0), (0.0, 2.0))), "times must increase"),
        (lambda: Table(()), "at least one point"),
        (lambda: make_profile("sine"), "unknown profile 'sine'"),
        (lambda: Load("force", Point_end(), (0, 1), ramp_time=1.0, time=Ramp(1.0)), "not both"),
    ],
)
def test_bad_profiles(make, message) -> None:
    with pytest.raises(ValueError, match=message):
        make()


def _cantilever(*loads: Load) -> System:
    model = Model()
    arm = model.add_beam(cases.PAPER.beam("arm", (0.0, 0.0), (1.0, 0.0), 4))
    model.add_joint(Joint("clamp", arm.start_point))
    for load in loads:
        model.add_load(load)
    return System(model)


SCENE = """
[[beams]]
name = "arm"
start = [0.0, 0.0]
end = [1.0, 0.0]
elements = 2
density = 2700.0
youngs_modulus = 7e10
area = 1e-4
second_moment = 1e-9
[[joints]]
type = "clamp"
at = "arm.start"
"""


def test_scene_forms(tmp_path) -> None:
    (tmp_path / "thrust.csv").write_text("t, value\n0, 0\n0.5, 2\n1.0, 1\n")
    text = (
        SCENE
        + """
[[loads]]
type = "force"
at = "arm.end"
value = [0, -1]
time = { profile = "harmonic", frequency = 2.0 }
[[loads]]
type = "force"
at = "arm.end"
value = [1, 0]
time = { profile = "table", file = "thrust.csv" }
[[loads]]
type = "moment"
at = "arm.end"
value = 1.0
time = 0.5
"""
    )
    path = tmp_path / "scene.toml"
    path.write_text(text)
    scene = parse_scene(text, path)
    first, second, third = scene.model.loads
    assert first.time == Harmonic(frequency=2.0)
    assert second.time.points == ((0.0, 0.0), (0.5, 2.0), (1.0, 1.0))
    assert third.time == Constant(0.5)
    rotated = parse_scene(
        SCENE.replace(
            'at = "arm.start"',
            'at = "arm.start"\nrotation = { profile = "rest-to-rest", size = 1.0, duration = 2.0 }',
        )
    )
    assert rotated.model.joints[0].rotation == RestToRest(1.0, 2.0)


@pytest.mark.parametrize(
    ("extra", "key", "message"),
    [
        ('time = { profile = "harmonic" }', "loads[0].time.frequency", "missing required key"),
        ('time = { profile = "ramp", duration = 1, size = 2 }', "loads[0].time.size", "takes no"),
        (
            'time = { profile = "table", points = [[0, 1], [0, 2]] }',
            "loads[0].time.points",
            "increase",
        ),
        ('time = { profile = "table", file = "nowhere.csv" }', "loads[0].time.file", "cannot read"),
        ('time = "fast"', "loads[0].time", "a number or a profile table"),
        ('time = { profile = "wave" }', "loads[0].time.profile", "allowed: 'constant'"),
        ("ramp_time = 1.0\ntime = 2.0", "loads[0].time", "not both"),
    ],
)
def test_bad_scene_profiles(extra, key, message) -> None:
    text = SCENE + f'[[loads]]\ntype = "force"\nat = "arm.end"\nvalue = [0, 1]\n{extra}\n'
    with pytest.raises(SceneError) as error:
        parse_scene(text, "scene.toml")
    assert error.value.key == key and message in error.value.message


def test_a_static_run_refuses_a_profile_that_never_settles() -> None:
    text = SCENE + (
        'analysis = "static"\n[[loads]]\ntype = "force"\nat = "arm.end"\nvalue = [0, 1]\n'
        'time = { profile = "spin-up", rate = 1.0, duration = 1.0 }\n'
    )
    text = 'analysis = "static"\n' + text.replace('analysis = "static"\n', "")
    with pytest.raises(SceneError, match=r"loads\[0\].time: .*never settles"):
        parse_scene(text, "scene.toml")


def test_a_ramp_time_is_a_ramp_profile() -> None:
    """ramp_time keeps working: the same factors as the equivalent profile."""
    old = Load("force", Point_end(), (0.0, 1.0), ramp_time=0.3)
    new = Load("force", Point_end(), (0.0, 1.0), time=Ramp(0.3))
    assert [old.factor(t) for t in (0.0, 0.1, 0.3, 1.0)] == [
        new.factor(t) for t in (0.0, 0.1, 0.3, 1.0)
    ]


@needs_compiler
def test_the_c_engine_evaluates_every_profile_as_python_does() -> None:
    """One tip load per profile kind; the C engine mirrors core.profiles operation by operation.
    The states agree within 1e-16 of max |q| at the first sample (3.5e-18), within 1e-10 over the
    run (measured 2.7e-11): this stiff cantilever amplifies round-off over its 5,117 steps, so
    that the C engine run against itself with one load 1 ulp smaller differs by 8.3e-11; a
    profile evaluated by a different formula would differ by far more from its first step on."""
    loads = [
        Load("force", Point_end(), (0.0, -20.0 * (k + 1)), time=profile)
        for k, profile in enumerate(PROFILES)
    ]
    system = _cantilever(*loads)
    probes = (Probe("tip", "position", Point_end()),)
    options = {"time_step": 1e-3, "end_time": 1.0, "integrator": "energy-conserving"}
    python = run_dynamic(system, DynamicOptions(engine="python", **options), probes)
    c = run_dynamic(system, DynamicOptions(engine="c", **options), probes)
    assert python.ok and c.extra["engine"] == "c"
    assert c.stats.steps == python.stats.steps
    scale = np.abs(python.q).max()
    assert np.abs(c.q[1] - python.q[1]).max() < 1e-16 * scale  # measured 3.5e-18
    assert np.abs(c.q - python.q).max() < 1e-10 * scale
    work = python.energy["external"]
    assert np.abs(c.energy["external"] - work).max() < 1e-11 * np.abs(work).max()  # 3.4e-12


@needs_compiler
def test_a_python_callable_runs_in_the_python_loop_and_says_why() -> None:
    system = _cantilever(Load("force", Point_end(), (0.0, -1.0), time=lambda t: math.sin(t)))
    from ancf_runtime.solvers.cengine import library

    _, reason = library.plan(system, DynamicOptions())
    assert reason == "a time profile is a Python callable, which the C engine cannot call"
    result = run_dynamic(system, DynamicOptions(time_step=1e-3, end_time=0.01))
    assert result.ok and result.extra["engine_fallback"] == reason
