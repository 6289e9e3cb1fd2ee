"""Ground reactions: the force (and clamp moment) the ground applies at each pin and clamp.

The constraint forces C^T lambda balance M q'' + Q_elastic - Q_applied; lambda follows by
least squares over all joint equations, vectorized over the stored samples.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sps

from .element_inputs import kernel_inputs
from .model import N_DOF
from .probes import point_states, sample_chunks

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
    over the samples (with machines: their forces too).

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
    if system.moment_loads:  # moments depend on q (point forces included)
        balance -= system.applied_force(q, factors, False, 0.0)[0]
    else:
        force_columns = [k for k, ld in enumerate(system.model.loads) if ld.type == "force"]
        for (_, vector), k in zip(system.point_forces, force_columns, strict=True):
            balance -= factors[:, k : k + 1] * vector[None, :]
    if system.machines is not None:
        balance += _machine_forces(system, time, q, qd, factors, gravity_factor, dynamic)
    if dynamic and (system.rotating or system.machines is not None):
        balance += _inertia(system, np.asarray(time, float), q, qd, balance)
    elif dynamic:
        inertia_rhs = np.zeros((ns, system.n_full))
        balance_reduced = system.DT @ balance.T
        mass_lu = system.derived("mass_lu", (), lambda: system.layout.factor(system.mass_storage))
        reduced_acceleration = -system.layout.solve(mass_lu, np.asfortranarray(balance_reduced))
        acceleration = (system.D @ reduced_acceleration).T + inertia_rhs
        balance += (system.full_mass @ acceleration.T).T
    return balance


def _machine_forces(system, time, q, qd, factors, gravity_factor, dynamic) -> np.ndarray:
    """The machines' configuration forces of every sample and, dynamic, their damping and the
    bodies' velocity terms (at zero acceleration), (samples, n_full)."""
    machines = system.machines
    time = np.asarray(time, float)
    load_factor = None if dynamic else time
    total = machines.configuration(q, time, load_factor, factors, gravity_factor, False)[0]
    if dynamic:
        v = np.zeros_like(q) if qd is None else qd
        total += machines.dynamic(q, v, np.zeros_like(q), time, None)[0]
    return total


def _inertia(
    system: System, time: np.ndarray, q: np.ndarray, qd: np.ndarray | None, forces: np.ndarray
) -> np.ndarray:
    """M q'' of every sample, with q'' from the equations of motion, when the mass differs
    from sample to sample (driven clamps, rigid bodies) or includes the bodies' masses.

    q'' = T D a + 2 T' D v + T'' qt with Mbar a = -D^T T^T (forces + M (2 T' D v + T'' qt))
    (T = I without driven clamps); M includes the bodies' masses. Chunks of samples, each
    assembled and solved in a few vectorized calls.
    """
    v = np.zeros_like(q) if qd is None else qd
    out = np.empty_like(forces)
    width = max(system.layout.size, system.n_elements * N_DOF * N_DOF)
    for chunk in sample_chunks(len(q), width):
        out[chunk] = _chunk_inertia(system, time[chunk], q[chunk], v[chunk], forces[chunk])
    return out


def _chunk_inertia(system, t, q, v, forces) -> np.ndarray:
    """M q'' of a chunk of samples (see _inertia): one constant LU without driven clamps or
    rigid bodies, else every sample's reduced mass assembled and solved at once."""
    frames, machines = system.frames, system.machines
    bodies = None if machines is None else machines.bodies
    body_blocks = None if bodies is None else bodies.mass_blocks(q)  # (samples, bodies, 8, 8)

    def mass_times(x: np.ndarray) -> np.ndarray:  # M x of sample rows, bodies included
        y = (system.full_mass @ x.T).T
        if body_blocks is not None:
            rows = np.einsum("sbij,sbj->sbi", body_blocks, x[:, bodies.dofs])
            y += system.scatter(rows, bodies.dofs)
        return y

    turning = 0.0
    if frames is not None:
        qt = frames.to_frame(q, t)
        vt = frames.to_frame(v - frames.frame_velocity(qt, t), t)
        turning = frames.frame_acceleration(qt, vt, t)
        rhs = system.reduce(forces + mass_times(turning), t)
    else:
        rhs = system.reduce(forces)
    layout = system.layout
    if frames is None and (bodies is None or not bodies.rigid):  # one constant mass matrix
        lu = system.derived(
            "reactions.machine_mass_lu", system.model_state(), lambda: _constant_mass(system)
        )
        reduced = -layout.solve(lu, np.asfortranarray(rhs.T)).T
    else:
        blocks = system.element_mass
        if bodies is not None:
            blocks = blocks + machines.mass_blocks(q)
        storages = system.assemble_matrix(blocks, t=t if frames is not None else np.zeros(len(q)))
        reduced = -layout.solve_samples(storages, rhs)
    acceleration = (system.D @ reduced.T).T
    if frames is not None:
        acceleration = frames.to_full(acceleration, t) + turning
    return mass_times(acceleration)


def _constant_mass(system: System):
    """The LU of the reduced mass, the bodies' (point masses') included: no driven clamp."""
    storage = system.mass_storage
    blocks = system.machines.mass_blocks(np.asarray(system.q_reference, float))
    if blocks is not None:
        storage = storage + system.assemble_matrix(blocks)
    return system.layout.factor(storage)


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
        forces = system.frames.to_frame(forces, frame_times)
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
            turn = system.frames.rotations(frame_times)[:, k]
            slope_force = np.einsum("sij,sj->si", turn, slope_force)
        moment = slope[:, 0] * slope_force[:, 1] - slope[:, 1] * slope_force[:, 0]  # r' x force
        out[names[j]] = np.c_[multipliers[:, joint_rows[:2]], moment]
    return out
