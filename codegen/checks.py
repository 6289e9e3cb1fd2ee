"""The checks a user formulation's emitted kernels pass before anything runs them.

On random element states, nondimensional so that every term of an energy counts (E, A, I, the
parameters and the lengths in [0.5, 2], stretches 0.7 to 1.3, bent to curvatures of order 1):

- finite     the energy, force and Jacobian are finite at every test state;
- force      the force against 4th-order central differences of the energy;
- jacobian   the Jacobian against central differences of the force;
- backends   the C kernels against the NumPy kernels (skipped without a C compiler);
- reference  for a stress-free law, the energy and the force at the reference state
             (straight, unstretched, anywhere, at any angle) are zero.

Each check gives the largest relative error per element (relative to that element's largest
reference entry) and its limit. The emitted files are loaded from their folder and the C is
compiled in a temporary folder, so nothing reaches the kernel cache before the checks pass.
"""

from __future__ import annotations

import ctypes
import importlib.util
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

N_STATES = 16
FD_STEP = 1e-4  # times the element length
LIMITS = {"finite": 0.0, "force": 1e-6, "jacobian": 1e-6, "backends": 1e-10, "reference": 1e-10}
WHAT = {
    "finite": "energy, force and Jacobian finite at the test states",
    "force": "the force and finite differences of the energy",
    "jacobian": "the Jacobian and finite differences of the force",
    "backends": "the C and the NumPy kernels",
    "reference": "the energy and force at the reference state (straight, unstretched)",
}


@dataclass(frozen=True)
class Check:
    """One check: its measured value against its limit, or why it was skipped."""

    name: str
    value: float
    skipped: str = ""

    @property
    def limit(self) -> float:
        return LIMITS[self.name]

    @property
    def passed(self) -> bool:
        return bool(self.skipped) or self.value <= self.limit

    def failure(self) -> str:
        """What failed and by how much, for the one-line refusal."""
        if self.name == "finite":
            return (
                f"check 'finite' failed: the energy, force or Jacobian is not finite at "
                f"{int(self.value)} of {N_STATES} test states"
            )
        if self.name == "reference":
            return (
                f"check 'reference' failed: {WHAT['reference']} are {self.value:.3g} of their "
                f"size at the test states, not zero (the limit is {self.limit:g}); set "
                "STRESS_FREE = False for a prestressed law"
            )
        return (
            f"check {self.name!r} failed: {WHAT[self.name]} differ by {self.value:.3g} "
            f"(relative; the limit is {self.limit:g})"
        )

    def describe(self) -> str:
        """One line of the check report."""
        if self.skipped:
            return f"{self.name:<10} skipped: {self.skipped}"
        verdict = "ok" if self.passed else "FAILED"
        return (
            f"{self.name:<10} {self.value:9.2e} (limit {self.limit:g}) {verdict}: {WHAT[self.name]}"
        )


def relative_error(actual: np.ndarray, expected: np.ndarray) -> float:
    """Max error per element, relative to that element's largest reference entry."""
    actual = np.asarray(actual, float).reshape(len(actual), -1)
    expected = np.asarray(expected, float).reshape(len(expected), -1)
    scale = np.maximum(np.abs(expected).max(axis=1, keepdims=True), 1e-300)
    return float((np.abs(actual - expected) / scale).max())


def _states(seed: int) -> dict[str, np.ndarray]:
    """Test elements: lengths, bent and stretched states, and values for every other input."""
    rng = np.random.default_rng(seed)
    n = N_STATES
    length = rng.uniform(0.5, 2.0, n)
    angle = rng.uniform(-np.pi, np.pi, n)
    tangent = np.c_[np.cos(angle), np.sin(angle)] * rng.uniform(0.7, 1.3, n)[:, None]
    start = rng.normal(0.0, 1.0, (n, 2))
    e = np.c_[start, tangent, start + length[:, None] * tangent, tangent]
    scale = np.c_[length, length, np.ones(n), np.ones(n), length, length, np.ones(n), np.ones(n)]
    e += 0.15 * rng.normal(0.0, 1.0, (n, 8)) * scale
    return {"e": np.ascontiguousarray(e), "length": length, "position": rng.uniform(0, 1, n)}


def _reference_states(seed: int) -> np.ndarray:
    """Straight, unstretched elements of the test lengths, anywhere, at any angle."""
    rng = np.random.default_rng(seed + 1)
    length = _states(seed)["length"]
    angle = rng.uniform(-np.pi, np.pi, N_STATES)
    tangent = np.c_[np.cos(angle), np.sin(angle)]
    start = rng.normal(0.0, 1.0, (N_STATES, 2))
    return np.ascontiguousarray(np.c_[start, tangent, start + length[:, None] * tangent, tangent])


def _inputs(signature, states: dict[str, np.ndarray], rng, reference: bool) -> list[np.ndarray]:
    """The input arrays of a kernel: states by name, other inputs in [0.5, 2] (the reference
    curvature of a straight element is 0 at the reference state)."""
    arrays = []
    for name, role, shape, _ in signature:
        if role != "input":
            continue
        if name in states:
            arrays.append(states[name])
        elif name == "reference_curvature" and reference:
            arrays.append(np.zeros((N_STATES, *shape)))
        else:
            arrays.append(rng.uniform(0.5, 2.0, (N_STATES, *shape)))
    return arrays


def import_numpy_module(folder: Path, module_name: str) -> ModuleType:
    """The emitted NumPy module, imported from its file under a private name."""
    path = folder / f"{module_name}.py"
    spec = importlib.util.spec_from_file_location(f"ancf_checked.{module_name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _c_kernels(folder: Path, module_name: str, signatures: dict, build_dir: Path) -> dict:
    """The emitted C kernels, compiled into build_dir, as callables of NumPy arrays."""
    from ancf_runtime.kernels import Kernel, compiler

    library = ctypes.CDLL(
        str(compiler.build(folder / f"{module_name}.c", build_dir / f"{module_name}.so"))
    )
    kernels = {}
    for name, signature in signatures.items():
        impl = getattr(library, f"ancf_{module_name}_{name}")
        impl.argtypes = [ctypes.c_int64] + [ctypes.c_void_p] * len(signature)
        impl.restype = None
        kernels[name] = Kernel(name, signature, impl, "c")
    return kernels


def central_difference(function: Callable, e: np.ndarray, step: np.ndarray) -> np.ndarray:
    """d function(e) / d e_k for every element row, by 4th-order central differences."""
    columns = []
    for k in range(e.shape[1]):
        h = np.zeros_like(e)
        h[:, k] = step
        plus2, plus, minus, minus2 = (function(e + c * h) for c in (2, 1, -1, -2))
        columns.append((-plus2 + 8 * plus - 8 * minus + minus2) / (12 * step[:, None]))
    return np.stack(columns, axis=-1)


def run_checks(folder: Path, module_name: str, stress_free: bool, seed: int = 0) -> list[Check]:
    """Every check of the emitted module in folder, in order; stops after a failed 'finite'."""
    python = import_numpy_module(folder, module_name)
    signatures = python.SIGNATURES
    states = _states(seed)
    rng = np.random.default_rng(seed + 2)
    parameters = _inputs(signatures["elastic_force"], states, rng, False)[1:]
    e, n = states["e"], N_STATES

    def energy_of(x: np.ndarray) -> np.ndarray:
        out = np.zeros((n, 2))
        python.elastic_energy(np.ascontiguousarray(x), *parameters, out)
        return out.sum(axis=1, keepdims=True)

    def force_of(x: np.ndarray, jacobian: np.ndarray | None = None) -> np.ndarray:
        out = np.zeros((n, 8))
        python.elastic_force(np.ascontiguousarray(x), *parameters, out, jacobian)
        return out

    with np.errstate(all="ignore"):
        jacobian = np.zeros((n, 8, 8))
        force = force_of(e, jacobian)
        energy = energy_of(e)
        finite = (
            np.isfinite(energy[:, 0])
            & np.isfinite(force).all(1)
            & np.isfinite(jacobian).all((1, 2))
        )
        checks = [Check("finite", float(np.sum(~finite)))]
        if not checks[0].passed:
            return checks
        step = FD_STEP * states["length"]
        checks.append(
            Check("force", relative_error(force, central_difference(energy_of, e, step)[:, 0, :]))
        )
        checks.append(
            Check("jacobian", relative_error(jacobian, central_difference(force_of, e, step)))
        )
        checks.append(_backends(folder, module_name, python, states, seed))
        if stress_free:
            checks.append(_reference(python, signatures, states, seed, energy, force))
        else:
            checks.append(Check("reference", float("nan"), "STRESS_FREE = False"))
    return checks


def _backends(folder: Path, module_name: str, python: ModuleType, states, seed: int) -> Check:
    """Every kernel of the module, C against NumPy, on the same inputs."""
    from ancf_runtime.kernels import compiler

    with tempfile.TemporaryDirectory(prefix="ancf-check-") as build_dir:
        try:
            c_kernels = _c_kernels(folder, module_name, python.SIGNATURES, Path(build_dir))
        except (compiler.CompilerUnavailable, OSError) as error:
            return Check("backends", float("nan"), f"no C kernels ({str(error).splitlines()[0]})")
        rng = np.random.default_rng(seed + 3)
        worst = 0.0
        for name, signature in python.SIGNATURES.items():
            inputs = _inputs(signature, states, rng, False)
            results = []
            for call in (getattr(python, name), c_kernels[name]):
                outputs = [np.zeros((N_STATES, *s[2])) for s in signature if s[1] == "output"]
                call(*inputs, *outputs)
                results.append(outputs)
            for numpy_out, c_out in zip(*results, strict=True):
                worst = max(worst, relative_error(c_out, numpy_out))
    return Check("backends", worst)


def _reference(python, signatures, states, seed, energy, force) -> Check:
    """|U| and |Q| at straight, unstretched states, relative to their size at the test states."""
    rng = np.random.default_rng(seed + 2)
    parameters = _inputs(signatures["elastic_force"], states, rng, True)[1:]
    reference = _reference_states(seed)
    u_ref, q_ref = np.zeros((N_STATES, 2)), np.zeros((N_STATES, 8))
    python.elastic_energy(reference, *parameters, u_ref)
    python.elastic_force(reference, *parameters, q_ref, None)
    energy_scale = max(float(np.median(np.abs(energy))), 1e-300)
    force_scale = max(float(np.median(np.abs(force).max(axis=1))), 1e-300)
    value = max(
        float(np.abs(u_ref.sum(axis=1)).max()) / energy_scale,
        float(np.abs(q_ref).max()) / force_scale,
    )
    return Check("reference", value if np.isfinite(value) else float("inf"))
