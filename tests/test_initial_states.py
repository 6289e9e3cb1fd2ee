"""Initial states of dynamic runs: restarts, a static equilibrium released at t = 0, fields.

The plucked cantilever is the cantilever_modes scene (L = 1 m, EI = 2000 N m^2, rho A = 7.85
kg/m; f_1 = 8.93 Hz), held by a small tip force and let go.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import InitialState, System, run_dynamic
from ancf_runtime.app.pipeline import run_scene
from ancf_runtime.app.scene import SceneError, build_system, load_scene, parse_scene
from benchmarks.cases import SCENES

PLUCK = """
title = "plucked cantilever"
analysis = "dynamic"
[[beams]]
name = "beam"
start = [0.0, 0.0]
end = [1.0, 0.0]
elements = 8
density = 7850.0
youngs_modulus = 2.0e11
area = 1.0e-3
second_moment = 1.0e-8
[[joints]]
type = "clamp"
at = "beam.start"
[[loads]]
type = "force"
at = "beam.end"
value = [0.0, -6.0]
[initial]
static = true
[solver]
integrator = "energy-conserving"
time_step = 5e-4
end_time = 0.25
[[probes]]
name = "tip"
type = "position"
at = "beam.end"
"""


@pytest.mark.parametrize("engine", [pytest.param("c", marks=needs_compiler), "python"])
def test_a_restart_continues_the_run(tmp_path, engine: str) -> None:
    """The paper pendulum to 0.3 s, then again from its sample at 0.2 s: the clock goes on at
    0.2 s and the end state agrees to the error control (measured 1e-7 m)."""
    first = run_scene(SCENES / "paper_pendulum.toml", ["solver.end_time=0.3"], out=tmp_path)
    scene = load_scene(SCENES / "paper_pendulum.toml", ["solver.end_time=0.3"])
    system = build_system(scene)
    start = InitialState.from_result(tmp_path / "result.npz", at=0.2)
    again = run_dynamic(system, replace(scene.options, engine=engine), scene.probes, None, start)
    assert again.ok and again.extra["engine"] == engine
    assert again.time[0] == pytest.approx(0.2) and again.time[-1] == pytest.approx(0.3)
    np.testing.assert_allclose(again.time, first.time[first.time >= 0.2 - 1e-12], atol=1e-12)
    assert np.abs(again.q[-1] - first.q[-1]).max() < 1e-6


def test_a_scene_restarts_from_a_result_file(tmp_path) -> None:
    first = run_scene(SCENES / "paper_pendulum.toml", ["solver.end_time=0.1"], out=tmp_path)
    text = (SCENES / "paper_pendulum.toml").read_text()
    scene_file = tmp_path / "restart.toml"
    scene_file.write_text(
        text.replace("[solver]", '[initial]\nfrom = "result.npz"\nat = 0.05\n\n[solver]', 1)
    )
    again = run_scene(scene_file, ["solver.end_time=0.1"])
    assert again.ok and again.time[0] == pytest.approx(0.05)
    assert np.abs(again.q[-1] - first.q[-1]).max() < 1e-6
    with pytest.raises(SceneError, match=r"has no sample at 0\.0512"):
        run_scene(scene_file, ["initial.at=0.0512"])
    scene_file.write_text(
        text.replace("[solver]", '[initial]\nfrom = "missing.npz"\n\n[solver]', 1)
    )
    with pytest.raises(SceneError, match=r"initial\.from: cannot read"):
        run_scene(scene_file)


def test_a_static_start_is_released_into_free_vibration() -> None:
    """Held by the tip force, then let go: the tip swings about the reference at f_1 = 8.93 Hz
    (zero crossings within 1 %) from the static deflection P L^3 / 3 EI."""
    result = run_scene(parse_scene(PLUCK, "pluck.toml"))
    assert result.ok, result.message
    tip = result.probes["tip"][:, 1]
    assert tip[0] == pytest.approx(-6.0 / (3 * 2000.0), rel=2e-3)  # P L^3 / (3 EI)
    assert np.all(np.abs(result.qd[0]) == 0.0)
    crossings = result.time[1:][np.diff(np.sign(tip)) != 0]
    period = 2 * np.mean(np.diff(crossings))
    omega = 1.8751040687119611**2 * math.sqrt(2000.0 / 7.85)
    assert 1 / period == pytest.approx(omega / (2 * math.pi), rel=1e-2)
    assert len(result.system.model.loads) == 0  # released


def test_a_static_start_that_keeps_its_loads_stays_at_rest() -> None:
    scene = parse_scene(PLUCK.replace("static = true", "static = true\nrelease = false"))
    result = run_scene(scene)
    assert result.ok
    tip = result.probes["tip"][:, 1]  # drifts by the Newton tolerance only: measured 2.6e-4
    assert np.abs(tip - tip[0]).max() < 1e-3 * abs(tip[0])


@pytest.mark.parametrize(
    ("initial", "key", "words"),
    [
        ('from = "a.npz"\nstatic = true', "initial.static", "not both"),
        ("at = 0.1", "initial.at", "needs from"),
        ("static = true\nat = 0.1", "initial.at", "a static start has none"),
        ('release = false\nfrom = "a.npz"', "initial.release", "applies to static"),
        ("static = true\nangular_velocity = 1.0", "initial.angular_velocity", "rigid initial"),
    ],
)
def test_bad_initial_tables_are_scene_errors(initial: str, key: str, words: str) -> None:
    text = PLUCK.replace("static = true", initial)
    with pytest.raises(SceneError) as raised:
        parse_scene(text, "bad.toml")
    assert raised.value.key == key and words in raised.value.message
    static = PLUCK.replace('analysis = "dynamic"', 'analysis = "static"')
    with pytest.raises(SceneError, match="applies to dynamic analyses"):
        parse_scene(static)


def test_fields_from_python_start_a_run() -> None:
    """A velocity field of a rigid rotation about the pin is the scene's initial angular
    velocity; a displacement field that breaks a joint is refused."""
    scene = load_scene(SCENES / "paper_pendulum.toml", ["solver.end_time=0.01"])
    system = build_system(scene)
    omega = 2.0
    start = InitialState.from_fields(system, velocity=lambda x, y: np.c_[-omega * y, omega * x])
    spun = replace(scene.model, initial_angular_velocity=omega)
    expected = System(spun).initial_state()[1]
    np.testing.assert_allclose(start.reduced(system)[1], expected, atol=1e-9)
    result = run_dynamic(system, scene.options, scene.probes, None, start)
    assert result.ok
    np.testing.assert_allclose(result.qd[0][system.independent], expected, atol=1e-9)
    lifted = InitialState.from_fields(system, displacement=lambda x, y: np.c_[0 * x, 0 * x + 0.1])
    with pytest.raises(ValueError, match="violates the joints"):
        lifted.reduced(system)
