"""The result assembly vectorized over the samples equals the per-sample formulas.

reactions.balance assembles M q'' + Q_elastic - Q_applied (machines included) for all stored
samples at once; here it is checked against a straightforward reference that walks the
samples one by one with the per-state System functions (the formula main used), on the
shipped machine scenes: the slider crank (a driven clamp and a point mass), the two-link arm
(servos, Kelvin-Voigt damping, a rigid payload) and the spin-up beam (a driven clamp alone).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import scipy.sparse as sps

from ancf_runtime import Load, System
from ancf_runtime.app.pipeline import analyse
from ancf_runtime.core import reactions
from ancf_runtime.core.linalg import MatrixLayout
from ancf_runtime.core.probes import Probe, evaluate_probe
from benchmarks import cases

SCENES = {  # short runs: every stored sample of the first part of each motion
    "flexible_slider_crank": ("solver.end_time=0.04",),
    "two_link_arm": ("solver.end_time=0.4",),
    "spin_up_beam": ("solver.end_time=1.0",),
}


def _reference_balance(system, time, q, qd) -> np.ndarray:
    """The dynamic balance sample by sample: the elastic, applied and machine forces of each
    state, plus M q'' with q'' from the reduced mass of that state (bodies, driven clamps)."""
    machines, frames = system.machines, system.frames
    out = np.empty_like(q)
    zero = np.zeros(system.n_full)
    for i, t in enumerate(np.asarray(time, float)):
        factors = system.load_factors(t)
        elastic, _ = system.elastic_forces(q[i], False)
        forces = system.scatter(elastic) - system.applied_force(q[i], factors, False)[0]
        body_mass = None
        storage = system.assemble_matrix(system.element_mass, t=t)
        if machines is not None:
            forces = forces + machines.configuration(q[i], t, None, factors, 1.0, False)[0]
            forces = forces + machines.dynamic(q[i], qd[i], zero, t, None)[0]
            blocks = machines.mass_blocks(q[i])
            if blocks is not None:
                r = np.repeat(system.element_dofs, 8, axis=1).ravel()
                c = np.tile(system.element_dofs, (1, 8)).ravel()
                body_mass = sps.csr_matrix((blocks.ravel(), (r, c)), shape=(q.shape[1],) * 2)
                storage = storage + system.assemble_matrix(blocks, t=t)
        mass = system.full_mass if body_mass is None else system.full_mass + body_mass
        turning = zero
        if frames is not None:
            qt = frames.to_frame(q[i], t)
            vt = frames.to_frame(qd[i] - frames.frame_velocity(qt, t), t)
            turning = frames.frame_acceleration(qt, vt, t)
        rhs = system.reduce(forces + mass @ turning, t)
        reduced = -system.layout.solve(system.layout.factor(storage), rhs)
        acceleration = system.D @ reduced
        if frames is not None:
            acceleration = frames.to_full(acceleration, t)
        out[i] = forces + mass @ (acceleration + turning)
    return out


@functools.cache
def _run(name: str):
    scene, system = cases.scene_system(name, *SCENES[name])
    result = analyse(scene, system)
    assert result.ok and len(result.time) > 50
    return name, scene, system, result


@pytest.fixture(params=list(SCENES))
def run(request):
    return _run(request.param)


def test_balance_equals_the_per_sample_formula(run) -> None:
    """All samples at once equal the reference walk to round-off (1e-12 of the largest)."""
    _, _, system, result = run
    expected = _reference_balance(system, result.time, result.q, result.qd)
    got = reactions.balance(system, result.time, result.q, True, False, result.qd)
    scale = np.abs(expected).max()
    assert scale > 0
    assert np.abs(got - expected).max() <= 1e-12 * scale


def test_reactions_of_the_reference_balance(run) -> None:
    """The ground reactions are the least-squares multipliers of the reference balance,
    turned into the drives' frames sample by sample (each grounded joint's first rows)."""
    _, _, system, result = run
    got = reactions.ground_reactions(system, result.time, result.q, True, False, result.qd)
    forces = _reference_balance(system, result.time, result.q, result.qd)
    if system.frames is not None:
        forces = np.array(
            [system.frames.to_frame(f, t) for f, t in zip(forces, result.time, strict=True)]
        )
    C, normal = reactions._joints(system)
    multipliers = np.linalg.lstsq(normal, C @ forces.T, rcond=None)[0].T
    rows = system.constraint_rows
    for j, joint in enumerate(system.model.joints):
        if not joint.grounded or joint.type == "slider":
            continue
        first = [r for r, row in enumerate(rows) if row.joint == j][:2]
        name = system.model.joint_names()[j]
        scale = np.abs(multipliers[:, first]).max()
        assert np.abs(got[name][:, :2] - multipliers[:, first]).max() <= 1e-12 * scale


def test_motor_torque_probe_equals_the_per_sample_kernel() -> None:
    """The servo torque probe of all samples at once equals one kernel call per sample."""
    _, _, system, result = _run("two_link_arm")
    motors = system.machines.motors
    servos = motors.grounded
    got = evaluate_probe(
        system, Probe("s", "motor_torque", None, motor="shoulder"), result.q, result.qd, result.time
    )[:, 0]
    k = servos.indices.index(motors.names.index("shoulder"))
    expected = []
    for s, t in enumerate(result.time):
        angle, rate = motors._references(servos.indices, float(t), None)
        _, state, _ = servos(
            result.q[s], result.qd[s], angle, rate, servos.stiffness, servos.damping, None
        )
        expected.append(state[k, 1])
    np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("name", ["flexible_slider_crank", "spin_up_beam"])
def test_frames_at_many_times_equal_one_time_each(name: str) -> None:
    """Rotations, to_frame and the projected mass at an array of times equal the per-time
    calls exactly (the same arithmetic, batched)."""
    _, _, system, result = _run(name)
    frames = system.frames
    t, q = result.time[::7], result.q[::7]
    np.testing.assert_array_equal(frames.rotations(t), [frames.rotations(float(x)) for x in t])
    np.testing.assert_array_equal(
        frames.to_frame(q, t), [frames.to_frame(row, float(x)) for row, x in zip(q, t, strict=True)]
    )
    storages = system.assemble_matrix(system.element_mass, t=t)
    np.testing.assert_array_equal(
        storages, [system.assemble_matrix(system.element_mass, t=float(x)) for x in t]
    )


@pytest.mark.parametrize("kind", ["dense", "banded", "sparse"])
def test_solve_samples_solves_every_sample(kind) -> None:
    """MatrixLayout.solve_samples returns A_s^-1 b_s of every sample in every storage kind."""
    rng = np.random.default_rng(3)
    n = 12
    rows, cols = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    band = np.abs(rows - cols) <= 2
    layout = MatrixLayout(n, rows[band], cols[band], force=kind)
    samples = 5
    values = rng.normal(size=(samples, band.sum())) + 10.0 * (rows[band] == cols[band])
    storages = layout.assemble_samples(values)
    for s in range(samples):
        np.testing.assert_array_equal(storages[s], layout.assemble(values[s]))
    rhs = rng.normal(size=(samples, n))
    x = layout.solve_samples(storages, rhs)
    for s in range(samples):
        dense = layout.to_sparse(storages[s]).toarray()
        np.testing.assert_allclose(dense @ x[s], rhs[s], rtol=0, atol=1e-12)


def test_moment_loads_of_all_samples_equal_one_call_each() -> None:
    """The roll-up's tip moment, with a point force beside it, over all samples of a static
    run: applied_force of all the sample rows equals applied_force state by state."""
    scene, _ = cases.scene_system("cantilever_rollup", "solver.load_steps=6")
    moment = scene.model.loads[0]
    scene.model.loads.append(Load("force", moment.at, (0.0, -1.0)))
    system = System(scene.model)
    result = analyse(scene, system)
    assert result.ok and len(result.time) == 7
    factors = np.array([system.static_factors(t) for t in result.time])
    got = system.applied_force(result.q, factors, False, 0.0)[0]
    expected = [
        system.applied_force(q, f, False, 0.0)[0] for q, f in zip(result.q, factors, strict=True)
    ]
    np.testing.assert_array_equal(got, expected)
    assert np.abs(got).max() > 1e3  # the moment's couple on the tip element
