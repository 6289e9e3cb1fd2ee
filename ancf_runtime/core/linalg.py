"""Storage, assembly and LU factorization of the reduced system matrices.

One :class:`MatrixLayout` per system decides the storage from the sparsity of the reduced
matrices: dense LAPACK (getrf) for small systems, banded LAPACK (gbtrf) for chains, and
sparse LU (SuperLU) otherwise. Assembly is a single bincount of precomputed slots, so the
element loop stays vectorized. LU, not Cholesky: Newton matrices lose definiteness in tension.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla
from scipy.linalg import lapack

DENSE_LIMIT = 100  # never form a dense matrix above this many unknowns


class SingularMatrix(RuntimeError):
    """The factorization hit an exactly singular pivot."""


@dataclass
class Factorization:
    kind: str
    data: object
    pivots: np.ndarray | None = None


class MatrixLayout:
    """Maps assembled entries (reduced row, col) to a storage array and factors it."""

    def __init__(
        self, n: int, rows: np.ndarray, cols: np.ndarray, force: str | None = None
    ) -> None:
        """rows, cols: reduced indices of every assembled entry; index n marks a dropped entry."""
        self.n = n
        keep = (rows < n) & (cols < n)
        self.bandwidth = int(np.abs(rows[keep] - cols[keep]).max()) if keep.any() else 0
        if force:
            kind = force
        elif n <= DENSE_LIMIT:
            kind = "dense"
        elif self.bandwidth <= max(32, n // 20):
            kind = "banded"
        else:
            kind = "sparse"
        self.kind = kind
        if kind == "dense":
            slot = cols * n + rows  # column-major, as LAPACK wants
            self.size = n * n
        elif kind == "banded":
            self.kl = self.ku = self.bandwidth
            self.ldab = 2 * self.kl + self.ku + 1
            slot = cols * self.ldab + (self.kl + self.ku + rows - cols)
            self.size = self.ldab * n
        else:
            keys = cols[keep].astype(np.int64) * n + rows[keep]
            unique = np.unique(keys)  # sorted by column, then row: CSC order
            self._indices = (unique % n).astype(np.int32)
            self._indptr = np.searchsorted(unique // n, np.arange(n + 1)).astype(np.int32)
            slot = np.searchsorted(unique, cols.astype(np.int64) * n + rows)
            self.size = len(unique)
        self.slots = np.where(keep, slot, self.size).astype(np.intp)

    def assemble(self, values: np.ndarray) -> np.ndarray:
        """Storage of the sum of `values` (one per entry given at construction)."""
        return np.bincount(self.slots, weights=values.ravel(), minlength=self.size + 1)[: self.size]

    def assemble_samples(self, values: np.ndarray) -> np.ndarray:
        """Storages (samples, size) of one row of `values` (samples, entries) each: assemble
        of every row, in one bincount."""
        samples, width = len(values), self.size + 1
        slots = (np.arange(samples)[:, None] * width + self.slots[None, :]).ravel()
        total = np.bincount(slots, weights=values.ravel(), minlength=samples * width)
        return total.reshape(samples, width)[:, : self.size]

    def solve_samples(self, storages: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """x_s = A_s^-1 b_s of every sample: storages (samples, size), rhs (samples, n); the
        dense ones in one batched LAPACK solve, the others factor by factor. Raises
        SingularMatrix."""
        if self.kind != "dense":
            return np.array(
                [self.solve(self.factor(a), b) for a, b in zip(storages, rhs, strict=True)]
            ).reshape(rhs.shape)
        matrices = storages.reshape(len(storages), self.n, self.n).transpose(0, 2, 1)
        try:
            return np.linalg.solve(matrices, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError as error:
            raise SingularMatrix(f"singular matrix ({error})") from error

    def to_sparse(self, storage: np.ndarray) -> sps.csc_matrix:
        """The stored matrix as scipy sparse (for products, eigen solvers and tests)."""
        if self.kind == "dense":
            return sps.csc_matrix(storage.reshape(self.n, self.n).T)
        if self.kind == "banded":
            ab = storage.reshape(self.n, self.ldab).T
            offsets = list(range(-self.kl, self.ku + 1))
            diagonals = [ab[self.kl + self.ku - k, max(k, 0) : self.n + min(k, 0)] for k in offsets]
            return sps.diags(diagonals, offsets, shape=(self.n, self.n), format="csc")
        return sps.csc_matrix((storage, self._indices, self._indptr), shape=(self.n, self.n))

    def factor(self, storage: np.ndarray) -> Factorization:
        """LU factorization of a stored matrix; raises SingularMatrix."""
        if self.kind == "dense":
            lu, piv, info = lapack.dgetrf(storage.reshape(self.n, self.n).T)
            if info != 0:
                raise SingularMatrix(f"singular matrix (zero pivot at {info})")
            return Factorization("dense", lu, piv)
        if self.kind == "banded":
            lub, piv, info = lapack.dgbtrf(storage.reshape(self.n, self.ldab).T, self.kl, self.ku)
            if info != 0:
                raise SingularMatrix(f"singular matrix (zero pivot at {info})")
            return Factorization("banded", lub, piv)
        try:
            return Factorization("sparse", spla.splu(self.to_sparse(storage)))
        except RuntimeError as error:
            raise SingularMatrix(str(error)) from error

    def solve(self, factorization: Factorization, rhs: np.ndarray) -> np.ndarray:
        if factorization.kind == "dense":
            x, info = lapack.dgetrs(factorization.data, factorization.pivots, rhs)
        elif factorization.kind == "banded":
            x, info = lapack.dgbtrs(factorization.data, self.kl, self.ku, rhs, factorization.pivots)
        else:
            return factorization.data.solve(rhs)
        if info != 0:
            raise SingularMatrix(f"solve failed (info {info})")
        return x
