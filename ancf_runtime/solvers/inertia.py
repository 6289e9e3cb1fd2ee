"""How many eigenvalues of a symmetric system matrix are negative: its inertia (Sylvester).

A factorization A = L D L^T (any symmetric permutation, L unit triangular) has as many negative
eigenvalues as D (Sylvester's law of inertia), so stability needs no eigenvalues: dense
Bunch-Kaufman LDL^T (LAPACK sytrf) for small systems, and for large ones the sparse LU of
SuperLU in symmetric mode without pivoting, whose U = D L^T. Tiny eigenvalues of rigid-body
modes are round-off: only eigenvalues of (K, M) below -ROUND_OFF * scale count as negative,
with scale = max K_ii / M_ii (about the largest eigenvalue), so the count is that of K + tau M,
tau = ROUND_OFF * scale. A non-symmetric tangent (follower loads) has no inertia to read: its
eigenvalues with a negative real part are counted instead.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse as sps
import scipy.sparse.linalg as spla

#: Eigenvalues of (K, M) closer to zero than this fraction of the stiffness scale are round-off
#: (rigid-body modes): 450 machine epsilons; the rigid modes of free beams measure 1e-18..1e-15.
ROUND_OFF = 1e-13
DENSE_LIMIT = 1200  # unknowns up to which the dense LDL^T is used


def stiffness_scale(stiffness: sps.spmatrix, mass: sps.spmatrix) -> float:
    """max K_ii / M_ii, about the largest eigenvalue of (K, M): the round-off scale of omega^2."""
    return float(
        np.max(
            np.abs(stiffness.diagonal())
            / np.maximum(np.abs(mass.diagonal()), np.finfo(float).tiny),
            initial=0.0,
        )
    )


def _block_diagonal_negatives(d: np.ndarray) -> int:
    """Negative eigenvalues of the block diagonal D (1x1 and 2x2 blocks) of sytrf."""
    n, negatives, i = len(d), 0, 0
    while i < n:
        if i + 1 < n and d[i + 1, i] != 0.0:
            a, b, c = d[i, i], d[i + 1, i], d[i + 1, i + 1]
            determinant = a * c - b * b
            negatives += 1 if determinant < 0 else (2 if a + c < 0 else 0)
            i += 2
        else:
            negatives += int(d[i, i] < 0)
            i += 1
    return negatives


def _dense_negatives(matrix: np.ndarray) -> int:
    _, d, _ = scipy.linalg.ldl(matrix, lower=True, check_finite=False)
    return _block_diagonal_negatives(d)


def _sparse_negatives(matrix: sps.csc_matrix) -> int | None:
    """From SuperLU's symmetric-mode LU (no pivoting); None when it needed a pivot."""
    try:
        lu = spla.splu(
            matrix,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError:
        return None
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    return int(np.count_nonzero(lu.U.diagonal() < 0))


def negative_count(matrix: sps.spmatrix | np.ndarray) -> int:
    """Number of negative eigenvalues of the symmetric part of a matrix."""
    matrix = sps.csc_matrix(matrix)
    symmetric = ((matrix + matrix.T) * 0.5).tocsc()
    if symmetric.shape[0] > DENSE_LIMIT:
        count = _sparse_negatives(symmetric)
        if count is not None:
            return count
    return _dense_negatives(symmetric.toarray())


#: A tangent whose antisymmetric part exceeds this fraction of its largest entry comes from
#: non-conservative loads (follower forces): its symmetric part says nothing about stability.
ASYMMETRY = 1e-10
NONSYMMETRIC_EIGENVALUES = 16  # eigenvalues nearest zero examined on large non-symmetric systems


def _nonsymmetric_negatives(stiffness: sps.csc_matrix, mass: sps.csc_matrix, tau: float) -> int:
    """Eigenvalues of the non-symmetric K phi = lambda M phi with real part below -tau (static
    divergence; flutter, a complex pair, is a dynamic instability this does not count): all of
    them densely, or the NONSYMMETRIC_EIGENVALUES nearest zero on large systems."""
    n = stiffness.shape[0]
    if n <= DENSE_LIMIT:
        values = scipy.linalg.eigvals(stiffness.toarray(), mass.toarray(), check_finite=False)
    else:
        k = min(NONSYMMETRIC_EIGENVALUES, n - 2)
        values = spla.eigs(stiffness, k, mass, sigma=-tau, return_eigenvectors=False)
    return int(np.count_nonzero(np.isfinite(values) & (values.real < -tau)))


def negative_eigenvalues(
    stiffness: sps.spmatrix, mass: sps.spmatrix, tolerance: float = ROUND_OFF
) -> int:
    """Eigenvalues of K phi = omega^2 M phi below -tolerance * scale: the unstable directions
    (of a non-symmetric K, from follower loads: the eigenvalues with negative real part)."""
    stiffness, mass = sps.csc_matrix(stiffness), sps.csc_matrix(mass)
    tau = tolerance * stiffness_scale(stiffness, mass)
    largest = float(np.max(np.abs(stiffness.data), initial=0.0))
    skew = abs(stiffness - stiffness.T)
    if skew.nnz and float(skew.max()) > ASYMMETRY * largest:
        return _nonsymmetric_negatives(stiffness, mass, tau)
    return negative_count(stiffness + tau * mass)
