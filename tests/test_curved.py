"""Curved stress-free beams: the reference-shape kernels, and arcs in models against closed forms.

Kernels: the curved variants against SymPy's un-staged formulas, zero force and energy in the
reference and any rigid motion of it, and the straight kernels when the reference is straight.
Models: a free ring welded from two half circles (stress-free, three rigid-body modes at zero,
the flexural frequencies of the inextensible ring), a quarter-circle cantilever under a small
tip force (Castigliano), and the deep arch of DaDeppo & Schmidt (1975) through its limit point.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from conftest import needs_compiler, random_elements, relative_error

from ancf_runtime import Beam, Formulation, Joint, Load, Model, ModelError, Probe, System, kernels
from ancf_runtime.app.pipeline import run_scene
from ancf_runtime.core.probes import evaluate_probe
from ancf_runtime.core.reference_shape import Arc
from ancf_runtime.solvers.modal import solve_modes
from ancf_runtime.solvers.settings import DynamicOptions
from ancf_runtime.solvers.static import solve_static
from benchmarks.cases import SCENES
from benchmarks.structures import (
    DADEPPO_SCHMIDT_LIMIT,
    RING,
    RING_RADIUS,
    first_limit,
    ring_omega_squared,
    welded_ring,
)
from codegen import registry
from codegen.symbolic import element, reference

CURVED = registry.CURVED_VARIANTS
BACKENDS = ["numpy", pytest.param("c", marks=needs_compiler)]
N = 6


def arc_elements(n: int, seed: int) -> dict[str, np.ndarray]:
    """n elements of random circular arcs (radius 0.3..3 m either way, length 0.05..1 m)."""
    rng = np.random.default_rng(seed)
    length = rng.uniform(0.05, 1.0, n)
    radius = rng.uniform(0.3, 3.0, n) * rng.choice([-1.0, 1.0], n)
    phi0, centre = rng.uniform(-np.pi, np.pi, n), rng.normal(0, 1, (n, 2))

    def node(phi: np.ndarray) -> np.ndarray:
        turn = np.sign(radius)
        return np.c_[
            centre + np.abs(radius)[:, None] * np.c_[np.cos(phi), np.sin(phi)],
            -turn * np.sin(phi),
            turn * np.cos(phi),
        ]

    e0 = np.c_[node(phi0), node(phi0 + length / radius)]
    return {"reference": np.ascontiguousarray(e0), "length": length}


def _module(variant, backend: str = "numpy"):
    return kernels.load_variant(
        variant.axial, variant.bending, variant.quadrature, backend, reference="curved"
    )


def _inputs(p: dict, e: np.ndarray) -> tuple[np.ndarray, ...]:
    return (
        np.ascontiguousarray(e),
        p["length"],
        p["youngs_modulus"],
        p["area"],
        p["second_moment"],
    )


@cache
def sympy_functions(variant):
    """Force, energies and section values, lambdified from the un-staged formulas."""
    axial, bending = reference.strain_energies(variant)
    force = sp.Matrix([sp.diff(axial + bending, ek) for ek in reference.COORDINATES])
    args = (*reference.COORDINATES, *reference.PARAMETERS, *reference.REFERENCE_COORDINATES)
    return (
        sp.lambdify(args, force, "numpy"),
        sp.lambdify(args, [axial, bending], "numpy"),
        sp.lambdify((*args, element.Y), list(reference.section_quantities(variant)), "numpy"),
    )


def _perturbed(p: dict, seed: int) -> np.ndarray:
    scale = np.c_[p["length"], p["length"], np.ones(N), np.ones(N)]
    noise = np.random.default_rng(seed).normal(0, 1, (N, 8))
    return np.ascontiguousarray(p["reference"] + 0.2 * noise * np.tile(scale, 2))


@pytest.mark.parametrize("backend", BACKENDS)
def test_curved_kernels_match_sympy(backend: str) -> None:
    """Force, energies and section values of random states about random arcs (the default
    formulation; the Jacobian is checked against the force below)."""
    variant = CURVED[0]
    p = random_elements(N, seed=5, amplitude=0.2)
    p.update(arc_elements(N, seed=6))
    e = _perturbed(p, 7)
    module = _module(variant, backend)
    force, energy, section = np.zeros((N, 8)), np.zeros((N, 2)), np.zeros((N, 4))
    module.elastic_force(*_inputs(p, e), p["reference"], force, None)
    module.elastic_energy(*_inputs(p, e), p["reference"], energy)
    module.section_at(e, p["position"], *_inputs(p, e)[1:], p["reference"], section)
    f_ref, u_ref, s_ref = sympy_functions(variant)
    keys = ("length", "youngs_modulus", "area", "second_moment")

    def columns(i: int) -> tuple[float, ...]:
        return (*e[i], *(p[k][i] for k in keys), *p["reference"][i])

    rows = range(N)
    assert relative_error(force, [np.ravel(f_ref(*columns(i))) for i in rows]) < 1e-11
    assert relative_error(energy, [u_ref(*columns(i)) for i in rows]) < 1e-11
    assert relative_error(section, [s_ref(*columns(i), p["position"][i]) for i in rows]) < 1e-11


@pytest.mark.parametrize("variant", CURVED, ids=lambda v: v.module_name)
def test_curved_jacobian_is_the_derivative_of_the_force(variant) -> None:
    p = random_elements(N, seed=13)
    p.update(arc_elements(N, seed=14))
    e = _perturbed(p, 15)
    module = _module(variant)
    force, jacobian = np.zeros((N, 8)), np.zeros((N, 8, 8))
    module.elastic_force(*_inputs(p, e), p["reference"], force, jacobian)
    step = 1e-5 * p["length"]
    columns = []
    for k in range(8):
        shifted = []
        for sign in (1.0, -1.0):
            moved = e.copy()
            moved[:, k] += sign * step
            out = np.zeros((N, 8))
            module.elastic_force(*_inputs(p, moved), p["reference"], out, None)
            shifted.append(out)
        columns.append((shifted[0] - shifted[1]) / (2 * step[:, None]))
    assert relative_error(jacobian, np.stack(columns, axis=-1)) < 1e-6
    np.testing.assert_allclose(jacobian, np.swapaxes(jacobian, 1, 2), rtol=1e-12, atol=0)


@pytest.mark.parametrize("variant", CURVED, ids=lambda v: v.module_name)
def test_an_arc_and_its_rigid_motions_are_stress_free(variant) -> None:
    p = random_elements(N, seed=8)
    p.update(arc_elements(N, seed=9))
    module = _module(variant)
    angle = np.random.default_rng(10).uniform(-np.pi, np.pi, N)
    c, s = np.cos(angle), np.sin(angle)
    e0 = p["reference"].reshape(N, 4, 2)
    turned = np.einsum("nij,nkj->nki", np.stack([np.c_[c, -s], np.c_[s, c]], axis=1), e0)
    turned[:, ::2] += np.random.default_rng(11).normal(0, 1, (N, 1, 2))  # positions move too
    for e in (p["reference"], turned.reshape(N, 8)):
        force, energy = np.zeros((N, 8)), np.zeros((N, 2))
        module.elastic_force(*_inputs(p, e), p["reference"], force, None)
        module.elastic_energy(*_inputs(p, e), p["reference"], energy)
        stiffness = p["youngs_modulus"] * p["area"]
        assert np.abs(force).max(axis=1).max() < 1e-9 * stiffness.max()
        assert np.abs(energy).max() < 1e-12 * (stiffness * p["length"]).max()


@pytest.mark.parametrize("variant", CURVED, ids=lambda v: v.module_name)
def test_a_straight_reference_gives_the_straight_kernels(variant) -> None:
    p = random_elements(N, seed=12, amplitude=0.3)
    straight = kernels.load_variant(variant.axial, variant.bending, variant.quadrature)
    angle = np.zeros(N)
    t = np.c_[np.cos(angle), np.sin(angle)]
    flat = np.ascontiguousarray(np.c_[np.zeros((N, 2)), t, p["length"][:, None] * t, t])
    expected, got = np.zeros((N, 8)), np.zeros((N, 8))
    j_expected, j_got = np.zeros((N, 8, 8)), np.zeros((N, 8, 8))
    straight.elastic_force(*_inputs(p, p["e"]), expected, j_expected)
    _module(variant).elastic_force(*_inputs(p, p["e"]), flat, got, j_got)
    assert relative_error(got, expected) < 1e-12 and relative_error(j_got, j_expected) < 1e-12


# ---------------------------------------------------------------------------- models
R, E, AREA, RHO = RING_RADIUS, RING.youngs_modulus, RING.area, RING.density
SECOND_MOMENT = RING.second_moment  # EA R^2 / EI = 1e4
EI = RING.bending_stiffness


def test_a_welded_ring_is_stress_free_with_three_rigid_modes() -> None:
    """No load: zero force, zero strain energy, the static solve stays at the reference, the
    section has zero N and M and the curvature 1/R; three rigid-body modes at zero, then the
    inextensible ring's flexural pairs omega_n^2 = EI n^2 (n^2 - 1)^2 / (rho A R^4 (n^2 + 1)),
    within 5e-5 (measured -1.9e-5 and -2.2e-5 at 2 x 32 elements: EA R^2/EI = 1e4)."""
    system, top, _ = welded_ring(32)
    qbar = system.initial_state()[0]
    force, _ = system.residual(qbar, 0.0)
    assert np.abs(force).max() < 1e-9 * E * AREA
    static = solve_static(system)
    assert static.ok and np.abs(static.final - system.q_reference).max() < 1e-12
    for kind, value, tolerance in (
        ("normal_force", 0.0, 1e-9),
        ("bending_moment", 0.0, 1e-9),
        ("curvature", 1 / R, 1e-3),  # the cubic interpolation of the arc: measured 5.5e-4
    ):
        probe = Probe("p", kind, top.at(0.3))
        got = evaluate_probe(system, probe, system.q_reference[None, :], None)[0, 0]
        assert got == pytest.approx(value, abs=tolerance)
    deflection = Probe("d", "deflection", top.at(2.0), top.at(0.5))
    c, s = math.cos(0.3), math.sin(0.3)
    turned = system.q_reference.reshape(-1, 2) @ np.array([[c, s], [-s, c]])  # rigid rotation
    for q in (system.q_reference, turned.ravel()):
        assert np.abs(evaluate_probe(system, deflection, q[None, :], None)).max() < 1e-12
    modes = solve_modes(system, modes=7)
    assert np.all(modes.frequencies_hz[:3] == 0.0) and modes.negative_eigenvalues == 0
    exact = ring_omega_squared(np.array([2, 2, 3, 3]), EI, RHO * AREA, R)
    assert np.abs(modes.omega_squared[3:7] / exact - 1).max() < 5e-5


def test_the_fields_of_a_ring_at_rest_are_stress_free_and_its_model_round_trips() -> None:
    """The fields along the beams (every Gauss point of both halves) of the welded ring at rest:
    N = M = 0 and the curvature 1/R; a Result of it rebuilds its model, arcs included, from
    the stored data (load_result's path) with the same reference coordinates."""
    from ancf_runtime.core.fields import compute_fields
    from ancf_runtime.core.serialize import model_from_data, model_to_data

    system, _, _ = welded_ring(32)
    fields = compute_fields(system, system.q_reference[None, :])
    for name, value, tolerance in (
        ("normal_force", 0.0, 1e-9),
        ("bending_moment", 0.0, 1e-9),
        ("curvature", 1 / R, 1e-3),
    ):
        got = fields.gauss[name]
        assert got.shape == (1, 2 * 32 * 2) and np.abs(got - value).max() < tolerance, name
    again = System(model_from_data(model_to_data(system.model)), backend="numpy")
    assert [b.arc for b in again.model.beams] == [b.arc for b in system.model.beams]
    np.testing.assert_array_equal(again.q_reference, system.q_reference)


def test_quarter_circle_cantilever_follows_castigliano() -> None:
    """Clamped at (R, 0), free at (0, R), a small tip force Fx: dx = Fx R^3/EI (3 pi/4 - 2),
    dy = Fx R^3 / (2 EI) for the inextensible arc (the stretch adds 1e-4)."""
    model = Model()
    beam = model.add_beam(
        Beam("arc", (R, 0), (0, R), 16, RHO, E, AREA, SECOND_MOMENT, arc=Arc(radius=R))
    )
    model.add_joint(Joint("clamp", beam.start_point))
    force = 1e-6 * EI / R**2
    model.add_load(Load("force", beam.end_point, (force, 0.0)))
    system = System(model)
    static = solve_static(system)
    assert static.ok
    tip = evaluate_probe(system, Probe("tip", "position", beam.end_point), static.q, None)[-1]
    scale = force * R**3 / EI
    assert (tip[0] - 0.0) / scale == pytest.approx(3 * math.pi / 4 - 2, rel=2e-3)
    assert (tip[1] - R) / scale == pytest.approx(0.5, rel=2e-3)


def test_curved_beams_run_in_the_c_engine_as_in_the_python_loop() -> None:
    """A pinned quarter-circle hook swinging under gravity: the C engine carries the curved
    elements' reference as its extra per-element input and takes the Python loop's steps
    (same tip to round-off); both conserve the energy of the energy-conserving scheme."""
    from ancf_runtime import run_dynamic

    model = Model(gravity=(0.0, -9.81))
    beam = model.add_beam(
        Beam("hook", (R, 0), (0, R), 8, RHO, E, AREA, SECOND_MOMENT, arc=Arc(radius=R))
    )
    model.add_joint(Joint("pin", beam.start_point))
    system = System(model)
    if system.backend != "c":
        pytest.skip("no C compiler: the C engine does not run")
    probes = (Probe("tip", "position", beam.end_point),)
    runs = {}
    for engine in ("c", "python"):
        options = DynamicOptions(
            integrator="energy-conserving", time_step=1e-3, end_time=0.2, engine=engine
        )
        runs[engine] = run_dynamic(system, options, probes)
        assert runs[engine].ok and runs[engine].extra["engine"] == engine
        total = runs[engine].energy["total"]
        assert np.abs(total - total[0]).max() < 1e-6 * runs[engine].energy["kinetic"].max()
    c, python = runs["c"], runs["python"]
    assert c.stats.steps == python.stats.steps
    np.testing.assert_allclose(c.probes["tip"], python.probes["tip"], rtol=0, atol=1e-9 * R)
    assert np.ptp(c.probes["tip"][:, 1]) > 0.01 * R  # it swings


def test_curved_beams_need_a_pointwise_bending_model() -> None:
    model = Model(formulation=Formulation(bending="average-strain"))
    model.add_beam(Beam("a", (R, 0), (0, R), 4, RHO, E, AREA, SECOND_MOMENT, arc=Arc(radius=R)))
    with pytest.raises(ValueError, match="curved: its bending model must be one of exact"):
        System(model)


def test_user_formulations_refuse_curved_beams() -> None:
    """A user formulation measures from a straight reference: a curved beam with one is refused
    before any kernel is generated, naming the beam."""
    file = Path(__file__).parent / "formulations" / "green_lagrange_exact.py"
    model = Model(formulation=Formulation(file=str(file)))
    model.add_beam(Beam("a", (R, 0), (0, R), 4, RHO, E, AREA, SECOND_MOMENT, arc=Arc(radius=R)))
    with pytest.raises(ModelError, match="beam 'a' is curved: user formulations take straight"):
        System(model)


def test_deep_arch_snaps_through_at_the_published_limit_load() -> None:
    """The shipped deep_arch scene (40 elements, max_load_step 0.02 here): the first limit point
    at P R^2/EI = 8.97 of DaDeppo & Schmidt (1975) within 0.5 %. Measured (parabola through the
    samples around the peak): 9.027, 8.979, 8.967, 8.961 at 24, 32, 40, 64 elements (membrane
    locking stiffens coarse meshes). Stable before it, one negative eigenvalue after it, stable
    at the full load on the far branch."""
    result = run_scene(SCENES / "deep_arch.toml", ["solver.max_load_step=0.02"])
    assert result.ok, result.message
    lam = result.time
    first = int(np.argmax(np.diff(lam) < 0))  # the first sample after which the load falls
    limit = 10 * first_limit(lam, result.extra["path_length"])
    assert limit == pytest.approx(DADEPPO_SCHMIDT_LIMIT, rel=5e-3)
    negative = result.extra["negative_eigenvalues"]
    assert np.all(negative[: first - 1] == 0) and negative[first + 1] == 1
    assert lam[-1] == 1.0 and negative[-1] == 0
    crown = result.probes["crown"]
    assert crown[0, 1] == pytest.approx(100.0) and crown[-1, 1] < 0  # it hangs below


BEAM = """
[[beams]]
name = "a"
start = [1.0, 0.0]
end = [-1.0, 0.0]
elements = 4
density = 1000.0
youngs_modulus = 1e9
area = 1e-4
second_moment = 1e-8
"""


@pytest.mark.parametrize(
    ("arc", "extra", "key", "words"),
    [
        ("{ radius = 1.0, through = [0.0, 1.0] }", "", "beams[0].arc", "exactly one of radius"),
        ("{ radius = 0.5 }", "", "beams[0].arc", "shorter than half the chord"),
        ("{ radius = 0.0 }", "", "beams[0].arc.radius", "non-zero"),
        ("{ through = [0.0, 0.0] }", "", "beams[0].arc", "on the line from start to end"),
        ("{ center = [0.0, 0.0] }", "", "beams[0].arc.center", "unknown key 'center'"),
        ("{ through = [1e300, 0.0] }", "", "beams[0].arc", "overflow"),
        ("{ radius = 1e14 }", "", "beams[0].arc", "too flat"),
        ("{ radius = 1.0 }", '[model]\nbending = "linear"\n', "beams[0].arc", "bending model"),
    ],
)
def test_bad_arcs_are_one_line_scene_errors(arc: str, extra: str, key: str, words: str) -> None:
    from ancf_runtime.app.scene import SceneError, build_system, parse_scene

    text = extra + BEAM + f"arc = {arc}\n"
    with pytest.raises(SceneError) as raised:
        build_system(parse_scene(text, "bad.toml"))
    assert raised.value.key == key and words in raised.value.message
    assert "\n" not in str(raised.value)


def test_scene_arcs_by_radius_and_through_agree() -> None:
    """A half circle by radius = 1 and by through = [0, 1]: the same beam (length pi)."""
    from ancf_runtime.app.scene import parse_scene

    by_radius = parse_scene(BEAM + "arc = { radius = 1.0 }\n").model.beams[0]
    through = parse_scene(BEAM + "arc = { through = [0.0, 1.0] }\n").model.beams[0]
    assert by_radius.length == pytest.approx(math.pi) and through.length == pytest.approx(math.pi)
    np.testing.assert_allclose(by_radius.position_at(1.0), through.position_at(1.0), atol=1e-12)
    np.testing.assert_allclose(by_radius.position_at(math.pi / 2), [0.0, 1.0], atol=1e-12)
    clockwise = parse_scene(BEAM + "arc = { radius = -1.0 }\n").model.beams[0]
    np.testing.assert_allclose(clockwise.position_at(math.pi / 2), [0.0, -1.0], atol=1e-12)
