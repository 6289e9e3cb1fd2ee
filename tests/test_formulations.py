"""User formulations (docs/formulations.md) against closed forms, in both time loops, cached.

Every test here uses the shipped scenes/materials/hardening.py (a hardening axial law and a
cubic bending law), generated once per session into the session's kernel cache.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import REPO, needs_compiler

from ancf_runtime import (
    Beam,
    DynamicOptions,
    Formulation,
    Joint,
    Load,
    Model,
    Probe,
    StaticOptions,
    System,
    run_dynamic,
    run_static,
)
from ancf_runtime.app import check
from ancf_runtime.app.scene import build_system, load_scene
from ancf_runtime.core.element_inputs import group_inputs
from ancf_runtime.kernels import user_formulations
from benchmarks import references

HARDENING = REPO / "scenes" / "materials" / "hardening.py"
ROLLUP = REPO / "scenes" / "hardening_rollup.toml"
# The bar: EA = 1e4 N, k = 2.5e5 N, so that at the full load both terms carry 2000 N.
E, AREA, I, K, C = 1.0e6, 1.0e-2, 1.0e-6, 2.5e5, 1.0
PULL = 4000.0  # N


def hardening_beam(name: str, elements: int, **overrides) -> Beam:
    values = dict(
        elements=elements,
        density=1000.0,
        youngs_modulus=E,
        area=AREA,
        second_moment=I,
        parameters={"k": K, "c": C},
    )
    return Beam(name, (0.0, 0.0), (1.0, 0.0), **(values | overrides))


def test_the_hardening_bar_stretches_as_p_equals_ea_eps_plus_k_eps_cubed() -> None:
    """A clamped bar pulled at its tip: the stretch is uniform, which the element represents
    exactly, so every load step solves lambda P = EA eps + k eps^3 to round-off (measured: the
    residual is 9e-16 P; eps = 0.2 at the full load)."""
    model = Model(formulation=Formulation(file=str(HARDENING)))
    bar = model.add_beam(hardening_beam("bar", 3))
    model.add_joint(Joint("clamp", bar.start_point))
    model.add_load(Load("force", bar.end_point, (PULL, 0.0)))
    system = System(model)
    assert system.groups[0].module.name.startswith("elastic_user_hardening_")
    assert sorted(system.groups[0].inputs) == ["c", "k"]
    probes = (
        Probe("tip", "position", bar.end_point),
        Probe("N", "normal_force", bar.at(0.4)),
        Probe("eps", "axial_strain", bar.at(0.7)),
    )
    result = run_static(system, StaticOptions(load_steps=4), probes=probes)
    assert result.ok, result.message
    load = result.time[1:] * PULL
    eps = result.probes["tip"][1:, 0] - 1.0
    np.testing.assert_allclose(E * AREA * eps + K * eps**3, load, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(result.probes["eps"][1:, 0], eps, rtol=1e-10)
    np.testing.assert_allclose(result.probes["N"][1:, 0], load, rtol=1e-10)
    assert abs(eps[-1] - 0.2) < 1e-12
    energy = E * AREA / 2 * eps**2 + K / 4 * eps**4  # per unit length, the bar is 1 m
    np.testing.assert_allclose(result.energy["axial"][1:], energy, rtol=1e-10)
    assert np.abs(result.energy["bending"]).max() < 1e-20


def test_the_cubic_bending_law_rolls_the_cantilever_into_its_circle() -> None:
    """scenes/hardening_rollup.toml: at every load step the tip angle is (1 + eps) kappa L with
    kappa solving EI kappa + c kappa^3 = M (1 + eps), the closed form M = EI kappa + c kappa^3
    corrected by the small stretch the moment's work causes (eps = 2.0e-4 at the full load).
    Measured with 16 elements: the tip angle within 7.7e-6 (relative) and the tip within 9.9e-6 m
    of the circle's end; the tip angle within 2.9e-4 of the uncoupled closed form kappa = pi."""
    scene = load_scene(ROLLUP)
    system = build_system(scene)
    beam = scene.model.beams[0]
    ei, ea = beam.youngs_modulus * beam.second_moment, beam.youngs_modulus * beam.area
    params = dict(beam.parameters)
    probes = (*scene.probes, Probe("tip_angle", "slope_angle", beam.end_point))
    result = run_static(system, scene.options, probes=probes)
    assert result.ok and result.stats.rejected_steps == 0
    moment = scene.model.loads[0].value
    for factor, angle, tip, n in zip(
        result.time[1:],
        result.probes["tip_angle"][1:, 0],
        result.probes["tip"][1:],
        result.probes["mid_moment"][1:, 0],
        strict=True,
    ):
        uncoupled, _ = references.cubic_rollup(factor * moment, ei, params["c"])
        kappa, eps = references.cubic_rollup(factor * moment, ei, params["c"], ea, params["k"])
        theta = (1 + eps) * kappa * beam.length
        assert abs(angle - theta) < 1e-5 * theta
        circle = np.array([math.sin(theta), 1 - math.cos(theta)]) / kappa
        assert np.linalg.norm(tip - circle) < 2e-5
        assert abs(angle - uncoupled * beam.length) < 1e-3 * theta
        assert abs(n - factor * moment) < 2e-2 * factor * moment  # M at a node: 0.7 % off
    assert abs(result.time[-1] - 1.0) < 1e-15
    assert abs(uncoupled - math.pi) < 1e-12  # c = EI / pi^2 and M = 2 pi EI / L: kappa = pi


@needs_compiler
@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_the_c_engine_runs_a_user_formulation_like_the_python_loop(integrator: str) -> None:
    """A soft cantilever falling under gravity (curvatures of order 1, where the cubic term
    counts) with its parameters changing along the model (two beams welded): the C engine,
    fed the parameters through its extra array, and the Python loop agree to round-off
    (measured: q within 8e-14 of max |q|, identical step and Newton counts; the energy balance
    holds to 7.7e-6 of the largest kinetic energy with generalized-alpha, 7e-13 with the
    energy-conserving scheme)."""
    model = Model(formulation=Formulation(file=str(HARDENING)), gravity=(0.0, -9.81))
    a = model.add_beam(hardening_beam("a", 3))
    b = model.add_beam(
        Beam(
            "b", (1.0, 0.0), (2.0, 0.0), 3, 1000.0, E, AREA, I, parameters={"k": 2 * K, "c": 3 * C}
        )
    )
    model.add_joint(Joint("clamp", a.start_point))
    model.add_joint(Joint("weld", a.end_point, b.start_point))
    system = System(model)
    assert len(system.groups) == 1
    np.testing.assert_array_equal(system.groups[0].inputs["c"], [C] * 3 + [3 * C] * 3)
    options = dict(integrator=integrator, time_step=1e-3, end_time=0.2)
    python = run_dynamic(system, DynamicOptions(engine="python", **options))
    c = run_dynamic(system, DynamicOptions(engine="c", **options))
    assert python.extra["engine"] == "python" and c.extra["engine"] == "c"
    assert python.ok and c.ok and python.stats.steps == c.stats.steps
    assert python.stats.newton_iterations == c.stats.newton_iterations
    assert np.abs(python.q - c.q).max() < 1e-10 * np.abs(python.q).max()
    assert np.abs(python.q[-1] - python.q[0]).max() > 0.1  # it fell
    kinetic = python.energy["kinetic"].max()
    drift = np.abs(python.energy["total"] - python.energy["total"][0]).max()
    assert drift < (1e-4 if integrator == "generalized-alpha" else 1e-10) * kinetic


def test_check_names_the_formulation_and_a_second_load_uses_the_cache() -> None:
    scene = load_scene(ROLLUP)
    system = build_system(scene)
    lines = check.describe(scene, system)
    assert any("user formulation hardening.py (full quadrature)" in line for line in lines)
    source = user_formulations.read_source(HARDENING)
    assert source.parameters == (("k", "N"), ("c", "N m^3"))
    folder = user_formulations.formulation_dir(source, "full")
    record = (folder / user_formulations.RECORD).read_text()
    assert '"force"' in record and source.sha256 in record
    again = build_system(load_scene(ROLLUP, ["beams.beam.parameters.c=1.0"]))
    assert again.groups[0].module is system.groups[0].module  # loaded once per process
    np.testing.assert_array_equal(again.groups[0].inputs["c"], np.ones(16))


def test_the_cache_key_covers_content_quadrature_and_sympy(tmp_path, monkeypatch) -> None:
    text = HARDENING.read_text()
    copies = []
    for name, body in (("a.py", text), ("b.py", text), ("c.py", text + "# a comment\n")):
        (tmp_path / name).write_text(body)
        copies.append(user_formulations.read_source(tmp_path / name))
    a, b, c = (user_formulations.formulation_dir(s, "full") for s in copies)
    assert a == b  # the content, not the name or the place
    assert a != c
    assert a != user_formulations.formulation_dir(copies[0], "reduced")
    monkeypatch.setattr(user_formulations, "sympy_version", lambda: "0.0")
    assert a != user_formulations.formulation_dir(copies[0], "full")


def test_scene_hashes_cover_the_formulation_file(tmp_path) -> None:
    (tmp_path / "materials").mkdir()
    (tmp_path / "materials" / "hardening.py").write_text(HARDENING.read_text())
    scene = tmp_path / "rollup.toml"
    scene.write_text(ROLLUP.read_text())
    first = load_scene(scene).sha256
    (tmp_path / "materials" / "hardening.py").write_text(HARDENING.read_text() + "# edited\n")
    assert load_scene(scene).sha256 != first


def test_group_inputs_supply_parameters_and_the_reference_curvature() -> None:
    beams = [hardening_beam("a", 2), hardening_beam("b", 1, parameters={"k": 7.0, "c": 8.0})]
    inputs = group_inputs(beams, [2, 1], ("k", "c", "reference_curvature"), {})
    np.testing.assert_array_equal(inputs["k"], [K, K, 7.0])
    np.testing.assert_array_equal(inputs["reference_curvature"], np.zeros(3))  # straight


def test_every_measure_and_check_is_documented() -> None:
    from codegen.checks import LIMITS
    from codegen.symbolic.user import MEASURES

    doc = (REPO / "docs" / "formulations.md").read_text()
    missing = [f"m.{name}" for name in MEASURES if f"`m.{name}`" not in doc]
    missing += [name for name in LIMITS if f"| `{name}` |" not in doc]
    assert missing == []
