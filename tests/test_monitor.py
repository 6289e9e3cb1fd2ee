"""The divergence monitor: its cheap energies against the results', and its words."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import DynamicOptions, run_dynamic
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


@needs_compiler
def test_a_one_step_jump_at_a_fixed_step_says_the_step_did_not_resolve_it() -> None:
    """The 16-element chain (7.2 m) falling from horizontal at a fixed 1 ms: near t = 10 s one
    step takes the tip element from |r'| = 1.0 to 0.69 (5.2e6 J in one step, against 1.7e3 J
    of T at most): the run stops there, says the step jumped from an accepted state and
    advises error control or a smaller step (measured: at 0.5 ms the run completes 20 s)."""
    system = cases.chain(16, formulation=cases.EXUDYN_MODEL)
    fixed = DynamicOptions(time_step=1e-3, end_time=10.5, adaptive=False, every=100)
    result = run_dynamic(system, fixed)
    assert result.status == "failed" and 9.0 < result.t[-1] < 10.5
    assert "within this one step, from an accepted state" in result.message
    assert "Try adaptive = true (error control), a smaller time_step" in result.message
    assert result.energy["kinetic"].max() < 2e3  # nothing blown up is kept
