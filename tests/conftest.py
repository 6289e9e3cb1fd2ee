"""Shared fixtures: an isolated kernel cache, the shipped scenes and the models the tests share,
random element states.

The models come from benchmarks/cases.py, which builds them from scenes/*.toml with --set
overrides where a scene exists, so that the tests, the reports and `ancf run` run the same
models. The paper's materials are cases.PAPER, PAPER_SOFT, BERZERI and KANE (read from the
scenes); Material.params() gives their Beam keywords.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from ancf_runtime import Beam, Joint, Load, Model, System
from ancf_runtime.app.scene import Scene
from benchmarks import cases
from benchmarks.cases import Material

REPO = Path(__file__).resolve().parent.parent


def pytest_configure(config: pytest.Config) -> None:
    # Every test session compiles into its own fresh cache, so a stale cache can never hide a
    # bug and concurrent sessions never delete each other's libraries.
    if "ANCF_CACHE_DIR" not in os.environ:
        os.environ["ANCF_CACHE_DIR"] = tempfile.mkdtemp(prefix="ancf-test-cache-")
        config._ancf_cache = os.environ["ANCF_CACHE_DIR"]


def pytest_unconfigure(config: pytest.Config) -> None:
    cache = getattr(config, "_ancf_cache", None)
    if cache:
        shutil.rmtree(cache, ignore_errors=True)


def has_compiler() -> bool:
    return shutil.which(os.environ.get("CC", "cc")) is not None


needs_compiler = pytest.mark.skipif(not has_compiler(), reason="no C compiler")


def run_ancf(*args: str, cwd: Path = REPO, **env: str) -> subprocess.CompletedProcess:
    """`python -m ancf_runtime.app.cli ARGS` in a subprocess from cwd, with the checkout on the
    path and extra environment variables; its output captured."""
    return subprocess.run(
        [sys.executable, "-m", "ancf_runtime.app.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(REPO), **env},
    )


# ------------------------------------------------------------------------------- models
def scene_system(name: str, *overrides: str) -> tuple[Scene, System]:
    """scenes/<name>.toml with --set overrides ("beams.arm.elements=8"), and its System."""
    return cases.scene_system(name, *overrides)


@pytest.fixture(scope="module")
def paper_pendulum() -> tuple[System, Beam]:
    """Guo & Zhao's example 1 as shipped (scenes/paper_pendulum.toml, 4 elements): its System
    and beam, shared by the tests of a module."""
    return cases.paper_pendulum()


def pulled_beam() -> tuple[System, Beam]:
    """The paper pendulum with E / 100 and without gravity, pulled along its axis by a tip force
    ramped to 0.2 EA in 0.05 s (20 % Green-Lagrange strain): the stiffening beam of the RK4
    stability refresh."""
    soft = cases.PAPER.stiffer(0.01)
    pull = 0.2 * soft.youngs_modulus * soft.area
    load = {"type": "force", "at": "arm.end", "value": [pull, 0.0], "ramp_time": 0.05}
    settings = [cases.setting("model.gravity", [0.0, 0.0]), cases.setting("loads", [load])]
    return cases.paper_pendulum(material=soft, settings=settings)


# The slender beam of test_static and test_modal: L = 1 m, a 1 cm square section (L/h = 100).
SLENDER_LENGTH, SLENDER_WIDTH, SLENDER_HEIGHT = 1.0, 0.01, 0.01
SLENDER = Material(
    density=1000.0,
    youngs_modulus=1.0e9,
    area=SLENDER_WIDTH * SLENDER_HEIGHT,
    second_moment=SLENDER_WIDTH * SLENDER_HEIGHT**3 / 12,
)


def slender_beam(
    elements: int,
    joint: str | None = "clamp",
    load: tuple[str, tuple[float, float] | float] | None = None,
    material: Material = SLENDER,
) -> tuple[System, Beam]:
    """The slender beam along x with `joint` at its start (None: free) and `load` = (type, value)
    at its end: a model that no scene describes."""
    model = Model()
    beam = model.add_beam(material.beam("beam", (0.0, 0.0), (SLENDER_LENGTH, 0.0), elements))
    if joint is not None:
        model.add_joint(Joint(joint, beam.start_point))
    if load is not None:
        model.add_load(Load(load[0], beam.end_point, load[1]))
    return System(model, backend="auto"), beam


def random_elements(n: int, seed: int = 0, amplitude: float = 0.3) -> dict[str, np.ndarray]:
    """n random elements: parameters over decades, states from nearly straight to strongly
    stretched, compressed and bent (amplitude scales the perturbation)."""
    rng = np.random.default_rng(seed)
    length = rng.uniform(0.05, 2.0, n)
    params = {
        "length": length,
        "youngs_modulus": 10 ** rng.uniform(5, 11, n),
        "area": 10 ** rng.uniform(-5, -2, n),
        "second_moment": 10 ** rng.uniform(-11, -6, n),
        "density": rng.uniform(500, 8000, n),
    }
    angle = rng.uniform(-np.pi, np.pi, n)
    stretch = rng.uniform(0.6, 1.6, n)
    tangent = np.c_[np.cos(angle), np.sin(angle)] * stretch[:, None]
    start = rng.normal(0, 1, (n, 2))
    e = np.c_[start, tangent, start + length[:, None] * tangent, tangent]
    scale = np.c_[length, length, np.ones(n), np.ones(n), length, length, np.ones(n), np.ones(n)]
    e += amplitude * rng.normal(0, 1, (n, 8)) * scale
    params["e"] = np.ascontiguousarray(e)
    params["ed"] = rng.normal(0, 1, (n, 8))
    params["position"] = rng.uniform(0, 1, n)
    return params


def relative_error(actual: np.ndarray, expected: np.ndarray) -> float:
    """Max error per element, relative to that element's largest reference entry."""
    actual = np.asarray(actual, float).reshape(len(actual), -1)
    expected = np.asarray(expected, float).reshape(len(expected), -1)
    scale = np.maximum(np.abs(expected).max(axis=1, keepdims=True), 1e-300)
    return float((np.abs(actual - expected) / scale).max())
