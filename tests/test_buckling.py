"""Linear buckling and modes about a static state against closed forms.

The columns here are axially very stiff (benchmarks.structures.STIFF: L/h = 1000, P_cr / EA
~ 1e-7), so that the extensible element buckles at the inextensible Euler loads up to the
discretization; the pinned-pinned end runs on a roller (a long stiff link).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ancf_runtime.app.pipeline import run_scene
from ancf_runtime.solvers.analyses import run_buckling, run_modes
from ancf_runtime.solvers.buckling import solve_buckling
from benchmarks.cases import SCENES
from benchmarks.structures import EULER_RATIOS, STIFF, column

EI = STIFF.bending_stiffness


@pytest.mark.parametrize("support", ["fixed-free", "pinned-pinned"])
def test_buckling_factors_are_the_euler_loads(support: str) -> None:
    """Factors of a unit-P_cr compression: 1, 9, 25 (fixed-free) and 1, 4, 9 (pinned-pinned).
    Measured errors at 16 elements: 9.5e-7, 1.8e-5, 1.0e-4 and 5.4e-6, 4.6e-5, 1.9e-4; the
    higher modes converge at fourth order, the first down to the beam's stretch (4 P/EA)."""
    ratios = EULER_RATIOS[support]
    errors = []
    for elements in (8, 16):
        system, _ = column(elements, 1.0, material=STIFF, support=support)
        solution = solve_buckling(system, modes=3)
        errors.append(np.abs(solution.factors / ratios - 1))
        assert solution.negative_eigenvalues == 0 and solution.load_factor == 0.0
    assert errors[1].max() < 3e-4 and errors[1][0] < 1e-5
    assert np.all(errors[0][1:] / errors[1][1:] > 8)  # about 2^4


def test_buckling_mode_shape_is_the_euler_shape() -> None:
    """The first fixed-free mode is w = 1 - cos(pi x / 2L) (shown relative to the tip)."""
    system, beam = column(16, 1.0, material=STIFF)
    shape = solve_buckling(system, modes=1).shapes[0]
    nodes = np.arange(beam.elements + 1)
    w = shape[4 * nodes + 1] / shape[4 * beam.elements + 1]
    x = nodes / beam.elements
    assert np.abs(np.abs(w) - (1 - np.cos(np.pi * x / 2))).max() < 1e-4


def test_buckling_about_a_static_state_gives_the_same_critical_factor() -> None:
    """About the static equilibrium at half the Euler load the critical load factor is still
    about 2 (the path is linear up to buckling); about a tension there is none."""
    result = run_buckling(column(16, 0.5, material=STIFF)[0], modes=2, about="static")
    assert result.ok and result.time.tolist() == [1.0]
    assert result.extra["buckling_factors"][0] == pytest.approx(2.0, rel=1e-5)
    pulled = run_buckling(column(4, -1.0, material=STIFF)[0], modes=2)
    assert pulled.ok and len(pulled.extra["buckling_factors"]) == 0
    assert "no positive critical load factor" in pulled.message


def test_taut_beam_frequencies_about_the_static_state() -> None:
    """A pinned-pinned beam pulled by T: omega_n^2 = (n pi)^4 EI/(rho A) + (n pi)^2 T/(rho A)
    (L = 1), from about = "static"; about the reference the tension is not felt."""
    tension = 10 * EI
    taut, _ = column(16, -10 / np.pi**2, material=STIFF, support="pinned-pinned")
    result = run_modes(taut, modes=4, about="static")
    assert result.ok
    mass = STIFF.density * STIFF.area
    n = np.arange(1, 4)
    exact = ((n * np.pi) ** 4 * EI + (n * np.pi) ** 2 * tension) / mass
    bending = result.extra["omega_squared"][result.extra["axial_fraction"] < 0.5][:3]
    assert np.abs(bending / exact - 1).max() < 2e-4  # measured 1.1e-6, 2.3e-5, 1.5e-4
    slack = run_modes(taut, modes=4)
    assert slack.extra["omega_squared"][0] == pytest.approx(np.pi**4 * EI / mass, rel=1e-5)


def test_shipped_scenes_run() -> None:
    """column_buckling: the Euler factors of its 1 kN load within 2e-4 (stretch and mesh);
    taut_beam_modes: the taut beam's frequencies within 4e-4 in omega^2 (T/EA = 1e-4)."""
    buckling = run_scene(SCENES / "column_buckling.toml")
    critical = math.pi**2 * 2000.0 / 4 / 1000.0
    assert buckling.ok
    assert buckling.extra["buckling_factors"][:2] / (critical * np.array([1, 9])) == pytest.approx(
        [1, 1], rel=2e-3
    )
    assert buckling.extra["buckling_factors"][0] / critical == pytest.approx(1, rel=2e-4)
    modes = run_scene(SCENES / "taut_beam_modes.toml")
    n = np.arange(1, 4)
    exact = ((n * np.pi) ** 4 * 2000.0 + (n * np.pi) ** 2 * 20000.0) / 7.85
    assert modes.ok and modes.extra["about"] == "static"
    assert np.abs(modes.extra["omega_squared"][:3] / exact - 1).max() < 4e-4
