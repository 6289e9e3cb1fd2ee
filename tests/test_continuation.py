"""Arc-length continuation against closed forms: a snap-through and a post-buckled column.

The two-bar (von Mises) truss: two straight bars, pinned to the ground at (-a, 0) and (a, 0) and
to each other at the apex (0, h), loaded down at the apex. Pinned bars stay straight, so the
element represents them exactly and the path is the closed form of the Green-Lagrange bar,
P(w) = EA (2 h w - w^2)(h - w) / l0^3 (w the apex deflection, l0 the bar length): a limit point
at w = h (1 - 1/sqrt 3), P_max = 2 EA h^3 / (3 sqrt 3 l0^3), an unstable branch down to
w = h (1 + 1/sqrt 3) and the inverted, stable branch beyond.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

from ancf_runtime.app.pipeline import run_scene
from ancf_runtime.solvers.continuation import solve_arc_length
from benchmarks.cases import SCENES
from benchmarks.structures import (
    TRUSS,
    TRUSS_BAR,
    TRUSS_RISE,
    column,
    post_buckled_column,
    truss,
    truss_force,
    truss_limit,
)

RISE = TRUSS_RISE
P_MAX = truss_limit(TRUSS.axial_stiffness, TRUSS_RISE, TRUSS_BAR)


def path_force(w: np.ndarray) -> np.ndarray:
    return truss_force(w, TRUSS.axial_stiffness, TRUSS_RISE, TRUSS_BAR)


def test_snap_through_follows_the_closed_form_path() -> None:
    """Every converged state lies on P(w) (to 1e-12 of P_max), the load factor rises to the limit
    point and falls, the states between the two extremes have one negative eigenvalue and the
    others none, and the path ends on the inverted branch at the full load."""
    load = 1.5
    system = truss(load)
    solution = solve_arc_length(system, max_load_step=0.1)
    assert solution.ok, solution.message
    w = RISE - solution.q[:, 4 * 2 + 1]  # the apex: node 2 of the left bar
    assert np.abs(solution.load_factor * load * P_MAX - path_force(w)).max() < 1e-12 * P_MAX
    assert np.all(np.diff(solution.path_length) > 0)
    falling = (w > RISE * (1 - 1 / math.sqrt(3))) & (w < RISE * (1 + 1 / math.sqrt(3)))
    assert np.array_equal(solution.negative_eigenvalues, falling.astype(int))
    assert falling.any() and solution.load_factor.min() < 0  # the path went through P < 0
    rising = solution.load_factor[w < RISE * (1 - 1 / math.sqrt(3))] * load  # in P_max
    assert 0.9 < rising.max() < 1.0
    final = brentq(lambda x: path_force(x) - load * P_MAX, 2 * RISE, 3 * RISE, xtol=1e-15)
    assert solution.load_factor[-1] == 1.0 and w[-1] == pytest.approx(final, rel=1e-9)


def test_arc_length_follows_the_post_buckled_column() -> None:
    """Twice the Euler load with a side force 1e-4 P: the stable elastica, sway 2k/K(k) and
    axial tip position 2E(k)/K(k) - 1 (Timoshenko & Gere) within 1e-3 (the imperfection)."""
    system, beam = column(16, 2.0, 1e-4)
    solution = solve_arc_length(system)
    assert solution.ok and np.all(solution.negative_eigenvalues == 0)
    tip = (
        system.shape_rows(system.locate(beam.end_point))[0]
        @ solution.final[system.element_dofs[-1]]
    )
    sway, axial = post_buckled_column(2.0)
    assert abs(tip[1]) == pytest.approx(sway, rel=1e-3)
    assert tip[0] == pytest.approx(axial, abs=1e-3)


def test_arc_length_and_load_stepping_agree_on_the_elastica() -> None:
    stepped = run_scene(SCENES / "cantilever_elastica.toml")
    followed = run_scene(SCENES / "cantilever_elastica.toml", ['solver.continuation="arc-length"'])
    assert stepped.ok and followed.ok and followed.method == "arc-length"
    assert np.abs(followed.probes["tip"][-1] - stepped.probes["tip"][-1]).max() < 1e-8
    assert followed.extra["path_length"].shape == followed.time.shape


def test_max_load_step_and_max_steps_bound_the_path() -> None:
    system = truss(1.5)
    capped = solve_arc_length(system, max_load_step=0.1)
    assert capped.ok and np.abs(np.diff(capped.load_factor)).max() <= 0.1 * (1 + 1e-9)
    short = solve_arc_length(system, max_steps=3)
    assert short.status == "failed" and short.stats.steps == 3
    assert "after 3 steps" in short.message and "max_steps" in short.message


def test_cli_writes_the_path_and_its_plot(tmp_path) -> None:
    """`ancf run` with continuation = "arc-length": the path in result.npz and its plot."""
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "ancf_runtime.app.cli",
            "run",
            str(SCENES / "cantilever_elastica.toml"),
            "--out",
            str(tmp_path),
            "--set",
            'solver.continuation="arc-length"',
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    data = np.load(tmp_path / "result.npz")
    for key in ("load_factor", "path_length", "negative_eigenvalues"):
        assert data[key].shape == data["load_factor"].shape
    assert (tmp_path / "load_displacement.png").is_file()
