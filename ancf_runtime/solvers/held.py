"""Whether the joints hold a model: a static analysis needs every rigid-body motion fixed.

A stress-free beam resists no rigid motion (two translations and a rotation in the plane), so
the static Newton matrix is singular unless the joints remove all of them. A rigid motion r of
the beams survives the joints when it lies in the range of D (q = D qbar + P b): the residual
of its least-squares projection onto range(D) is zero. With the rigid modes R scaled to
orthonormal columns, G = R^T R - R^T D (D^T D)^-1 D^T R = E^T E and its (near) zero
eigenvalues are the free motions. A servo (a motor with stiffness) also holds the rotation it
measures: a free motion survives only if it leaves every servo's angle unchanged. The check
reads the model, builds nothing big, and runs
before any load step, so the message names the cause (no joint, a single pin) instead of a
Newton failure.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..core.errors import ModelError
from ..core.system import System

FREE = 1e-8  # an eigenvalue of G below this is a free motion (G's eigenvalues lie in [0, 1])
CHUNK = 24  # columns of R projected at a time (bounds the dense work array)


def rigid_modes(system: System) -> sps.csc_matrix:
    """(n_full, 3 beams): per beam, translations along x and y and the rotation about its
    centre, each scaled to unit length; the columns are orthonormal."""
    rows, cols, vals = [], [], []
    q = system.q_reference
    for b, beam in enumerate(system.model.beams):
        nodes = beam.elements + 1
        base = system.beam_offsets[beam.name] + 4 * np.arange(nodes)
        x, y = q[base], q[base + 1]
        sx, sy = q[base + 2], q[base + 3]
        cx, cy = x.mean(), y.mean()
        scale = max(beam.length, 1e-300)
        rotation = np.concatenate([-(y - cy) / scale, (x - cx) / scale, -sy, sx])
        rotation /= np.linalg.norm(rotation)
        for k, (index, values) in enumerate(
            (
                (base, np.full(nodes, nodes**-0.5)),
                (base + 1, np.full(nodes, nodes**-0.5)),
                (np.concatenate([base, base + 1, base + 2, base + 3]), rotation),
            )
        ):
            rows.append(index)
            cols.append(np.full(len(index), 3 * b + k))
            vals.append(values)
    shape = (system.n_full, 3 * len(system.model.beams))
    return sps.csc_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=shape
    )


def free_motions(system: System) -> np.ndarray:
    """(3 beams, k): the rigid motions the joints leave free, as coefficients of rigid_modes."""
    modes = rigid_modes(system)
    d = system.D.tocsc()
    if system.n == 0:
        return np.zeros((modes.shape[1], 0))
    lu = spla.splu((d.T @ d).tocsc())
    y = (d.T @ modes).tocsc()
    gram = np.eye(modes.shape[1])
    for first in range(0, modes.shape[1], CHUNK):
        chunk = y[:, first : first + CHUNK].toarray()
        gram[:, first : first + CHUNK] -= y.T @ lu.solve(chunk)
    values, vectors = np.linalg.eigh(0.5 * (gram + gram.T))
    free = vectors[:, values < FREE]
    servos = servo_rows(system)
    if free.shape[1] and servos.shape[0]:  # keep the motions that no servo resists
        turned = servos @ (modes @ free)
        _, singular, right = np.linalg.svd(turned)
        rank = int(np.sum(singular > np.sqrt(FREE) * max(singular.max(initial=0.0), 1.0)))
        free = free @ right[rank:].T
    return free


def servo_rows(system: System) -> np.ndarray:
    """(servos, n_full): the change of each servo's angle (theta(at) - theta(base)) per change
    of the coordinates at the reference; a motor without stiffness holds nothing."""
    rows = []
    for motor in getattr(system.model, "motors", ()):
        if not getattr(motor, "stiffness", 0.0):
            continue
        row = np.zeros(system.n_full)
        for point, sign in ((motor.at, 1.0), (motor.base, -1.0)):
            if point is None:
                continue
            dofs, _, sp = system.point_rows(point)
            slope = sp @ system.q_reference[dofs]
            row[dofs] += sign * (slope[0] * sp[1] - slope[1] * sp[0]) / (slope @ slope)
        rows.append(row)
    return np.array(rows).reshape(len(rows), system.n_full)


def not_held(system: System) -> str:
    """Why the joints do not hold the model ("" when they do), for a static analysis."""
    free = free_motions(system)
    if free.shape[1] == 0:
        return ""
    model = system.model
    jointed = {p.beam for j in model.joints for p in (j.at, j.other) if p is not None}
    moving = [
        beam.name
        for b, beam in enumerate(model.beams)
        if np.linalg.norm(free[3 * b : 3 * b + 3]) > 1e-6
    ]
    loose = [name for name in moving if name not in jointed]
    k = free.shape[1]
    if loose:
        where = f"no joint holds beam {loose[0]!r}" + (
            f", nor {len(loose) - 1} more beams" if len(loose) > 1 else ""
        )
    else:
        where = f"beam {moving[0]!r} can still move as a rigid body, e.g. turn about a single pin"
    holders = "the joints and servos" if servo_rows(system).shape[0] else "the joints"
    return (
        f"the model is not held: {holders} leave {k} rigid-body motion{'s' * (k != 1)} free: "
        f"{where}; a static analysis needs joints that fix every beam to the ground, "
        "directly or through other beams, e.g. a clamp at one end"
    )


def require_held(system: System) -> None:
    """Raise ModelError (subject "joints") when the joints do not hold the model."""
    reason = not_held(system)
    if reason:
        raise ModelError(reason, ("joints",))
