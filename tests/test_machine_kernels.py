"""The machine kernels (damping, bodies, follower and distributed loads, servos): Jacobians
against finite differences, forces against energies, their physics in closed form, NumPy
against C."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler, random_elements, relative_error

from ancf_runtime import kernels
from codegen import registry

N = 6
RNG = np.random.default_rng(7)


@pytest.fixture(autouse=True)
def _same_random_states():
    """Every test draws the same states, whatever ran before it."""
    global RNG
    RNG = np.random.default_rng(7)


def _fd(function, x: np.ndarray, step: float | np.ndarray = 1e-6) -> np.ndarray:
    """d function(x)/dx row by row (4th-order central differences), shaped (n, out, in)."""
    step = np.broadcast_to(np.asarray(step, float), (len(x),))
    columns = []
    for k in range(x.shape[1]):
        h = np.zeros_like(x)
        h[:, k] = step
        values = [function(np.ascontiguousarray(x + c * h)) for c in (2, 1, -1, -2)]
        columns.append(
            (-values[0] + 8 * values[1] - 8 * values[2] + values[3]) / (12 * step[:, None])
        )
    return np.stack(columns, axis=-1)


@pytest.fixture(scope="module", params=["numpy", "c"])
def machines(request):
    if request.param == "c":
        from conftest import has_compiler

        if not has_compiler():
            pytest.skip("no C compiler")
    return kernels.load_machines(request.param)


def _state():
    p = random_elements(N, seed=11, amplitude=0.2)
    return p, RNG.normal(0, 1, (N, 8)), RNG.normal(0, 1, (N, 8))


def test_follower_and_local_line_load_jacobians(machines) -> None:
    p, _, _ = _state()
    ft, fn = RNG.normal(0, 1, N), RNG.normal(0, 1, N)

    def follower(e):
        out = np.zeros((N, 8))
        machines.follower_force(e, p["position"], p["length"], ft, fn, out, None)
        return out

    def local(e):
        out = np.zeros((N, 8))
        machines.distributed_local_force(e, p["length"], ft, fn, out, None)
        return out

    for kernel, function in (
        (machines.follower_force, follower),
        (machines.distributed_local_force, local),
    ):
        jacobian = np.zeros((N, 8, 8))
        args = (p["position"], p["length"]) if kernel is machines.follower_force else (p["length"],)
        kernel(p["e"], *args, ft, fn, np.zeros((N, 8)), jacobian)
        assert relative_error(jacobian, _fd(function, p["e"], 1e-4 * p["length"])) < 1e-7


def test_a_follower_force_turns_with_the_slope(machines) -> None:
    """At a point with unit tangent t, S^T F with F = Ft t + Fn n: the resultant is F."""
    angle = 0.7
    t = np.array([np.cos(angle), np.sin(angle)])
    e = np.array([[0, 0, *t, *(0.5 * t), *t]], dtype=float)
    out = np.zeros((1, 8))
    machines.follower_force(
        e, np.array([1.0]), np.array([0.5]), np.array([2.0]), np.array([3.0]), out, None
    )
    n = np.array([-t[1], t[0]])
    np.testing.assert_allclose(out[0, 4:6], 2.0 * t + 3.0 * n, atol=1e-14)
    np.testing.assert_allclose(out[0, [0, 1, 2, 3, 6, 7]], 0.0, atol=1e-14)


def test_distributed_loads_resultant(machines) -> None:
    """A global load q over an element of length l has the resultant q l; a local one on a
    straight element along t has (qt t + qn n) l, and its moment about the start too."""
    length = np.array([0.8])
    out = np.zeros((1, 8))
    machines.distributed_force(length, np.array([3.0]), np.array([-2.0]), out)
    np.testing.assert_allclose(out[0, [0, 4]].sum(), 3.0 * 0.8)
    np.testing.assert_allclose(out[0, [1, 5]].sum(), -2.0 * 0.8)
    t = np.array([0.6, 0.8])
    e = np.array([[1.0, 2.0, *t, 1.0 + 0.8 * t[0], 2.0 + 0.8 * t[1], *t]])
    machines.distributed_local_force(e, length, np.array([3.0]), np.array([-2.0]), out, None)
    resultant = (3.0 * t - 2.0 * np.array([-t[1], t[0]])) * 0.8
    np.testing.assert_allclose(out[0, [0, 4]].sum(), resultant[0], atol=1e-14)
    np.testing.assert_allclose(out[0, [1, 5]].sum(), resultant[1], atol=1e-14)


def _body_parameters():
    return (
        RNG.uniform(0.5, 2.0, N),
        RNG.uniform(0.0, 0.1, N),
        RNG.normal(0, 0.2, N),
        RNG.normal(0, 0.2, N),
    )


def test_body_inertia_jacobians_and_energy(machines) -> None:
    p, ed, edd = _state()
    mass, inertia, ot, on = _body_parameters()
    alpha = RNG.uniform(0, 2, N)
    args = (p["position"], p["length"], mass, inertia, ot, on, alpha)

    def force(e, ed, edd):
        out = np.zeros((N, 8))
        machines.body_inertia(e, ed, edd, *args, out, None, None, None)
        return out

    m, c, k = (np.zeros((N, 8, 8)) for _ in range(3))
    machines.body_inertia(p["e"], ed, edd, *args, np.zeros((N, 8)), m, c, k)
    assert relative_error(m, _fd(lambda x: force(p["e"], ed, x), edd)) < 1e-8
    assert relative_error(c, _fd(lambda x: force(p["e"], x, edd), ed)) < 1e-7
    assert relative_error(k, _fd(lambda x: force(x, ed, edd), p["e"], 1e-5 * p["length"])) < 1e-6
    np.testing.assert_allclose(m, np.swapaxes(m, 1, 2), rtol=1e-13, atol=0)
    energy = np.zeros((N, 5))
    g = (np.full(N, 0.5), np.full(N, -9.81))
    machines.body_energy(p["e"], ed, p["position"], p["length"], mass, inertia, ot, on, *g, energy)
    np.testing.assert_allclose(energy[:, 0], 0.5 * np.einsum("bi,bij,bj->b", ed, m, ed), rtol=1e-12)


def test_the_inertia_force_is_lagrange_s_equations_of_the_kinetic_energy(machines) -> None:
    """Q = d/dt dT/de' - dT/de: along a trajectory e(t) = e0 + e1 t + e2 t^2 / 2."""
    p, ed, edd = _state()
    mass, inertia, ot, on = _body_parameters()
    zero, g = np.zeros(N), (np.zeros(N), np.zeros(N))
    args = (p["position"], p["length"], mass, inertia, ot, on)

    def kinetic(e):
        out = np.zeros((N, 5))
        machines.body_energy(e, ed, *args, *g, out)
        return out[:, :1]

    def momentum(t):  # dT/de' = M(e) e' along the trajectory
        e, v = p["e"] + t * ed + t * t / 2 * edd, ed + t * edd
        m = np.zeros((N, 8, 8))
        machines.body_inertia(e, v, edd, *args, zero, np.zeros((N, 8)), m, None, None)
        return np.einsum("bij,bj->bi", m, v)

    h = 1e-3
    rate = (-momentum(2 * h) + 8 * momentum(h) - 8 * momentum(-h) + momentum(-2 * h)) / (12 * h)
    lagrange = rate - _fd(kinetic, p["e"], 1e-5 * p["length"])[:, 0, :]
    force = np.zeros((N, 8))
    machines.body_inertia(p["e"], ed, edd, *args, zero, force, None, None, None)
    assert relative_error(force, lagrange) < 3e-5  # the finite differences in t and e


def test_a_point_mass_has_the_constant_mass_matrix_m_s_t_s(machines) -> None:
    p, ed, edd = _state()
    mass = RNG.uniform(0.5, 2.0, N)
    zero = np.zeros(N)
    m = np.zeros((N, 8, 8))
    machines.body_inertia(
        p["e"],
        ed,
        edd,
        p["position"],
        p["length"],
        mass,
        zero,
        zero,
        zero,
        zero,
        np.zeros((N, 8)),
        m,
        None,
        None,
    )
    common = kernels.load_common("numpy")
    state = np.zeros((8, 4))
    for b in range(N):
        common.point_state(
            np.eye(8), np.full(8, p["position"][b]), np.full(8, p["length"][b]), state
        )
        s = state[:, :2].T
        np.testing.assert_allclose(m[b], mass[b] * s.T @ s, atol=1e-12 * mass[b])


def test_body_gravity_is_minus_the_gradient_of_its_potential(machines) -> None:
    p, ed, _ = _state()
    mass, inertia, ot, on = _body_parameters()
    g = (np.full(N, 0.5), np.full(N, -9.81))

    def potential(e):
        out = np.zeros((N, 5))
        machines.body_energy(e, ed, p["position"], p["length"], mass, inertia, ot, on, *g, out)
        return out[:, 1:2]

    def force(e):
        out = np.zeros((N, 8))
        machines.body_gravity(e, p["position"], p["length"], mass, ot, on, *g, out, None)
        return out

    q, k = np.zeros((N, 8)), np.zeros((N, 8, 8))
    machines.body_gravity(p["e"], p["position"], p["length"], mass, ot, on, *g, q, k)
    assert relative_error(q, -_fd(potential, p["e"])[:, 0, :]) < 1e-8
    assert relative_error(k, _fd(force, p["e"])) < 1e-7


def test_servo_jacobians(machines) -> None:
    a, ed_a, _ = _state()
    b, ed_b, _ = _state()
    b = random_elements(N, seed=12, amplitude=0.2)
    k, c = RNG.uniform(1, 2, N), RNG.uniform(0, 1, N)
    angle, rate = RNG.normal(0, 0.5, N), RNG.normal(0, 1, N)

    def force(x, xd):
        out, state = np.zeros((N, 16)), np.zeros((N, 2))
        machines.servo(
            np.ascontiguousarray(x[:, :8]),
            np.ascontiguousarray(xd[:, :8]),
            a["position"],
            a["length"],
            np.ascontiguousarray(x[:, 8:]),
            np.ascontiguousarray(xd[:, 8:]),
            b["position"],
            b["length"],
            k,
            c,
            angle,
            rate,
            out,
            state,
            None,
            None,
        )
        return out

    x, xd = np.c_[a["e"], b["e"]], np.c_[ed_a, ed_b]
    damping, stiffness = np.zeros((N, 16, 16)), np.zeros((N, 16, 16))
    machines.servo(
        a["e"],
        ed_a,
        a["position"],
        a["length"],
        b["e"],
        ed_b,
        b["position"],
        b["length"],
        k,
        c,
        angle,
        rate,
        np.zeros((N, 16)),
        np.zeros((N, 2)),
        damping,
        stiffness,
    )
    assert relative_error(damping, _fd(lambda z: force(x, z), xd)) < 1e-7
    assert relative_error(stiffness, _fd(lambda z: force(z, xd), x, 1e-5)) < 1e-6


@pytest.mark.parametrize("variant", registry.STANDARD_VARIANTS, ids=lambda v: v.module_name)
def test_damping_force_jacobians(variant) -> None:
    module = kernels.load_damping(variant.axial, variant.bending, variant.quadrature, "numpy")
    p, ed, _ = _state()
    times = (RNG.uniform(0, 1e-2, N), RNG.uniform(0, 1e-2, N))
    params = (p["length"], p["youngs_modulus"], p["area"], p["second_moment"], *times)

    def force(e, v):
        out = np.zeros((N, 8))
        module.damping_force(e, v, *params, out, None, None)
        return out

    c, k = np.zeros((N, 8, 8)), np.zeros((N, 8, 8))
    module.damping_force(p["e"], ed, *params, np.zeros((N, 8)), c, k)
    assert relative_error(c, _fd(lambda x: force(p["e"], x), ed)) < 1e-8
    assert relative_error(k, _fd(lambda x: force(x, ed), p["e"], 1e-5 * p["length"])) < 1e-6
    np.testing.assert_allclose(c, np.swapaxes(c, 1, 2), rtol=1e-12, atol=0)
    only_k = np.zeros((N, 8, 8))  # each optional output is complete on its own
    module.damping_force(p["e"], ed, *params, np.zeros((N, 8)), None, only_k)
    np.testing.assert_array_equal(only_k, k)


@pytest.mark.parametrize("variant", registry.STANDARD_VARIANTS, ids=lambda v: v.module_name)
def test_damping_is_objective_and_linearizes_to_tau_times_the_stiffness(variant) -> None:
    """A rigid rotation of any shape dissipates nothing; about a straight element the damping
    matrix is tau_a K_axial + tau_b K_bending (the elastic Jacobian with E scaled per part)."""
    module = kernels.load_damping(variant.axial, variant.bending, variant.quadrature, "numpy")
    elastic = kernels.load_variant(variant.axial, variant.bending, variant.quadrature, "numpy")
    p, _, _ = _state()
    params = (p["length"], p["youngs_modulus"], p["area"], p["second_moment"])
    spin = np.zeros((N, 8))  # e' = omega J e: a rigid rotation about the origin
    spin[:, 0::2], spin[:, 1::2] = -p["e"][:, 1::2], p["e"][:, 0::2]
    force = np.zeros((N, 8))
    module.damping_force(
        p["e"], spin, *params, np.full(N, 1e-2), np.full(N, 1e-2), force, None, None
    )
    assert np.abs(force).max() < 1e-9 * np.abs(p["youngs_modulus"] * p["area"]).max()
    length = p["length"]
    straight = np.zeros((N, 8))
    straight[:, 2], straight[:, 4], straight[:, 6] = 1.0, length, 1.0
    tau = 5e-3
    # the element-level bending models also stiffen r''_x; their damping (the exact curvature's)
    # does not: compare bending on the transverse coordinates there
    transverse = [1, 3, 5, 7] if not variant.bending_is_pointwise else list(range(8))
    for axial, bending, rows in ((tau, 0.0, list(range(8))), (0.0, tau, transverse)):
        c = np.zeros((N, 8, 8))
        module.damping_force(
            straight,
            np.zeros((N, 8)),
            *params,
            np.full(N, axial),
            np.full(N, bending),
            np.zeros((N, 8)),
            c,
            None,
        )
        k = np.zeros((N, 8, 8))
        part_area = p["area"] if axial else np.full(N, 1e-300)
        part_inertia = p["second_moment"] if bending else np.full(N, 1e-300)
        elastic.elastic_force(
            straight, length, p["youngs_modulus"], part_area, part_inertia, np.zeros((N, 8)), k
        )
        block = np.ix_(range(N), rows, rows)
        assert relative_error(c[block], tau * k[block]) < 1e-10


@needs_compiler
def test_numpy_and_c_machine_kernels_agree() -> None:
    numpy_module, c_module = kernels.load_machines("numpy"), kernels.load_machines("c")
    p, ed, edd = _state()
    mass, inertia, ot, on = _body_parameters()
    args = (p["e"], ed, edd, p["position"], p["length"], mass, inertia, ot, on, np.full(N, 0.3))
    results = []
    for module in (numpy_module, c_module):
        out = [np.zeros((N, 8)), *(np.zeros((N, 8, 8)) for _ in range(3))]
        module.body_inertia(*args, *out)
        results.append(out)
    for a, b in zip(*results, strict=True):
        assert relative_error(b, a) < 1e-13
