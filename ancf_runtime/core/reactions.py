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
    system: System,
    time: np.ndarray,
    q: np.ndarray,
    dynamic: bool,
    static_factor: bool,
    qd: np.ndarray | None = None,
) -> np.ndarray:
    """M q'' + Q_elastic - Q_applied for every sample, shaped (n_samples, n_full), vectorized
    (with machines: their forces too, sample by sample).

    q'' comes from the equations of motion (dynamic) or is zero (static).
    """
    ns, ne = len(q), system.n_elements
    rows = np.ascontiguousarray(q[:, system.element_dofs].reshape(ns * ne, 8))
    forces = np.empty((ns * ne, 8))
    for group in system.groups:
        kernel = group.module.elastic_force
        inputs = kernel_inputs(system, group, kernel, repeat=ns)
        if len(system.groups) == 1:  # all the elements, in order: the rows as they are
            kernel(rows, *inputs, forces, None)
            continue
        index = (np.arange(ns)[:, None] * ne + group.elements[None, :]).ravel()
        out = np.empty((len(index), 8))
        kernel(np.ascontiguousarray(rows[index]), *inputs, out, None)
        forces[index] = out
    flat = (np.arange(ns)[:, None, None] * system.n_full + system.element_dofs[None]).ravel()
    balance = np.bincount(flat, weights=forces.ravel(), minlength=ns * system.n_full).reshape(
        ns, system.n_full
    )
    factors = np.array(
        [system.static_factors(t) if static_factor else system.load_factors(t) for t in time]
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
    if system.machines is not None:
        return _machine_balance(system, time, q, qd, balance, factors, gravity_factor, dynamic)
    if dynamic and system.rotating:
        for i, t in enumerate(time):
            balance[i] += _rotating_inertia(system, float(t), q[i], qd[i], balance[i], None)
    elif dynamic:
        inertia_rhs = np.zeros((ns, system.n_full))
        balance_reduced = system.DT @ balance.T
        mass_lu = system.derived("mass_lu", (), lambda: system.layout.factor(system.mass_storage))
        reduced_acceleration = -system.layout.solve(mass_lu, np.asfortranarray(balance_reduced))
        acceleration = (system.D @ reduced_acceleration).T + inertia_rhs
        balance += (system.full_mass @ acceleration.T).T
    return balance


def _rotating_inertia(
    system: System,
    t: float,
    q: np.ndarray,
    qd: np.ndarray,
    forces: np.ndarray,
    body_mass: sps.csr_matrix | None,
) -> np.ndarray:
    """M q'' of a sample with driven clamps: q'' = T D a + 2 T' D v + T'' qt, with a from
    Mbar(t) a = -D^T T^T (forces + M (2 T' D v + T'' qt)); M includes the bodies' masses."""
    frames = system.frames
    qt = frames.to_frame(q, t)
    vt = frames.to_frame(qd - frames.frame_velocity(qt, t), t)
    turning = frames.frame_acceleration(qt, vt, t)
    mass = system.full_mass if body_mass is None else system.full_mass + body_mass
    storage = system.assemble_matrix(system.element_mass, t=t)
    if body_mass is not None:
        blocks = system.machines.mass_blocks(q)
        storage = storage + system.assemble_matrix(blocks, t=t)
    reduced = -system.layout.solve(
        system.layout.factor(storage), system.reduce(forces + mass @ turning, t)
    )
    return mass @ (frames.to_full(system.D @ reduced, t) + turning)


def _machine_balance(system, time, q, qd, balance, factors, gravity_factor, dynamic):
    """The balance of a model with machines: their configuration forces and, dynamic, their
    damping and the bodies' inertia, with q'' from M(q) q'' = -(forces), sample by sample."""
    machines = system.machines
    zero = np.zeros(system.n_full)
    for i, t in enumerate(time):
        load_factor = None if dynamic else float(t)
        balance[i] += machines.configuration(
            q[i], float(t), load_factor, factors[i], gravity_factor[i], False
        )[0]
        if not dynamic:
            continue
        v = zero if qd is None else qd[i]
        balance[i] += machines.dynamic(q[i], v, zero, float(t), None)[0]
        mass = system.mass_storage
        blocks = machines.mass_blocks(q[i])
        body_mass = None
        if blocks is not None:
            r = np.repeat(system.element_dofs, 8, axis=1).ravel()
            c = np.tile(system.element_dofs, (1, 8)).ravel()
            body_mass = sps.csr_matrix(
                (blocks.ravel(), (r, c)), shape=(system.n_full, system.n_full)
            )
        if system.rotating:
            balance[i] += _rotating_inertia(system, float(t), q[i], v, balance[i], body_mass)
            continue
        if blocks is not None:
            mass = mass + system.assemble_matrix(blocks)
        reduced = -system.layout.solve(system.layout.factor(mass), system.DT @ balance[i])
        acceleration = system.D @ reduced
        balance[i] += system.full_mass @ acceleration
        if body_mass is not None:
            balance[i] += body_mass @ acceleration
    return balance


def _joints(system: System) -> tuple[sps.csr_matrix, np.ndarray]:
    """C (every joint equation's row over the full coordinates) and C C^T, once per System."""
    rows = system.constraint_rows
    r_idx = [r for r, row in enumerate(rows) for _ in row.coefficients]
    c_idx = [k for row in rows for k in row.coefficients]
    vals = [v for row in rows for v in row.coefficients.values()]
    C = sps.csr_matrix((vals, (r_idx, c_idx)), shape=(len(rows), system.n_full))
    return C, (C @ C.T).toarray()


def ground_reactions(
    system: System,
    time: np.ndarray,
    q: np.ndarray,
    dynamic: bool,
    static_factor: bool,
    qd: np.ndarray | None = None,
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
    C, normal = system.derived(
        "reactions.joint_matrix", system.model_state(), lambda: _joints(system)
    )
    forces = balance(system, time, q, dynamic, static_factor, qd)
    frame_times = np.asarray(time, float) if dynamic else np.zeros(len(q))  # statics: t = 0
    if system.rotating:  # the joint rows hold in the drives' frames: qt = T^T q
        forces = np.array(
            [system.frames.to_frame(f, t) for f, t in zip(forces, frame_times, strict=True)]
        )
    multipliers = np.linalg.lstsq(normal, (C @ forces.T), rcond=None)[0].T
    out = {}
    names = system.model.joint_names()
    for j in grounded:
        joint_rows = [r for r, row in enumerate(rows) if row.joint == j]
        joint = system.model.joints[j]
        if joint.type == "slider":  # the normal force lambda n of the line on the point
            dx, dy = joint.direction
            normal = np.array([-dy, dx]) / np.hypot(dx, dy)
            out[f"joint{j}"] = multipliers[:, joint_rows[:1]] * normal[None, :]
            continue
        if joint.type != "clamp":
            out[names[j]] = multipliers[:, joint_rows[:2]]
            continue
        slope = point_states(system, q, joint.at)[:, 2:]
        slope_force = sum(
            multipliers[:, [r]] * rows[r].slope_direction[None, :] for r in joint_rows[2:]
        )
        if joint.rotation is not None:  # the slope force acts in the drive's frame
            k = system.frames.joints.index(j)
            turn = np.array([system.frames.rotations(t)[k] for t in frame_times])
            slope_force = np.einsum("sij,sj->si", turn, slope_force)
        moment = slope[:, 0] * slope_force[:, 1] - slope[:, 1] * slope_force[:, 0]  # r' x force
        out[names[j]] = np.c_[multipliers[:, joint_rows[:2]], moment]
    return out
