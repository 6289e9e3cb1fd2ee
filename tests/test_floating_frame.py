"""Floating-frame (hybrid coordinate) beam: kernels against SymPy, physics against ANCF.

The two models (`linear`, `stiffened`) must agree with ANCF where they are valid (small
deformation), conserve energy with the energy-conserving integrator, and the linear model's
divergence above its critical spin speed (Kane, Ryan & Banerjee 1987) must be reported as a
failed run, never hidden.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import sympy as sp
from conftest import needs_compiler, relative_error

from ancf_runtime import (
    Beam,
    DynamicOptions,
    Joint,
    Load,
    Model,
    Probe,
    Rotation,
    System,
    run_dynamic,
)
from ancf_runtime import floating_frame as ff
from benchmarks import cases
from benchmarks.cases import KANE
from codegen.symbolic import floating_frame as derivation

BACKENDS = ["numpy", pytest.param("c", marks=needs_compiler)]
TOL = 1e-11


def pendulum(elements: int = 4, scale: float = 1.0, joint: str = "pin") -> tuple[Model, Beam]:
    """The paper's example 1 (E scaled), released from horizontal under gravity; its model."""
    settings = [cases.setting("joints[0].type", joint)]
    system, arm = cases.paper_pendulum(elements, scale, settings=settings)
    return system.model, arm


def spin_up(speed: float, elements: int = 8) -> tuple[Model, Beam]:
    """Kane's beam: L = 10 m, rho A = 1.2 kg/m, EI = 14000 N m^2, spun up over 15 s; its model."""
    system, beam = cases.spin_up_beam(speed, elements)
    return system.model, beam


def tip_deflection(beam: Beam) -> tuple[Probe, ...]:
    return (Probe("u", "deflection", beam.end_point),)


# ------------------------------------------------------------------- kernels against SymPy
def _hermite(length: float, y: np.ndarray) -> tuple[np.ndarray, ...]:
    """N, dN/dx, d2N/dx2 of the 4 Hermite functions [N1, l N2, N3, l N4] at Y = y."""
    n = np.array([1 - 3 * y**2 + 2 * y**3, length * (y - 2 * y**2 + y**3), 3 * y**2 - 2 * y**3])
    n = np.vstack([n, length * (y**3 - y**2)])
    dn = np.array([-6 * y + 6 * y**2, length * (1 - 4 * y + 3 * y**2), 6 * y - 6 * y**2])
    dn = np.vstack([dn, length * (3 * y**2 - 2 * y)]) / length
    ddn = np.array([-6 + 12 * y, length * (-4 + 6 * y), 6 - 12 * y, length * (6 * y - 2)])
    return n, dn, ddn / length**2


def textbook_invariants(variant: str, l, xa, L, rho, A, E, Izz) -> dict[str, np.ndarray]:
    """The invariants from their physical definitions, by 6-point Gauss quadrature (exact).

    mass int mu N N^T, stiffness int EI N''N''^T, coupling int mu x N, gravity int mu N,
    foreshortening int N'N'^T (stiffened; 0 for linear, where u = 0), spin = -mass (linear) or
    int mu (L^2 - x^2)/2 N'N'^T - mass (stiffened), gravity stiffness int mu (L - x) N'N'^T.
    """
    y, w = np.polynomial.legendre.leggauss(6)
    y, w = (y + 1) / 2, l * w / 2
    x = xa + l * y
    n, dn, ddn = _hermite(l, y)
    mu = rho * A

    def gram(weight, a, b):
        return np.einsum("g,ig,jg->ij", w * weight, a, b)

    mass = gram(mu * np.ones_like(x), n, n)
    stretch = gram(np.ones_like(x), dn, dn)
    stiffened = variant == "stiffened"
    return {
        "mass": mass,
        "stiffness": gram(E * Izz * np.ones_like(x), ddn, ddn),
        "spin": (gram(mu * (L**2 - x**2) / 2, dn, dn) if stiffened else 0) - mass,
        "gravity_stiffness": gram(mu * (L - x), dn, dn) if stiffened else 0 * mass,
        "foreshortening": stretch if stiffened else 0 * mass,
        "coupling": n @ (w * mu * x),
        "gravity_modes": n @ (w * mu),
        "rigid": np.array([np.sum(w * mu), np.sum(w * mu * x), np.sum(w * mu * x**2)]),
    }


@pytest.mark.parametrize("variant", derivation.VARIANTS)
def test_element_invariants_rebuild_the_continuum_lagrangian(variant: str) -> None:
    derivation.check_element_invariants(variant, samples=4, seed=11)


def test_foreshortening_by_parts_equals_the_nested_integral() -> None:
    """int_0^L c(x) u(x) dx with u = -1/2 int_0^x w'^2 equals -1/2 int_0^L C(x) w'^2 dx."""
    x, xi, L, omega, g1, mu = sp.symbols("x xi L omega g1 mu", positive=True)
    w = x**2 * (3 * L - x) / L**3  # a static cantilever shape
    u = -sp.integrate(sp.diff(w, x).subs(x, xi) ** 2, (xi, 0, x)) / 2
    c = mu * (omega**2 * x + g1)  # the weight of u in the second-order density
    nested = sp.integrate(c * u, (x, 0, L))
    outboard = sp.integrate(c.subs(x, xi), (xi, x, L))
    by_parts = -sp.integrate(outboard * sp.diff(w, x) ** 2, (x, 0, L)) / 2
    assert sp.simplify(nested - by_parts) == 0
    density = derivation.lagrangian_density("stiffened")
    expected = -outboard.subs({mu: derivation.MU, omega: derivation.OMEGA, g1: derivation.GAMMA[0]})
    expected = expected.subs({L: derivation.BEAM_LENGTH, x: derivation.X})
    assert sp.expand(density.coeff(derivation.W_X, 2) - expected / 2) == 0


def _random_elements(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    length = rng.uniform(0.05, 2.0, n)
    start = rng.uniform(0.0, 5.0, n)
    return {
        "length": length,
        "arc_start": start,
        "beam_length": start + length + rng.uniform(0.0, 3.0, n),
        "density": rng.uniform(500, 8000, n),
        "area": 10 ** rng.uniform(-5, -2, n),
        "youngs_modulus": 10 ** rng.uniform(7, 11, n),
        "second_moment": 10 ** rng.uniform(-11, -6, n),
    }


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("variant", derivation.VARIANTS)
def test_element_kernels_match_their_physical_definitions(variant: str, backend: str) -> None:
    p = _random_elements(6, seed=3)
    kernel = ff.kernel_module(backend).kernels[f"element_{variant}"]
    outputs = {
        name: np.zeros((6, *shape)) for name, role, shape, _ in kernel.signature if role == "output"
    }
    kernel(*p.values(), *outputs.values())
    for name, values in outputs.items():
        expected = [textbook_invariants(variant, *(p[k][i] for k in p))[name] for i in range(6)]
        expected = np.broadcast_to(np.asarray(expected, float), values.shape)
        if np.abs(expected).max() == 0:  # linear: no foreshortening, no gravity stiffening
            assert np.abs(values).max() == 0, name
        else:
            assert relative_error(values, expected) < 1e-12, name


@cache
def modal_reference(n: int):
    """Lagrange's equations of the invariant form with true cos/sin, derived independently."""
    theta, omega = sp.symbols("theta omega", real=True)
    q = sp.Matrix(sp.symbols(f"q_0:{n}", real=True))
    qd = sp.Matrix(sp.symbols(f"qd_0:{n}", real=True))
    X0, Y0, gx, gy, fx, fy, L, m, s0, J0 = sp.symbols("X0 Y0 gx gy fx fy L m s0 J0", real=True)
    w2, c, G, phi = (
        sp.Matrix(sp.symbols(f"{k}_0:{n}", real=True)) for k in ("w2", "c", "G", "phi")
    )

    def sym(name):
        s = sp.symbols(f"{name}_0:{n * n}", real=True)
        return sp.Matrix(n, n, lambda i, j: s[n * min(i, j) + max(i, j)]), s

    Ks, ks = sym("Ks")
    Kg, kg = sym("Kg")
    Kf, kf = sym("Kf")
    A = sp.Matrix([[sp.cos(theta), -sp.sin(theta)], [sp.sin(theta), sp.cos(theta)]])
    gamma = A.T * sp.Matrix([gx, gy])
    T = omega**2 / 2 * (J0 - (q.T * Ks * q)[0]) + omega * (c.T * qd)[0] + (qd.T * qd)[0] / 2
    U = sum(w2[i] * q[i] ** 2 for i in range(n)) / 2
    Ug = -(m * (gx * X0 + gy * Y0) + gamma[0] * s0 + gamma[1] * (G.T * q)[0])
    Ug += gamma[0] * (q.T * Kg * q)[0] / 2
    tip = sp.Matrix([X0, Y0]) + A * sp.Matrix([L - (q.T * Kf * q)[0] / 2, (phi.T * q)[0]])
    x, v = [theta, *q], [omega, *qd]
    lag = T - U - Ug
    mass = sp.Matrix(n + 1, n + 1, lambda i, j: sp.diff(lag, v[i], v[j]))
    Q = [sp.Matrix([fx, fy]).dot(tip.diff(xi)) for xi in x]
    rate = [sp.diff(lag, xi) + Qi for xi, Qi in zip(x, Q, strict=True)]
    rhs = [
        rate[i] - sum(sp.diff(lag, v[i], x[j]) * v[j] for j in range(n + 1)) for i in range(n + 1)
    ]
    args = (theta, *q, omega, *qd, X0, Y0, gx, gy, fx, fy, L, m, s0, J0, *w2, *c, *G, *phi)
    args = (*args, *ks, *kg, *kf)
    z = [*x, *v]
    rhs_jacobian = sp.Matrix(rhs).jacobian(z)
    deflection = [tip[0], tip[1], -(q.T * Kf * q)[0] / 2, (phi.T * q)[0]]
    return sp.lambdify(args, [mass, rhs, rate, [T, U, Ug], deflection, rhs_jacobian], "numpy")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_modal_kernels_match_sympy(n: int, backend: str) -> None:
    rng = np.random.default_rng(n)
    rows = 5
    m = n + 1
    sym_matrix = lambda: (lambda a: (a + a.transpose(0, 2, 1)) / 2)(rng.normal(0, 1, (rows, n, n)))  # noqa: E731
    inputs = {
        "state": rng.normal(0, 0.5, (rows, m)),
        "rate": rng.normal(0, 1.0, (rows, m)),
        "root": rng.normal(0, 1, (rows, 2)),
        "loads": rng.normal(0, 5, (rows, 4)),
        "beam_length": rng.uniform(0.5, 10, rows),
        "rigid": rng.uniform(1, 10, (rows, 3)) * [1, 1, 10],
        "frequencies_squared": rng.uniform(1, 100, (rows, n)),
        "coupling": rng.normal(0, 0.5, (rows, n)),
        "gravity_modes": rng.normal(0, 1, (rows, n)),
        "tip_modes": rng.normal(0, 1, (rows, n)),
        "spin": sym_matrix().reshape(rows, n * n),
        "gravity_stiffness": sym_matrix().reshape(rows, n * n),
        "foreshortening": sym_matrix().reshape(rows, n * n),
    }
    inputs["direction"] = np.c_[np.cos(inputs["state"][:, 0]), np.sin(inputs["state"][:, 0])]
    kernel = ff.kernel_module(backend).kernels[f"modal_{n}"]
    arrays = {}
    for name, role, shape, _ in kernel.signature:
        arrays[name] = (
            np.ascontiguousarray(inputs[name]) if role == "input" else np.zeros((rows, *shape))
        )
    kernel(*arrays.values())
    reference = modal_reference(n)
    for i in range(rows):
        p = {k: np.atleast_1d(v[i]) for k, v in inputs.items()}
        args = (
            *p["state"],
            *p["rate"],
            *p["root"],
            *p["loads"],
            *p["beam_length"],
            *p["rigid"][[0, 1, 2]],
        )
        args = (
            *args,
            *p["frequencies_squared"],
            *p["coupling"],
            *p["gravity_modes"],
            *p["tip_modes"],
        )
        args = (*args, *p["spin"], *p["gravity_stiffness"], *p["foreshortening"])
        mass, rhs, rate, energy, tip, rhs_jacobian = reference(*args)
        mass, rhs = np.asarray(mass, float), np.ravel(np.asarray(rhs, float))
        acceleration = np.linalg.solve(mass, rhs)
        # d(M^-1 rhs)/dz = M^-1 (d rhs/dz - dM/dz a); M depends on z only via J(q) = M_00
        dmass = np.zeros((2 * m, m, m))
        dmass[1:m, 0, 0] = -2 * p["spin"].reshape(n, n) @ p["state"][1:]
        rhs_jacobian = np.asarray(rhs_jacobian, float)
        acc_jacobian = np.linalg.solve(
            mass, rhs_jacobian - np.einsum("kij,j->ik", dmass, acceleration)
        )
        got = {k: arrays[k][i] for k in arrays}
        assert relative_error(got["mass"][None], mass[None]) < TOL
        assert relative_error(got["rhs"][None], rhs[None]) < TOL
        assert relative_error(got["acceleration"][None], acceleration[None]) < 1e-9
        assert relative_error(got["momentum_rate"][None], np.ravel(rate)[None]) < TOL
        assert relative_error(got["energy"][None], np.ravel(energy)[None]) < TOL
        assert relative_error(got["tip"][None], np.ravel(tip)[None]) < TOL
        assert relative_error(got["jacobian"][1][None], rhs_jacobian[None]) < TOL
        assert relative_error(got["jacobian"][0][None], acc_jacobian[None]) < 1e-8


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("variant", derivation.VARIANTS)
def test_absolute_node_kernels_match_the_kinematics(variant: str, backend: str) -> None:
    t = sp.Symbol("t", real=True)
    theta, u, w, slope = (sp.Function(k)(t) for k in ("theta", "u", "w", "slope"))
    s, X0, Y0 = sp.symbols("s X0 Y0", real=True)
    A = sp.Matrix([[sp.cos(theta), -sp.sin(theta)], [sp.sin(theta), sp.cos(theta)]])
    axial = 0 if variant == "linear" else u
    axial_rate = 0 if variant == "linear" else -(slope**2) / 2  # inextensible to O(w'^2)
    r = sp.Matrix([X0, Y0]) + A * sp.Matrix([s + axial, w])
    tangent = A * sp.Matrix([1 + axial_rate, slope])
    values = [*r, *tangent, *r.diff(t), *tangent.diff(t)]
    plain = sp.symbols("th u w sl thd ud wd sld", real=True)
    functions = (theta, u, w, slope)
    replace = {f.diff(t): plain[4 + k] for k, f in enumerate(functions)}
    replace.update({f: plain[k] for k, f in enumerate(functions)})
    reference = sp.lambdify((*plain, s, X0, Y0), [v.subs(replace) for v in values], "numpy")
    rng = np.random.default_rng(5)
    rows = 7
    th, ud, wd, sld, thd = (rng.normal(0, 1, rows) for _ in range(5))
    sv, uv, wv, slv, x0, y0 = (rng.normal(0, 1, rows) for _ in range(6))
    frame = np.c_[np.cos(th), np.sin(th), thd, x0, y0]
    node, node_rate = np.c_[sv, uv, wv, slv], np.c_[ud, wd, sld]
    coordinates, rates = np.zeros((rows, 4)), np.zeros((rows, 4))
    ff.kernel_module(backend).kernels[f"absolute_node_{variant}"](
        frame, node, node_rate, coordinates, rates
    )
    expected = [
        reference(th[i], uv[i], wv[i], slv[i], thd[i], ud[i], wd[i], sld[i], sv[i], x0[i], y0[i])
        for i in range(rows)
    ]
    assert relative_error(np.c_[coordinates, rates], np.asarray(expected, float)) < TOL


@needs_compiler
def test_numpy_and_c_floating_frame_kernels_agree() -> None:
    rng = np.random.default_rng(9)
    modules = [ff.kernel_module(b) for b in ("numpy", "c")]
    for name, kernel in modules[0].kernels.items():
        inputs = [
            rng.uniform(0.5, 2.0, (4, *shape)) if role == "input" else None
            for _, role, shape, _ in kernel.signature
        ]
        results = []
        for module in modules:
            arrays = [
                a.copy() if a is not None else np.full((4, *shape), np.nan)
                for a, (_, _, shape, _) in zip(inputs, kernel.signature, strict=True)
            ]
            module.kernels[name](*arrays)
            results.append(
                [a for a, s in zip(arrays, kernel.signature, strict=True) if s[1] == "output"]
            )
        for numpy_out, c_out in zip(*results, strict=True):
            assert np.all(np.isfinite(c_out)), name
            assert relative_error(c_out, numpy_out) < 1e-12, name


# ------------------------------------------------------------------- the reduced model
def test_modes_are_the_euler_bernoulli_modes() -> None:
    """Clamped-free (clamp) and pinned-free (pin) frequencies; pinned modes do not couple."""
    root = np.sqrt(KANE.youngs_modulus * KANE.second_moment / (1.2 * 10.0**4))
    model, _ = spin_up(1.0)
    clamped = ff.FloatingFrameBeam(model, modes=3, fe_elements=32)
    np.testing.assert_allclose(
        clamped.modal.frequencies,
        np.array([1.8751041, 4.6940911, 7.8547574]) ** 2 * root,
        rtol=2e-5,  # FE error of mode 3 with 32 Hermite elements: 3e-6 (16: 4e-5)
    )
    assert clamped.critical_speed == pytest.approx(1.8751041**2 * root, rel=1e-6)  # 3.80 rad/s
    assert ff.FloatingFrameBeam(model, modes=3, stiffening=True).critical_speed == np.inf
    model.joints[0] = Joint("pin", model.beams[0].start_point)
    pinned = ff.FloatingFrameBeam(model, modes=3, fe_elements=32)
    np.testing.assert_allclose(
        pinned.modal.frequencies,
        np.array([3.9266023, 7.0685828, 10.2101761]) ** 2 * root,
        rtol=2e-5,
    )
    assert np.abs(pinned.modal.coupling).max() < 1e-10 * pinned.modal.rigid[2]


# ------------------------------------------------------------------- against ANCF
@cache
def ancf_reference(joint: str):
    """ANCF with 16 elements, trapezoidal (rho_inf = 1) at 1e-4 s: the stiff beam over 1 s."""
    model, arm = pendulum(16, scale=100.0, joint=joint)
    options = DynamicOptions(time_step=1e-4, end_time=1.0, spectral_radius=1.0, every=10)
    return run_dynamic(System(model), options, tip_deflection(arm))


def _errors(joint: str, stiffening: bool, modes: int, window: float = 1.0) -> float:
    """max |u2 - u2_ANCF| / max |u2_ANCF| over [0, window]."""
    reference = ancf_reference(joint)
    model, arm = pendulum(4, scale=100.0, joint=joint)
    options = DynamicOptions(integrator="rk4", time_step=1e-4, end_time=window, every=10)
    result = ff.simulate(
        model, modes=modes, stiffening=stiffening, options=options, probes=tip_deflection(arm)
    )
    assert result.ok, result.message
    ours, theirs = result.probes["u"][:, 1], reference.probes["u"][: len(result.t), 1]
    np.testing.assert_allclose(result.t, reference.t[: len(result.t)], atol=1e-9)
    return float(np.abs(ours - theirs).max() / np.abs(reference.probes["u"][:, 1]).max())


@pytest.mark.parametrize("stiffening", [False, True])
def test_cantilever_both_models_match_ancf_to_the_truncation_error(stiffening: bool) -> None:
    """A stiff clamped cantilever under transverse gravity: no stiffening is involved, so both
    models are the same small-deformation model and converge to ANCF with the modes
    (measured: 1.1e-3 with 2 modes, 5e-4 with 3; the ANCF mesh error is 2e-4)."""
    two, three = _errors("clamp", stiffening, 2), _errors("clamp", stiffening, 3)
    assert three < two < 3e-3
    assert three < 1.5e-3


def test_stiff_pendulum_agrees_with_ancf() -> None:
    """The paper's pendulum with E x 100 (max |u2| = 2 mm). Measured errors relative to the
    peak: stiffened 2.1 % (3 modes) and 1.8 % (4) over 1 s; linear 1.2 % over the first 0.25 s,
    12 % over 1 s: it lacks the centrifugal and gravity stiffening, (theta'/omega_1)^2 ~ 1 % of
    the stiffness, whose phase error grows with every vibration cycle."""
    assert _errors("pin", True, 4) < _errors("pin", True, 2) < 0.05
    assert _errors("pin", True, 4) < 0.03
    assert _errors("pin", False, 3, window=0.25) < 0.02
    assert 0.06 < _errors("pin", False, 3) < 0.2


@cache
def spin_up_runs(speed: float):
    model, beam = spin_up(speed)
    probes = tip_deflection(beam)
    ancf = run_dynamic(
        System(model),
        DynamicOptions(time_step=5e-3, end_time=20.0, spectral_radius=0.8, every=2),
        probes,
    )
    options = DynamicOptions(integrator="energy-conserving", time_step=1e-2, end_time=20.0)
    models = {
        v: ff.simulate(model, modes=3, stiffening=v == "stiffened", options=options, probes=probes)
        for v in ff.VARIANTS
    }
    return ancf, models


def test_spin_up_linear_model_divergence_is_reported() -> None:
    """Kane's beam spun up to 10 rad/s: the linear model passes its critical speed 3.80 rad/s
    at 6.6 s and is stopped as failed once |u2| exceeds the beam length (measured at 7.06 s);
    nothing beyond the limit is kept, so the last sample is the last accepted one, just below
    it (measured 9.95 m); the stiffened model stays bounded and agrees with ANCF (2.3 mm of
    0.86 m)."""
    ancf, models = spin_up_runs(10.0)
    linear, stiffened = models["linear"], models["stiffened"]
    assert ancf.ok and stiffened.ok
    assert linear.status == "failed"
    assert "critical speed 3.798 rad/s" in linear.message and "stiffening = true" in linear.message
    assert 6.5 < linear.extra["first_supercritical_time"] < 6.7
    assert 6.6 < linear.t[-1] < 8.0
    assert 9.0 < np.abs(linear.probes["u"][-1, 1]) <= 10.0
    peak = np.abs(ancf.probes["u"][:, 1]).max()
    assert 0.8 < peak < 0.9
    np.testing.assert_allclose(stiffened.t, ancf.t, atol=1e-9)
    assert np.abs(stiffened.probes["u"][:, 1] - ancf.probes["u"][:, 1]).max() < 0.01 * peak


def test_subcritical_spin_up_is_not_flagged() -> None:
    """At 2 rad/s (below 3.80) neither model fails; the linear one overestimates the peak by
    11 % (no stiffening), the stiffened one matches ANCF (measured 3e-5 m of 0.21 m)."""
    ancf, models = spin_up_runs(2.0)
    assert all(r.ok for r in models.values())
    peak = np.abs(ancf.probes["u"][:, 1]).max()
    linear_peak = np.abs(models["linear"].probes["u"][:, 1]).max()
    assert 1.05 < linear_peak / peak < 1.2
    stiffened = models["stiffened"].probes["u"][:, 1]
    assert np.abs(stiffened - ancf.probes["u"][:, 1]).max() < 1e-3 * peak


def test_divergence_is_reported_by_every_integrator() -> None:
    model, beam = spin_up(10.0)
    for integrator in ("generalized-alpha", "rk4", "adaptive-explicit"):
        options = DynamicOptions(
            integrator=integrator, time_step=5e-3, end_time=12.0, tolerance=1e-6
        )
        result = ff.simulate(model, modes=2, options=options, probes=tip_deflection(beam))
        assert result.status == "failed", integrator
        assert "diverged" in result.message and "critical speed" in result.message, integrator
        assert 6.6 < result.t[-1] < 9.0, integrator


def test_linear_model_ending_above_its_critical_speed_fails() -> None:
    """A constant spin just above critical: the deflection grows but stays below the length
    by the end; the run is still failed, as the linear model's solution grows without bound."""
    model, beam = spin_up(4.0)
    model.joints[0] = Joint("clamp", beam.start_point, rotation=Rotation("constant", 4.0))
    options = DynamicOptions(integrator="energy-conserving", time_step=1e-2, end_time=2.0)
    result = ff.simulate(model, modes=2, options=options, probes=tip_deflection(beam))
    assert result.status == "failed"
    assert "ends above its critical speed" in result.message


# ------------------------------------------------------------------- energy
@pytest.mark.parametrize("stiffening", [False, True])
def test_energy_conserving_integrator_keeps_the_pendulum_energy_at_zero(stiffening: bool) -> None:
    """T + U + U_g = 0 for the paper's pendulum (E = 68.95 GPa, 2 s): the discrete gradient
    conserves it to the Newton tolerance (measured 4.3e-10 J; T reaches 110 J)."""
    model, arm = pendulum()
    options = DynamicOptions(
        integrator="energy-conserving", time_step=1e-3, end_time=2.0, tolerance=1e-10
    )
    result = ff.simulate(
        model, modes=3, stiffening=stiffening, options=options, probes=tip_deflection(arm)
    )
    assert result.ok, result.message
    assert result.energy["kinetic"].max() > 50.0
    assert np.abs(result.energy["total"]).max() < 1e-8
    gen_alpha = ff.simulate(
        model, modes=3, stiffening=stiffening, options=DynamicOptions(time_step=1e-3, end_time=2.0)
    )
    assert np.abs(gen_alpha.energy["total"]).max() > 1e3 * np.abs(result.energy["total"]).max()


def test_energy_conserving_keeps_jacobis_integral_at_constant_spin() -> None:
    """Spun up to 3 rad/s in 1 s, then constant: from then on the energy in the rotating
    frame, T - theta' p_theta + U (Jacobi's integral), is conserved while the beam vibrates."""
    model, beam = spin_up(3.0)
    model.joints[0] = Joint("clamp", beam.start_point, rotation=Rotation("spin-up", 3.0, 1.0))
    options = DynamicOptions(
        integrator="energy-conserving", time_step=1e-2, end_time=6.0, tolerance=1e-10
    )
    result = ff.simulate(model, modes=3, stiffening=True, options=options)
    assert result.ok
    frame = ff.FloatingFrameBeam(model, modes=3, stiffening=True)
    x, v = result.extra["modal_state"], result.extra["modal_rate"]
    out = frame.evaluate_samples(result.t, x, v)
    momentum = np.einsum("sij,sj->si", out["mass"], v)
    jacobi = out["energy"].sum(axis=1) - v[:, 0] * momentum[:, 0]
    spinning = result.t >= 1.0 - 1e-9
    assert np.ptp(out["energy"][spinning, 1]) > 0.5  # it does vibrate (U swings by > 0.5 J)
    assert np.ptp(jacobi[spinning]) < 1e-9 * np.abs(out["energy"][spinning]).max()


# ------------------------------------------------------------------- integrators, results
def test_the_integrators_agree() -> None:
    model, arm = pendulum(scale=100.0)
    results = {}
    for integrator in ff.INTEGRATORS:
        options = DynamicOptions(
            integrator=integrator,
            time_step=2e-4,
            end_time=0.1,
            tolerance=1e-9,
            spectral_radius=1.0,
            every=5,
        )
        results[integrator] = ff.simulate(
            model, modes=2, stiffening=True, options=options, probes=tip_deflection(arm)
        )
    reference = results["adaptive-explicit"].probes["u"][:, 1]
    peak = np.abs(reference).max()
    for integrator, result in results.items():
        assert result.ok, (integrator, result.message)
        assert np.abs(result.probes["u"][:, 1] - reference).max() < 5e-3 * peak, integrator


def test_rk4_refuses_a_step_above_its_stability_limit() -> None:
    model, _ = pendulum(scale=100.0)
    result = ff.simulate(model, modes=3, options=DynamicOptions(integrator="rk4", time_step=5e-3))
    assert result.status == "failed"
    assert "stability limit" in result.message and len(result.t) == 1


def test_result_is_ancf_compatible() -> None:
    """The states map to absolute nodal coordinates of the FE mesh: ANCF probes work, the
    deflection probe of a clamp equals the modal [u1, u2], the energies are the model's."""
    model, beam = spin_up(2.0)
    probes = (
        Probe("u", "deflection", beam.end_point),
        Probe("tip", "position", beam.end_point),
        Probe("v", "velocity", beam.end_point),
        Probe("angle", "slope_angle", beam.start_point),
        Probe("moment", "bending_moment", beam.at(0.3)),
    )
    options = DynamicOptions(integrator="rk4", time_step=1e-2, end_time=3.0, every=10)
    result = ff.simulate(model, modes=3, stiffening=True, options=options, probes=probes)
    assert result.ok
    frame = ff.FloatingFrameBeam(model, modes=3, stiffening=True)
    out = frame.evaluate_samples(result.t, result.extra["modal_state"], result.extra["modal_rate"])
    np.testing.assert_allclose(result.probes["u"], out["tip"][:, 2:], atol=1e-12)
    np.testing.assert_allclose(result.probes["tip"], out["tip"][:, :2], atol=1e-12)
    theta = np.array([frame.drive(t)[0] for t in result.t])
    np.testing.assert_allclose(result.probes["angle"][:, 0], theta, atol=1e-12)
    assert set(result.energy) == {"kinetic", "axial", "bending", "gravity", "external", "total"}
    assert result.system.n_elements == frame.fe_elements
    assert result.q.shape == (len(result.t), result.system.n_full)
    assert "modal_state" in result.arrays() and "probe_u" in result.arrays()
    # kinetic energy of the map agrees with the model's (the map is exact at the nodes)
    from ancf_runtime.core.probes import energies

    mapped = energies(result.system, result.q, result.qd)["kinetic"]
    np.testing.assert_allclose(mapped, result.energy["kinetic"], rtol=1e-3)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda m, b: m.add_beam(KANE.beam("b2", (10, 0), (20, 0), 2)), "one beam"),
        (lambda m, b: m.add_load(Load("moment", b.end_point, 1.0)), "point forces at the free end"),
        (
            lambda m, b: m.add_load(Load("force", b.at(5.0), (0.0, 1.0))),
            "point forces at the free end",
        ),
        (lambda m, b: m.joints.append(Joint("pin", b.end_point)), "exactly one pin or clamp"),
        (lambda m, b: setattr(m, "initial_angular_velocity", 1.0), "needs a pin"),
    ],
)
def test_unsupported_scenes_raise_clear_errors(edit, message: str) -> None:
    model, beam = spin_up(2.0)
    edit(model, beam)
    with pytest.raises(ValueError, match=message):
        ff.simulate(model, options=DynamicOptions(end_time=0.1))


def test_unsupported_joints_probes_and_options_raise() -> None:
    model = Model()
    a = model.add_beam(KANE.beam("a", (0, 0), (1, 0), 2))
    b = model.add_beam(KANE.beam("b", (1, 0), (2, 0), 2))
    model.add_joint(Joint("pin", a.start_point))
    model.add_joint(Joint("revolute", a.end_point, b.start_point))
    with pytest.raises(ValueError, match="one beam"):
        ff.check_supported(model)
    model, beam = spin_up(2.0)
    with pytest.raises(ValueError, match="inextensible"):
        ff.check_supported(model, probes=(Probe("n", "normal_force", beam.at(1.0)),))
    with pytest.raises(ValueError, match="frame"):
        ff.check_supported(model, probes=(Probe("d", "deflection", beam.end_point, beam.at(2.0)),))
    with pytest.raises(ValueError, match="modes must be 1 to 6"):
        ff.simulate(model, modes=7)
    model.joints[0] = Joint("clamp", beam.end_point)
    with pytest.raises(ValueError, match="swap the beam's start and end"):
        ff.check_supported(model)


def test_floating_frame_runs_without_sympy() -> None:
    """The runtime uses only the shipped generated kernels (numpy and scipy)."""
    from test_runtime_without_sympy import _run

    result = _run(
        """
        import sys
        from ancf_runtime import DynamicOptions, load_scene
        from ancf_runtime import floating_frame as ff
        model = load_scene("scenes/paper_pendulum.toml").model
        for backend in ("numpy", "auto"):
            options = DynamicOptions(integrator="rk4", time_step=1e-3, end_time=0.02)
            result = ff.simulate(model, modes=2, stiffening=True, options=options, backend=backend)
            assert result.ok, result.message
        assert "sympy" not in sys.modules
        print("ok")
        """
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"
