"""Ground reactions: the force (and clamp moment) the ground applies at each pin and clamp.

The constraint forces C^T lambda balance M q'' + Q_elastic - Q_applied; lambda follows by
least squares over all joint equations, vectorized over the stored samples.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sps

from .element_inputs import kernel_inputs
from .probes import point_states

if TYPE_CHECKING:
    from .system import System


def balance(
    system: System, time: np.ndarray, q: np.ndarray, dynamic: bool, static_factor: bool
) -> np.ndarray:
    """M q'' + Q_elastic - Q_applied for every sample, shaped (n_samples, n_full), vectorized.

    q'' comes from the equations of motion (dynamic) or is zero (static).
    """
    ns, ne = len(q), system.n_elements
    rows = np.ascontiguousarray(q[:, system.element_dofs].reshape(ns * ne, 8))
    forces = np.empty((ns * ne, 8))
    for group in system.groups:
        index = (np.arange(ns)[:, None] * ne + group.elements[None, :]).ravel()
        out = np.empty((len(index), 8))
        kernel = group.module.elastic_force
        inputs = kernel_inputs(system, group, kernel, repeat=ns)
        kernel(np.ascontiguousarray(rows[index]), *inputs, out, None)
        forces[index] = out
    flat = (np.arange(ns)[:, None, None] * system.n_full + system.element_dofs[None]).ravel()
    balance = np.bincount(flat, weights=forces.ravel(), minlength=ns * system.n_full).reshape(
        ns, system.n_full
    )
    factors = np.array(
        [
            np.full(len(system.model.loads), t) if static_factor else system.load_factors(t)
            for t in time
        ]
    )
    gravity_factor = time if static_factor else np.ones(ns)
    if system.model.gravity != (0.0, 0.0):
        balance -= gravity_factor[:, None] * system.gravity_force[None, :]
    if system.moment_loads:  # moments depend on q: one call per sample (forces included)
        for i in range(ns):
            balance[i] -= system.applied_force(q[i], factors[i], False, 0.0)[0]
    else:
        force_columns = [k for k, ld in enumerate(system.model.loads) if ld.type == "force"]
        for (_, vector), k in zip(system.point_forces, force_columns, strict=True):
            balance -= factors[:, k : k + 1] * vector[None, :]
    if dynamic:
        inertia_rhs = np.zeros((ns, system.n_full))
        if system.time_dependent:
            second = np.array([system.constraint_rhs(t)[2] for t in time])
            inertia_rhs = (system.P @ second.T).T
            balance_reduced = system.DT @ (balance + (system.full_mass @ inertia_rhs.T).T).T
        else:
            balance_reduced = system.DT @ balance.T
        mass_lu = system.layout.factor(system.mass_storage)
        reduced_acceleration = -system.layout.solve(mass_lu, np.asfortranarray(balance_reduced))
        acceleration = (system.D @ reduced_acceleration).T + inertia_rhs
        balance += (system.full_mass @ acceleration.T).T
    return balance


def ground_reactions(
    system: System, time: np.ndarray, q: np.ndarray, dynamic: bool, static_factor: bool
) -> dict:
    """Force (and clamp moment) that the ground applies at each pin and clamp, per sample:
    joint name (Model.joint_names) -> [Fx, Fy] (N) of a pin, [Fx, Fy, M] (N, N, N m) of a clamp.

    The constraint forces C^T lambda balance M q'' + Q_elastic - Q_applied; lambda is found by
    least squares over all joint equations, then read off at the grounded joints.
    """
    rows = system.constraint_rows
    grounded = [j for j, joint in enumerate(system.model.joints) if joint.grounded]
    if not grounded or len(q) == 0:
        return {}
    r_idx = [r for r, row in enumerate(rows) for _ in row.coefficients]
    c_idx = [k for row in rows for k in row.coefficients]
    vals = [v for row in rows for v in row.coefficients.values()]
    C = sps.csr_matrix((vals, (r_idx, c_idx)), shape=(len(rows), system.n_full))
    normal = (C @ C.T).toarray()
    multipliers = np.linalg.lstsq(
        normal, (C @ balance(system, time, q, dynamic, static_factor).T), rcond=None
    )[0].T
    out = {}
    names = system.model.joint_names()
    for j in grounded:
        joint_rows = [r for r, row in enumerate(rows) if row.joint == j]
        joint = system.model.joints[j]
        if joint.type != "clamp":
            out[names[j]] = multipliers[:, joint_rows[:2]]
            continue
        slope = point_states(system, q, joint.at)[:, 2:]
        slope_force = sum(
            multipliers[:, [r]] * rows[r].slope_direction[None, :] for r in joint_rows[2:]
        )
        moment = slope[:, 0] * slope_force[:, 1] - slope[:, 1] * slope_force[:, 0]  # r' x force
        out[names[j]] = np.c_[multipliers[:, joint_rows[:2]], moment]
    return out
