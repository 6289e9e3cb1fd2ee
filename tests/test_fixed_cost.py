"""What a run keeps on its System (System.derived: the C engine's plan and packed model, the
energy floor, the reactions' joint matrix) changes no number: a second run on a System equals
(==) a first run on a freshly built one, and a changed Model rebuilds what it derived."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime import DynamicOptions, Probe, System, run_dynamic
from ancf_runtime.core.initial_state import InitialState
from ancf_runtime.solvers.cengine import library
from ancf_runtime.solvers.cengine.model_arrays import packed_model
from ancf_runtime.solvers.dynamics.machines import ancf_problem
from benchmarks import cases

pytestmark = needs_compiler


def _pendulum() -> System:
    return cases.paper_pendulum()[0]


def _arm() -> System:
    """Two servos, a payload with an offset, damping and rest-to-rest profiles (a scene)."""
    return cases.scene_system("two_link_arm")[1]


def _driven() -> System:
    """A driven clamp with damping, mass damping, every load kind, a body and both motors."""
    return cases.driven_machines(True, 0.2, loads=True, bodies=True, motors=True)


MODELS = {"pendulum": _pendulum, "two-link arm": _arm, "driven clamp with machines": _driven}
RUNS = [
    ("pendulum", "generalized-alpha", 1e-3, 0.05),
    ("pendulum", "energy-conserving", 1e-3, 0.05),
    ("pendulum", "rk4", 2e-5, 2e-3),
    ("two-link arm", "generalized-alpha", 1e-3, 0.05),
    ("driven clamp with machines", "generalized-alpha", 1e-3, 0.05),
]


def _probes(system: System) -> tuple[Probe, ...]:
    beam = system.model.beams[-1]
    return (Probe("tip", "position", beam.end_point), Probe("v", "velocity", beam.end_point))


def _assert_identical(a, b) -> None:
    """The same samples, energies, probes and reactions, to the last bit."""
    assert a.ok and b.ok and a.extra["engine"] == b.extra["engine"] == "c"
    for name in ("time", "q", "qd"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for group in ("energy", "probes", "reactions"):
        x, y = getattr(a, group), getattr(b, group)
        assert x.keys() == y.keys() and x, group
        for key in x:
            assert np.array_equal(x[key], y[key]), (group, key)
    counts = ("steps", "newton_iterations", "factorizations", "force_evaluations")
    assert [getattr(a.stats, k) for k in counts] == [getattr(b.stats, k) for k in counts]


@pytest.mark.parametrize(("model", "integrator", "h", "end"), RUNS)
def test_a_second_run_on_a_system_equals_a_first_run_on_a_fresh_one(model, integrator, h, end):
    """The second run uses what the first kept (the same plan and packed arrays objects) and
    gives the first run's numbers exactly; so does a fresh System's first run."""
    options = DynamicOptions(
        integrator=integrator, time_step=h, end_time=end, adaptive=False, engine="c"
    )
    system = MODELS[model]()
    probes = _probes(system)
    first = run_dynamic(system, options, probes)
    kept_plan = library.plan(system, options)[0]
    kept_arrays = packed_model(system, kept_plan)
    second = run_dynamic(system, options, probes)
    assert library.plan(system, options)[0] is kept_plan
    assert packed_model(system, kept_plan) is kept_arrays
    fresh_system = MODELS[model]()
    fresh = run_dynamic(fresh_system, options, _probes(fresh_system))
    _assert_identical(second, fresh)
    _assert_identical(first, fresh)


def test_a_run_from_a_start_state_keeps_its_own_energy_floor() -> None:
    """The energy floor counts T(0) of the start state: a start with a velocity gets its own
    (larger) floor, the System's own start the kept one."""
    system = _pendulum()
    reference = ancf_problem(system).energy_floor
    q, qd = system.expand(system.initial_state()[0]), np.zeros(system.n_full)
    qd[1::4] = -2.0 * np.arange(system.n_full // 4) / (system.n_full // 4)  # swinging down
    moving = ancf_problem(system, InitialState(q, qd, 0.0)).energy_floor
    assert moving > reference
    assert ancf_problem(system).energy_floor == reference


def test_a_changed_model_rebuilds_what_its_system_derived() -> None:
    """System.derived keys on System.model_state(): a new value of a Model entry that runs
    read at call time (here the mass damping, packed into the C engine's params) is packed
    anew, an unchanged Model reuses the kept value."""
    system = _pendulum()
    options = DynamicOptions(time_step=1e-3, end_time=1e-3, adaptive=False, engine="c")
    chosen = library.plan(system, options)[0]
    kept = packed_model(system, chosen)
    assert packed_model(system, chosen) is kept
    system.model.mass_damping = 0.3
    chosen = library.plan(system, options)[0]
    changed = packed_model(system, chosen)
    assert changed is not kept and changed.params["mass_damping"] == 0.3
    assert kept.params["mass_damping"] == 0.0
    calls = []
    assert system.derived("x", (1,), lambda: calls.append(1) or 5) == 5
    assert system.derived("x", (1,), lambda: calls.append(1) or 6) == 5
    assert system.derived("x", (2,), lambda: calls.append(1) or 7) == 7
    assert len(calls) == 2
