"""Linear buckling: the load factors at which the tangent stiffness of the loaded path vanishes.

About a pre-buckling state (qbar_s, lambda_s) on the equilibrium path (the stress-free
reference, lambda_s = 0, or a static equilibrium), the tangent stiffness is linearized in the
load factor along the path, K(lambda_s + mu) ~ K_s + mu K_G, with K_G = dK/dlambda along the
path's tangent dqbar/dlambda = -K_s^-1 df/dlambda (the geometric stiffness of the loads'
prestress, plus the load stiffness of moments). The critical factors are the positive mu of

    (K_s + mu K_G) phi = 0,

solved as -K_G phi = (1/mu) K_s phi (symmetric, K_s positive definite about a stable state).
K_G is the central difference of the kernels' tangent stiffness along the path tangent, exact
where the Jacobian is quadratic in the coordinates (Green-Lagrange axial energy) and to
O(STEP^2) otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..core.system import System
from .inertia import negative_eigenvalues

DENSE_LIMIT = 2000  # reduced unknowns up to which the dense eigensolver is used
STEP = 1e-4  # the central difference moves the state by this much (positions / L, slopes)


@dataclass(frozen=True)
class BucklingSolution:
    """The lowest positive critical load factors about a pre-buckling state, with their modes."""

    factors: np.ndarray  # (k,) critical load factors lambda_s + mu, ascending
    shapes: np.ndarray  # (k, n_full) D phi, largest entry +1
    reduced_shapes: np.ndarray  # (k, n) phi
    qbar: np.ndarray  # the pre-buckling state
    load_factor: float  # lambda_s
    negative_eigenvalues: int  # of K_s: 0 when the pre-buckling state is stable


def _tangent(system: System, qbar: np.ndarray, load_factor: float) -> sps.csc_matrix:
    _, storage = system.residual(qbar, 0.0, load_factor=load_factor, jacobian=True)
    k = system.layout.to_sparse(storage)
    return ((k + k.T) * 0.5).tocsc()


def geometric_stiffness(
    system: System, qbar: np.ndarray, load_factor: float, stiffness: sps.csc_matrix
) -> sps.csc_matrix:
    """K_G = dK/dlambda along the path tangent at (qbar, load_factor), by a central difference."""
    f0, _ = system.residual(qbar, 0.0, load_factor=load_factor)
    f1, _ = system.residual(qbar, 0.0, load_factor=load_factor + 1.0)
    rate = f1 - f0  # df/dlambda: f is linear in the load factor at fixed coordinates
    tangent = -spla.splu(stiffness).solve(rate)  # dqbar/dlambda on the fundamental path
    length = max(beam.length for beam in system.model.beams)
    scale = np.where(system.independent % 4 < 2, length, 1.0)
    size = float(np.max(np.abs(tangent) / scale, initial=0.0))
    h = STEP / size if size > 0 else 1.0
    plus = _tangent(system, qbar + h * tangent, load_factor + h)
    minus = _tangent(system, qbar - h * tangent, load_factor - h)
    return ((plus - minus) / (2.0 * h)).tocsc()


def _normalize(vectors: np.ndarray) -> np.ndarray:
    largest = np.argmax(np.abs(vectors), axis=0)
    return vectors / vectors[largest, np.arange(vectors.shape[1])]


def _critical(k: sps.csc_matrix, kg: sps.csc_matrix, count: int) -> tuple[np.ndarray, np.ndarray]:
    """The `count` smallest positive mu of (K + mu K_G) phi = 0, and their phi."""
    n = k.shape[0]
    if n <= DENSE_LIMIT or count >= n - 1:
        try:  # nu = 1/mu of -K_G phi = nu K phi, K positive definite
            nu, vectors = scipy.linalg.eigh(-kg.toarray(), k.toarray(), check_finite=False)
        except np.linalg.LinAlgError:  # an unstable pre-buckling state: K is indefinite
            nu, vectors = scipy.linalg.eig(-kg.toarray(), k.toarray(), check_finite=False)
            real = np.abs(nu.imag) <= 1e-9 * np.abs(nu)
            nu, vectors = nu.real[real], vectors.real[:, real]
    else:
        nu, vectors = spla.eigsh(-kg, k=count, M=k, which="LA")
    positive = nu > 0
    mu, vectors = 1.0 / nu[positive], vectors[:, positive]
    order = np.argsort(mu)[:count]
    return mu[order], vectors[:, order]


def solve_buckling(
    system: System,
    *,
    modes: int = 6,
    qbar: np.ndarray | None = None,
    load_factor: float = 0.0,
) -> BucklingSolution:
    """The `modes` lowest positive critical load factors of the system's loads (and gravity).

    About the reference (qbar None) or about a given equilibrium qbar at `load_factor`. A load
    that compresses nothing has no positive factor: the result is then empty.
    """
    if not 1 <= modes <= system.n:
        raise ValueError(
            f"modes must be between 1 and the {system.n} independent coordinates, got {modes}"
        )
    qbar = system.initial_state()[0] if qbar is None else np.asarray(qbar, float)
    stiffness = _tangent(system, qbar, load_factor)
    kg = geometric_stiffness(system, qbar, load_factor, stiffness)
    mu, vectors = _critical(stiffness, kg, modes)
    vectors = _normalize(vectors) if vectors.shape[1] else vectors
    return BucklingSolution(
        load_factor + mu,
        (system.D @ vectors).T.copy(),
        vectors.T.copy(),
        qbar,
        float(load_factor),
        negative_eigenvalues(stiffness, system.mass),
    )
