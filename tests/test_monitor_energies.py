"""The divergence monitor's cheap energies against the results' (core.probes.energies)."""

from __future__ import annotations

import numpy as np
import pytest

from ancf_runtime.core.probes import energies
from ancf_runtime.solvers.dynamics.problem import AncfProblem
from benchmarks import cases


@pytest.mark.parametrize("model", ["pendulum", "double"])
def test_the_monitors_energies_are_the_results_energies(model: str) -> None:
    """At a perturbed, moving state of the paper pendulum (a pin) and the double pendulum (a
    revolute sharing coordinates): T from the reduced mass, U_g from its linear map, U from
    check()'s element coordinates, each within 1e-12 of the kernels' sums over the samples."""
    system = cases.paper_pendulum()[0] if model == "pendulum" else cases.double_pendulum()[0]
    problem = AncfProblem(system)
    rng = np.random.default_rng(3)
    q0, _ = problem.initial_state()
    q = q0 + 0.05 * rng.standard_normal(system.n)
    v = rng.standard_normal(system.n)
    assert problem.check(q, v, 0.0) == ""
    fast = problem.energies(q, v, 0.0)
    q_full, v_full = problem.full(q, v, 0.0)
    e = energies(system, q_full[None, :], v_full[None, :])
    elastic = e["axial"][0] + e["bending"][0]
    assert abs(e["gravity"][0]) > 1.0 and e["kinetic"][0] > 1.0 and elastic > 1.0
    assert fast.kinetic == pytest.approx(e["kinetic"][0], rel=1e-12)
    assert fast.elastic == pytest.approx(elastic, rel=1e-12)
    assert fast.potential == pytest.approx(elastic + e["gravity"][0], rel=1e-12)
    other = q + 1e-3  # not the state of the last check(): its own element coordinates
    assert problem.energies(other, v, 0.0).elastic == pytest.approx(
        float(problem.element_energy(problem._element_states(other, 0.0)).sum()), rel=1e-14
    )
