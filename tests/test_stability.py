"""Stability in every static result, the static stretch limit, and modes that keep their sign.

The column is the slender beam of test_static (L/h = 100) clamped at its start and pushed along
its axis at its end: fixed-free, Euler load P_cr = pi^2 EI / (4 L^2). Above it the straight
column is an equilibrium with one negative eigenvalue of the tangent stiffness per Euler load
passed (P_k = (2k - 1)^2 P_cr); the post-buckled elastica (Timoshenko & Gere) is the stable one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sps

from ancf_runtime import Beam, Joint, Model, RunFailedWarning, System
from ancf_runtime.app.pipeline import run_scene
from ancf_runtime.solvers import inertia
from ancf_runtime.solvers.dynamics.problem import STRETCH_LIMIT
from ancf_runtime.solvers.modal import solve_modes
from ancf_runtime.solvers.static import STABILITY_RESOLUTION, solve_static
from benchmarks.cases import SCENES
from benchmarks.structures import column, post_buckled_column


# ---------------------------------------------------------------------------- inertia
@pytest.mark.parametrize("dense", [True, False])
def test_inertia_counts_the_negative_eigenvalues(monkeypatch, dense: bool) -> None:
    """LDL^T (dense) and symmetric SuperLU (sparse) count as many negatives as eigvalsh."""
    if not dense:
        monkeypatch.setattr(inertia, "DENSE_LIMIT", 0)
    rng = np.random.default_rng(3)
    n = 300
    main = np.linspace(-2.0, 6.0, n) + 0.3 * rng.normal(size=n)
    band = sps.diags([main, rng.normal(size=n - 1), 0.2 * rng.normal(size=n - 2)], [0, 1, 2])
    matrix = (band + band.T).tocsc()
    expected = int(np.count_nonzero(scipy.linalg.eigvalsh(matrix.toarray()) < 0))
    assert inertia.negative_count(matrix) == expected > 0


# ---------------------------------------------------------------------------- static
def test_load_stepping_follows_the_stable_post_buckled_branch() -> None:
    """1.15 P_cr with a side force 1e-4 P: every step stays stable (none jumps over the knee onto
    the straight, unstable branch), and the tip sways as the elastica's (within 1 %)."""
    system, beam = column(16, 1.15, 1e-4)
    solution = solve_static(system)
    assert solution.ok, solution.message
    assert np.all(solution.negative_eigenvalues == 0)
    tip = (
        system.shape_rows(system.locate(beam.end_point))[0]
        @ solution.final[system.element_dofs[-1]]
    )
    assert abs(tip[1]) == pytest.approx(post_buckled_column(1.15)[0], rel=1e-2)
    modes = solve_modes(system, modes=2, qbar=solution.qbar[-1])
    assert modes.negative_eigenvalues == 0 and np.all(modes.omega_squared > 0)


def test_straight_column_above_the_euler_load_is_reported_unstable() -> None:
    """Without an imperfection the column stays straight: the solve fails at the unstable final
    state and names the load factor where stability was lost, 1/1.15 within the bisection's
    resolution and the discretization (measured 0.869664 against 0.869565)."""
    system, _ = column(16, 1.15)
    solution = solve_static(system)
    assert solution.status == "failed"
    lost = solution.extra()["stability_lost_at"]
    assert lost == pytest.approx(1 / 1.15, abs=2 * STABILITY_RESOLUTION)
    assert "unstable" in solution.message and f"and {lost:.6g} (unstable)" in solution.message
    assert "follow_unstable" in solution.message
    followed = solve_static(system, follow_unstable=True)
    assert followed.ok and followed.negative_eigenvalues[-1] == 1
    modes = solve_modes(system, modes=3, qbar=followed.qbar[-1])
    assert modes.negative_eigenvalues == 1 and modes.unstable.tolist() == [True, False, False]
    assert modes.omega_squared[0] < 0 and modes.frequencies_hz[0] < 0  # never 0 Hz


@pytest.mark.parametrize(("ratio", "negatives"), [(0.5, 0), (5.0, 1), (12.0, 2), (30.0, 3)])
def test_negative_eigenvalues_count_the_euler_loads_passed(ratio: float, negatives: int) -> None:
    """The straight column at ratio P_cr has one negative eigenvalue per Euler load
    (1, 9, 25) x P_cr below the load."""
    system, _ = column(16, ratio)
    solution = solve_static(system, follow_unstable=True, load_steps=1)
    assert solution.ok and solution.negative_eigenvalues[-1] == negatives
    assert solve_modes(system, modes=4, qbar=solution.qbar[-1]).negative_eigenvalues == negatives


def test_a_stretch_no_beam_survives_fails_the_static_solve() -> None:
    """The elastica scene under a 1e12 N tip force: the solve stops at the first converged state
    with |r'| > 10, in the dynamic solvers' words, and keeps the states before."""
    with pytest.warns(RunFailedWarning, match=r"the static run failed \(kept to load factor"):
        result = run_scene(SCENES / "cantilever_elastica.toml", ["loads[0].value=[0.0, -1e12]"])
    assert result.status == "failed"
    assert f"(above {STRETCH_LIMIT:g}, a stretch no beam survives)" in result.message
    assert "static solve stopped at load factor" in result.message
    assert result.time[-1] < 1.0 and len(result.time) == len(result.extra["negative_eigenvalues"])
    tip = result.probes["tip"]
    assert np.abs(tip).max() < 10.0  # the kept states are physical


def test_max_load_step_caps_the_increment() -> None:
    """load_steps sets the first increment; max_load_step caps every one (easy steps grow)."""
    system, _ = column(8, 0.1, 1e-3)
    free = solve_static(system, load_steps=1000)
    capped = solve_static(system, load_steps=1000, max_load_step=0.05)
    assert free.ok and capped.ok
    assert free.stats.steps < 25
    assert np.diff(capped.load_factor).max() <= 0.05 + 1e-15 and capped.stats.steps >= 20


# ---------------------------------------------------------------------------- modes
def free_beam(elements: int, axial_ratio: float) -> System:
    """A free-free beam (L = 1 m) with EA L^2 / EI = axial_ratio."""
    area = 1e-4
    model = Model()
    model.add_beam(Beam("beam", (0, 0), (1, 0), elements, 1000.0, 1e9, area, area / axial_ratio))
    return System(model)


def test_rigid_modes_are_zero_to_round_off() -> None:
    """Three rigid-body modes of a free-free beam: omega^2 ~ 1e-18 of the stiffness scale (the
    shift-invert round-off), frequency 0, not unstable; then the first bending mode."""
    system = free_beam(16, 1e6)
    modes = solve_modes(system, modes=4)
    assert np.all(np.abs(modes.omega_squared[:3]) < 1e-4 * modes.round_off)
    assert np.all(modes.frequencies_hz[:3] == 0.0) and not modes.unstable.any()
    assert modes.negative_eigenvalues == 0
    omega = 4.730040744862704**2 * math.sqrt(1e9 * 1e-10 / (1000.0 * 1e-4))
    assert modes.angular_frequencies[3] == pytest.approx(omega, rel=2e-5)


def test_lowest_modes_of_slender_beams_keep_their_accuracy() -> None:
    """At EA L^2 / EI = 1e8 refining the mesh improves the first cantilever frequency at fourth
    order (dense eigh(K, M) made it worse: 8.8e-6, 1.0e-5, 3.3e-5); measured 1.3e-7, 7.7e-9,
    2.8e-10 at 16, 32, 64 elements."""
    area, ratio = 1e-4, 1e8
    omega = 1.8751040687119611**2 * math.sqrt(1e9 * area / ratio / (1000.0 * area))
    errors = []
    for elements in (16, 32, 64):
        model = Model()
        beam = model.add_beam(Beam("b", (0, 0), (1, 0), elements, 1000.0, 1e9, area, area / ratio))
        model.add_joint(Joint("clamp", beam.start_point))
        first = solve_modes(System(model), modes=1).angular_frequencies[0]
        errors.append(abs(first / omega - 1))
    assert errors[0] < 2e-7 and errors[1] < 1.5e-8 and errors[2] < 1e-9
    assert errors[0] / errors[1] > 10 and errors[1] / errors[2] > 10


def test_a_follower_tension_is_stable_though_its_symmetric_part_is_not() -> None:
    """A tangential follower pull at a cantilever's tip: EI w'''' = F w'' with w''(L) = w'''(L) = 0
    (the force turns with the tip, so it carries no shear) has no non-trivial solution for any
    F, so no divergence. The tangent is non-symmetric; its symmetric part has a negative
    eigenvalue here, which the stability count must not read: it counts the eigenvalues of
    (K, M) with a negative real part (0), and the static run ends ok."""
    from ancf_runtime import Load
    from ancf_runtime.solvers.inertia import negative_count, negative_eigenvalues

    model = Model()
    beam = model.add_beam(Beam("b", (0.0, 0.0), (1.0, 0.0), 4, 1e3, 1e9, 1e-4, 1e-10))
    model.add_joint(Joint("clamp", beam.start_point))
    force = 1e-3 * 1e9 * 1e-4  # F L^2 / EI = 1000
    model.add_load(Load("follower", beam.end_point, (force, 0.0)))
    system = System(model)
    solution = solve_static(system, load_steps=1)
    assert solution.ok, solution.message
    assert np.all(solution.negative_eigenvalues == 0)
    _, storage = system.residual(solution.qbar[-1], 0.0, jacobian=True)
    stiffness = system.layout.to_sparse(storage)
    stretch = 1 + force / (1e9 * 1e-4)  # |r'| under the pull
    skew = abs(stiffness - stiffness.T).max()  # the follower's load stiffness F / |r'|
    assert skew == pytest.approx(force / stretch, rel=1e-5)  # 1.5e-6: Green-Lagrange stretch
    assert negative_count(stiffness) >= 1  # the symmetric part would call it unstable
    assert negative_eigenvalues(stiffness, system.mass) == 0
