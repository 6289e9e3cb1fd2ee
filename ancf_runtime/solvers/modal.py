"""Natural frequencies and mode shapes, linearized about the reference or a static equilibrium.

Small vibrations about an equilibrium qbar0 obey M x'' + K x = 0 with the reduced mass M and the
tangent stiffness K = df/dqbar at qbar0 (elastic stiffness plus the geometric stiffness of the
preload and the load stiffness of moments), so the modes solve K phi = omega^2 M phi.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..core.system import System

DENSE_LIMIT = 2000  # reduced unknowns up to which the dense generalized eigensolver is used
RIGID_TOLERANCE = 1e-12  # negative omega^2 this small against the stiffness scale: rigid modes
QUADRATURE_POINTS = 5  # Gauss points per element of the energy split (exact for v^2, v cubic)
INVERSE_SHIFT = 1e-10  # fallback shift, relative to the stiffness scale, when K itself is singular


@dataclass(frozen=True)
class ModalSolution:
    """The lowest modes, sorted by frequency.

    An eigenvalue omega^2 < 0 (an unstable, e.g. buckled, configuration) is reported as a
    negative angular frequency -sqrt(-omega^2): its magnitude is the growth rate.
    """

    frequencies_hz: np.ndarray  # (modes,)
    angular_frequencies: np.ndarray  # (modes,) rad/s
    eigenvalues: np.ndarray  # (modes,) omega^2, rigid modes clipped to 0
    shapes: np.ndarray  # (modes, n_full) D phi: full-coordinate shapes, no constraint part
    reduced_shapes: np.ndarray  # (modes, n) phi, mass-normalized: phi^T M phi = 1
    axial_fraction: np.ndarray  # (modes,) share of kinetic energy along the beam axis, in [0, 1]
    qbar: np.ndarray  # the configuration linearized about
    load_factor: float
    #: with damping: phi^T C phi / (2 omega) of each mass-normalized mode (the modal damping
    #: ratio; exact for damping that the modes diagonalize, e.g. tau_b omega / 2 in bending)
    damping_ratios: np.ndarray | None = None

    def bending(self, threshold: float = 0.5) -> np.ndarray:
        """Indices of the modes that move mostly across the beam axis (bending and rigid rotation)."""
        return np.flatnonzero(self.axial_fraction < threshold)


def _stiffness_scale(k: sps.spmatrix, m: sps.spmatrix) -> float:
    """max K_ii / M_ii, about the largest eigenvalue: the round-off scale of omega^2."""
    return float(
        np.max(np.abs(k.diagonal()) / np.maximum(np.abs(m.diagonal()), np.finfo(float).tiny))
    )


def _dense_modes(k: np.ndarray, m: np.ndarray, modes: int) -> tuple[np.ndarray, np.ndarray]:
    return scipy.linalg.eigh(k, m, subset_by_index=[0, modes - 1])


def _sparse_modes(
    k: sps.csc_matrix, m: sps.csc_matrix, modes: int, scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """Shift-invert Lanczos about sigma = 0 (the lowest modes are nearest); if K is exactly
    singular (free rigid-body motion), about a tiny negative shift, which keeps the order."""
    try:
        values, vectors = spla.eigsh(k, k=modes, M=m, sigma=0.0, which="LM")
    except RuntimeError:
        values, vectors = spla.eigsh(k, k=modes, M=m, sigma=-INVERSE_SHIFT * scale, which="LM")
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
    preloads enter through the geometric stiffness. K is symmetrized. Up to 2000 reduced unknowns
    the dense generalized problem is solved by scipy.linalg.eigh(K, M); above that by sparse
    shift-invert Lanczos (scipy.sparse.linalg.eigsh) about sigma = 0. Tiny negative eigenvalues of
    rigid-body modes are clipped to 0.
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
    scale = _stiffness_scale(stiffness, mass)
    if system.n <= DENSE_LIMIT or modes >= system.n - 1:  # ARPACK needs modes < n - 1
        values, vectors = _dense_modes(stiffness.toarray(), mass.toarray(), modes)
    else:
        values, vectors = _sparse_modes(stiffness, mass, modes, scale)
    values = np.where((values < 0) & (values > -RIGID_TOLERANCE * scale), 0.0, values)
    vectors = _normalize(vectors, mass)
    omega = np.sign(values) * np.sqrt(np.abs(values))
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
        ratios,
    )
