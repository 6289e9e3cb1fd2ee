"""Jacobians against finite differences of forces, forces against finite differences of
energies, and the NumPy and C backends against each other."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler, random_elements, relative_error

from ancf_runtime import kernels
from codegen import registry
from codegen.checks import central_difference

VARIANTS = registry.STANDARD_VARIANTS
N = 8


def _load(variant, backend="numpy"):
    return kernels.load_variant(variant.axial, variant.bending, variant.quadrature, backend=backend)


def _params(p):
    return (p["length"], p["youngs_modulus"], p["area"], p["second_moment"])


@pytest.mark.parametrize("variant", VARIANTS, ids=lambda v: v.module_name)
def test_jacobian_and_force_match_finite_differences(variant) -> None:
    p = random_elements(N, seed=4, amplitude=0.3)
    module = _load(variant)
    step = 1e-4 * p["length"]

    def force_of(e):
        out = np.zeros((N, 8))
        module.elastic_force(np.ascontiguousarray(e), *_params(p), out, None)
        return out

    def energy_of(e):
        out = np.zeros((N, 2))
        module.elastic_energy(np.ascontiguousarray(e), *_params(p), out)
        return out.sum(axis=1, keepdims=True)

    jacobian = np.zeros((N, 8, 8))
    force = np.zeros((N, 8))
    module.elastic_force(p["e"], *_params(p), force, jacobian)
    assert relative_error(jacobian, central_difference(force_of, p["e"], step)) < 1e-7
    assert relative_error(force, central_difference(energy_of, p["e"], step)[:, 0, :]) < 1e-7
    np.testing.assert_allclose(jacobian, np.swapaxes(jacobian, 1, 2), rtol=1e-13, atol=0)


def test_moment_force_is_the_gradient_of_moment_times_angle() -> None:
    p = random_elements(N, seed=5, amplitude=0.3)
    common = kernels.load_common("numpy")
    moment = np.linspace(-3, 5, N)
    step = 1e-4 * p["length"]

    def angle_work(e):
        state = np.zeros((N, 4))
        common.point_state(np.ascontiguousarray(e), p["position"], p["length"], state)
        return (moment * np.unwrap(np.arctan2(state[:, 3], state[:, 2])))[:, None]

    def force_of(e):
        out = np.zeros((N, 8))
        common.point_moment(np.ascontiguousarray(e), p["position"], p["length"], moment, out, None)
        return out

    force, jacobian = np.zeros((N, 8)), np.zeros((N, 8, 8))
    common.point_moment(p["e"], p["position"], p["length"], moment, force, jacobian)
    assert relative_error(force, central_difference(angle_work, p["e"], step)[:, 0, :]) < 1e-7
    assert relative_error(jacobian, central_difference(force_of, p["e"], step)) < 1e-7


def _random_arguments(signature, p, rng):
    arrays = []
    for name, role, shape, _optional in signature:
        if role == "output":
            arrays.append(np.full((N, *shape), np.nan))
        elif name in p:
            arrays.append(np.ascontiguousarray(p[name]))
        else:
            arrays.append(rng.normal(0, 10, (N, *shape)))
    return arrays


@needs_compiler
@pytest.mark.parametrize("module_name", sorted(kernels.manifest()["modules"]))
def test_numpy_and_c_backends_agree(module_name: str) -> None:
    p = random_elements(N, seed=6, amplitude=0.5)
    rng = np.random.default_rng(7)
    variant = kernels.manifest()["modules"][module_name]["variant"]
    if variant is None:
        modules = [kernels.load_common(b) for b in ("numpy", "c")]
    else:
        modules = [kernels.load_variant(**variant, backend=b) for b in ("numpy", "c")]
    assert [m.backend for m in modules] == ["numpy", "c"]
    for name, kernel in modules[0].kernels.items():
        inputs = _random_arguments(kernel.signature, p, rng)
        results = []
        for module in modules:
            arrays = [a.copy() for a in inputs]
            module.kernels[name](*arrays)
            results.append(
                [a for a, s in zip(arrays, kernel.signature, strict=True) if s[1] == "output"]
            )
        for numpy_out, c_out in zip(*results, strict=True):
            assert np.all(np.isfinite(c_out)), f"{module_name}.{name} left an output unwritten"
            assert relative_error(c_out, numpy_out) < 1e-12, f"{module_name}.{name}"
