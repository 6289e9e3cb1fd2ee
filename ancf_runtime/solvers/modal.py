"""Natural frequencies and mode shapes, linearized about the reference or a static equilibrium.

Small vibrations about an equilibrium qbar0 obey M x'' + K x = 0 with the reduced mass M and the
tangent stiffness K = df/dqbar at qbar0 (elastic stiffness plus the geometric stiffness of the
preload and the load stiffness of moments), so the modes solve K phi = omega^2 M phi.

The lowest modes come from shift-invert about a shift just below zero, never from eigh(K, M),
whose absolute error eps * omega_max^2 swamps the first modes of slender beams; omega^2 keeps
its sign, so an unstable state shows as unstable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..core.system import System
from .inertia import ROUND_OFF, negative_eigenvalues, stiffness_scale

DENSE_LIMIT = 2000  # reduced unknowns up to which the dense shift-invert solver is used
QUADRATURE_POINTS = 5  # Gauss points per element of the energy split (exact for v^2, v cubic)
#: The first shift of shift-invert, sigma = -SHIFT * scale: below the rigid-body modes and far
#: below the stiffness scale. The second, -omega_e^2 / 2 with omega_e^2 the first omega^2 beyond
#: round-off, is at least omega_e^2 / 2 away from every eigenvalue, so the lowest modes keep their
#: relative accuracy however stiff the axial modes are (rigid modes stay at round-off of it).
SHIFT = 1e-8
REFINE = 10.0  # a second pass when the first shift is this far from -omega_e^2 / 2 (either way)


@dataclass(frozen=True)
class ModalSolution:
    """The lowest modes, sorted by omega^2.

    omega^2 keeps its sign: an eigenvalue below -ROUND_OFF * scale is an unstable direction
    (e.g. a buckled configuration), reported as a negative angular frequency -sqrt(-omega^2)
    whose magnitude is the growth rate. |omega^2| within that round-off (rigid-body modes) has
    the frequency 0.
    """

    frequencies_hz: np.ndarray  # (modes,) signed: negative for unstable modes
    angular_frequencies: np.ndarray  # (modes,) rad/s, signed
    eigenvalues: np.ndarray  # (modes,) omega^2 (rad^2/s^2) as computed, sign kept
    shapes: np.ndarray  # (modes, n_full) D phi: full-coordinate shapes, no constraint part
    reduced_shapes: np.ndarray  # (modes, n) phi, mass-normalized: phi^T M phi = 1
    axial_fraction: np.ndarray  # (modes,) share of kinetic energy along the beam axis, in [0, 1]
    qbar: np.ndarray  # the configuration linearized about
    load_factor: float
    negative_eigenvalues: int = 0  # every omega^2 below -round_off, also beyond `modes`
    round_off: float = 0.0  # rad^2/s^2: |omega^2| within this is zero (rigid-body modes)

    @property
    def omega_squared(self) -> np.ndarray:
        """omega^2 of each mode (rad^2/s^2), negative for unstable modes."""
        return self.eigenvalues

    @property
    def unstable(self) -> np.ndarray:
        """True for each mode whose omega^2 is negative beyond round-off."""
        return self.eigenvalues < -self.round_off

    #: with damping: phi^T C phi / (2 omega) of each mass-normalized mode (the modal damping
    #: ratio; exact for damping that the modes diagonalize, e.g. tau_b omega / 2 in bending)
    damping_ratios: np.ndarray | None = None

    def bending(self, threshold: float = 0.5) -> np.ndarray:
        """Indices of the modes that move mostly across the beam axis (bending and rigid rotation)."""
        return np.flatnonzero(self.axial_fraction < threshold)


def _dense_modes(
    k: np.ndarray, m: np.ndarray, modes: int, sigma: float
) -> tuple[np.ndarray, np.ndarray]:
    """Shift-invert in dense form: C = R (K - sigma M)^-1 R^T with M = R^T R has the eigenvalues
    mu = 1/(omega^2 - sigma) and the vectors R phi; eigh's error eps max|mu| is then relative to
    the modes nearest sigma (the lowest), not eps omega_max^2 as in eigh(K, M)."""
    r = scipy.linalg.cholesky(m, lower=False, check_finite=False)
    lu = scipy.linalg.lu_factor(k - sigma * m, check_finite=False)
    c = r @ scipy.linalg.lu_solve(lu, r.T, check_finite=False)
    mu, y = scipy.linalg.eigh((c + c.T) * 0.5, check_finite=False)
    keep = mu != 0.0
    values = sigma + 1.0 / mu[keep]
    order = np.argsort(values)[:modes]
    vectors = scipy.linalg.solve_triangular(r, y[:, keep][:, order], check_finite=False)
    return values[order], vectors


def _sparse_modes(
    k: sps.csc_matrix, m: sps.csc_matrix, modes: int, sigma: float
) -> tuple[np.ndarray, np.ndarray]:
    """Shift-invert Lanczos (ARPACK) about sigma, just below zero: the nearest are the lowest."""
    values, vectors = spla.eigsh(k, k=modes, M=m, sigma=sigma, which="LM")
    order = np.argsort(values)
    return values[order], vectors[:, order]


def _normalize(vectors: np.ndarray, m: np.ndarray | sps.spmatrix) -> np.ndarray:
    """Mass-normalize each column and make its largest entry positive (a reproducible sign)."""
    vectors = vectors / np.sqrt(np.einsum("ij,ij->j", vectors, m @ vectors))
    largest = np.argmax(np.abs(vectors), axis=0)
    signs = np.sign(vectors[largest, np.arange(vectors.shape[1])])
    return vectors * np.where(signs == 0, 1.0, signs)


def axial_fraction(system: System, q: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Share of each mode's kinetic energy in motion along the local beam axis.

    The axis is the tangent r'/|r'| of the configuration q (full coordinates); the energy density
    rho A |phi(x)|^2 splits into (t . phi)^2 along it and the rest across it. Rigid rotations and
    bending modes give ~0, axial (bar) modes ~1.
    """
    nodes, weights = np.polynomial.legendre.leggauss(QUADRATURE_POINTS)
    n_points = system.n_elements * QUADRATURE_POINTS
    position = np.tile((nodes + 1.0) / 2.0, system.n_elements)
    length = np.repeat(system.length, QUADRATURE_POINTS)
    weight = np.repeat(system.density * system.area * system.length, QUADRATURE_POINTS) * np.tile(
        weights / 2.0, system.n_elements
    )
    state = np.empty((n_points, 4))
    system.common.point_state(
        np.repeat(q[system.element_dofs], QUADRATURE_POINTS, axis=0), position, length, state
    )
    tangent = state[:, 2:] / np.linalg.norm(state[:, 2:], axis=1, keepdims=True)
    n_modes = len(shapes)
    element_shapes = shapes[:, system.element_dofs]  # (modes, elements, 8)
    motion = np.empty((n_modes * n_points, 4))
    system.common.point_state(
        np.ascontiguousarray(np.repeat(element_shapes.reshape(-1, 8), QUADRATURE_POINTS, axis=0)),
        np.tile(position, n_modes),
        np.tile(length, n_modes),
        motion,
    )
    velocity = motion[:, :2].reshape(n_modes, n_points, 2)
    along = np.einsum("mpi,pi->mp", velocity, tangent)
    total = np.einsum("mpi,mpi,p->m", velocity, velocity, weight)
    axial = np.einsum("mp,mp,p->m", along, along, weight)
    return np.clip(axial / np.maximum(total, np.finfo(float).tiny), 0.0, 1.0)


def solve_modes(
    system: System,
    *,
    modes: int = 6,
    qbar: np.ndarray | None = None,
    load_factor: float | None = None,
) -> ModalSolution:
    """The `modes` lowest natural frequencies and mode shapes of `system`.

    Linearized about the stress-free reference (qbar None, loads off) or about a given static
    configuration qbar (loads at `load_factor`, default 1: the end of a static solve), so
    preloads enter through the geometric stiffness. K is symmetrized. The modes come from
    shift-invert about sigma = -SHIFT * scale (scale = max K_ii / M_ii, about omega_max^2), then,
    unless it was close already, about -omega_e^2 / 2 (omega_e^2 the smallest |omega^2| beyond
    round-off): in dense form up to DENSE_LIMIT reduced unknowns, by sparse Lanczos
    (scipy.sparse.linalg.eigsh) above. omega^2 keeps its sign; negative_eigenvalues counts every unstable direction (the
    inertia of K + round_off M).
    """
    if not 1 <= modes <= system.n:
        raise ValueError(
            f"modes must be between 1 and the {system.n} independent coordinates, got {modes}"
        )
    if qbar is None:
        qbar = system.initial_state()[0]
        load_factor = 0.0 if load_factor is None else load_factor
    else:
        qbar = np.asarray(qbar, dtype=float)
        if qbar.shape != (system.n,):
            raise ValueError(f"qbar must have shape ({system.n},), got {qbar.shape}")
        load_factor = 1.0 if load_factor is None else load_factor
    _, storage = system.residual(qbar, 0.0, load_factor=load_factor, jacobian=True)
    stiffness = system.layout.to_sparse(storage)
    stiffness = ((stiffness + stiffness.T) / 2.0).tocsc()
    mass = system.mass.tocsc()
    machines = system.machines
    q_full = system.expand(qbar, 0.0)
    if machines is not None and machines.bodies is not None:  # the bodies' inertia at qbar
        bodies = system.assemble_matrix(machines.mass_blocks(q_full))
        mass = (mass + system.layout.to_sparse(bodies)).tocsc()
    scale = stiffness_scale(stiffness, mass)
    round_off = ROUND_OFF * scale
    if system.n <= DENSE_LIMIT or modes >= system.n - 1:  # ARPACK needs modes < n - 1
        dense = (stiffness.toarray(), mass.toarray())

        def solve(sigma: float) -> tuple[np.ndarray, np.ndarray]:
            return _dense_modes(*dense, modes, sigma)
    else:

        def solve(sigma: float) -> tuple[np.ndarray, np.ndarray]:
            return _sparse_modes(stiffness, mass, modes, sigma)

    sigma = -SHIFT * scale
    values, vectors = solve(sigma)
    elastic = np.abs(values[np.abs(values) > round_off])
    if len(elastic):
        better = -0.5 * float(elastic.min())
        if not 1.0 / REFINE < better / sigma < REFINE:
            values, vectors = solve(better)
    vectors = _normalize(vectors, mass)
    omega = np.where(np.abs(values) > round_off, np.sign(values) * np.sqrt(np.abs(values)), 0.0)
    shapes = (system.D @ vectors).T.copy()
    fraction = axial_fraction(system, q_full, shapes)
    ratios = None
    if machines is not None and machines.dissipative:
        _, blocks, pairs = machines.dynamic(
            q_full, np.zeros(system.n_full), None, 0.0, (0.0, 1.0, 0.0)
        )
        damping = system.layout.to_sparse(system.assemble_matrix(blocks, None, pairs))
        projected = np.einsum("im,im->m", vectors, damping @ vectors)
        ratios = np.where(omega > 0, projected / (2.0 * np.where(omega > 0, omega, 1.0)), np.nan)
    return ModalSolution(
        omega / (2 * np.pi),
        omega,
        values,
        shapes,
        vectors.T.copy(),
        fraction,
        qbar,
        float(load_factor),
        negative_eigenvalues(stiffness, mass),
        round_off,
        ratios,
    )
