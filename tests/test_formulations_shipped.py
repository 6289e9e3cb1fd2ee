"""The shipped variants, written again as user formulations (tests/formulations/*.py), give the
shipped kernels' results to round-off.

The pointwise variants come out as the same program (measured: bit-identical force, Jacobian
and energy); the element-level ones (average-strain, linear) integrate r''.r'' at the 3 bending
Gauss points instead of exactly, which is exact for the linear r'' up to the 20-digit Gauss
weights (measured: 4e-15 of the largest entry of an element; 1e-14 in the C kernels). The
paper's pendulum runs the same in both.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, random_elements, relative_error

from ancf_runtime import DynamicOptions, Formulation, Probe, System, run_dynamic
from ancf_runtime import kernels as runtime_kernels
from benchmarks import cases
from codegen import checks, formulation, registry
from codegen.backends.numpy import emitter

FORMULATIONS = REPO / "tests" / "formulations"
FILES = {
    ("green-lagrange", "exact"): "green_lagrange_exact.py",
    ("green-lagrange", "average-strain"): "green_lagrange_average_strain.py",
    ("engineering", "reissner"): "engineering_reissner.py",
    ("green-lagrange", "linear"): "green_lagrange_linear.py",
}
PAPER = registry.ModelVariant("green-lagrange", "average-strain", "full")


def _results(module, p) -> list[np.ndarray]:
    """Force, Jacobian and energy of a module (NumPy functions or a KernelModule)."""
    n = len(p["e"])
    args = (p["length"], p["youngs_modulus"], p["area"], p["second_moment"])
    force, jacobian, energy = np.zeros((n, 8)), np.zeros((n, 8, 8)), np.zeros((n, 2))
    module.elastic_force(p["e"], *args, force, jacobian)
    module.elastic_energy(p["e"], *args, energy)
    return [force, jacobian, energy]


def _user_numpy_module(variant, folder: Path):
    """The variant's user formulation, derived and emitted (NumPy only, no checks) into folder."""
    loaded = formulation.load(FORMULATIONS / FILES[(variant.axial, variant.bending)])
    module = formulation.derive(loaded, variant.quadrature)
    for name, text in emitter.emit([module]).items():
        (folder / name).write_text(text)
    return checks.import_numpy_module(folder, module.name)


@pytest.mark.parametrize(
    "variant", [v for v in registry.STANDARD_VARIANTS if v != PAPER], ids=lambda v: v.module_name
)
def test_a_shipped_variant_as_a_user_formulation_gives_its_kernels(variant, tmp_path) -> None:
    user = _user_numpy_module(variant, tmp_path)
    shipped = runtime_kernels.load_variant(
        variant.axial, variant.bending, variant.quadrature, backend="numpy"
    )
    p = random_elements(16, seed=11, amplitude=0.3)
    bound = 0.0 if variant.bending_is_pointwise else 1e-13
    for mine, theirs in zip(_results(user, p), _results(shipped, p), strict=True):
        assert relative_error(mine, theirs) <= bound


def test_the_paper_pendulum_runs_the_same_with_its_model_as_a_user_formulation() -> None:
    """Guo & Zhao's example 1 (green-lagrange + average-strain), 0.5 s in the C engine where a
    compiler works: the shipped variant and the same energies from a file (measured: the tip
    within 9e-14 m, identical step counts), and the same kernels on random elements."""
    shipped_system, _ = cases.paper_pendulum(formulation=cases.PAPER_MODEL)
    scene = cases.scene("paper_pendulum")  # its [model] names the default: swap in the file
    scene.model.formulation = Formulation(
        file=str(FORMULATIONS / FILES[(PAPER.axial, PAPER.bending)])
    )
    runs = []
    for system in (shipped_system, System(scene.model)):
        probes = (Probe("tip", "position", system.model.beam("arm").end_point),)
        runs.append(run_dynamic(system, DynamicOptions(time_step=1e-3, end_time=0.5), probes))
    shipped, mine = runs
    assert mine.extra["engine"] == shipped.extra["engine"]
    assert mine.ok and mine.stats.steps == shipped.stats.steps
    assert np.abs(mine.probes["tip"] - shipped.probes["tip"]).max() < 1e-12
    module = mine.system.groups[0].module
    p = random_elements(16, seed=12, amplitude=0.3)
    reference = runtime_kernels.load_variant(PAPER.axial, PAPER.bending, PAPER.quadrature)
    for a, b in zip(_results(module, p), _results(reference, p), strict=True):
        assert relative_error(a, b) < 1e-13
