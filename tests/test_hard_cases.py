"""Fast subsets of the hard-case suite (python -m benchmarks.hard_cases) with the targets of
issue 12 asserted on reduced cases: the suite's own models, integrators and measurements
(benchmarks/hard/), shorter windows and coarser meshes. Numbers only, never timings."""

from __future__ import annotations

from dataclasses import replace

import pytest

from benchmarks.hard import cases, runs
from benchmarks.hard.tables import (
    ANSWER_TARGET,
    DRIFT_TARGET,
    GROWTH_TARGET,
    REJECTED_TARGET,
)


def reduced(base: str, window: float, **changes) -> cases.HardCase:
    """A suite case over a shorter window (and, with changes, a coarser model)."""
    return replace(cases.CASES[base], window=window, **changes)


BERZERI16 = reduced("berzeri32", 2.5, build=cases._berzeri(16), key="berzeri16")
CHAIN = reduced("chain", 1.5)


@pytest.mark.parametrize("case", [BERZERI16, CHAIN], ids=lambda c: c.key)
def test_the_defaults_complete_without_gaining_energy(case: cases.HardCase) -> None:
    """Generalized-alpha with error control: completes, and the energy never grows by more
    than 1e-3 of max T (measured: it never grows; Berzeri-Shabana 16 elements over 2.5 s
    loses 3.7e-4 of max T, the chain over 1.5 s 7e-5)."""
    row = runs.run_ours(case, runs.INTEGRATORS["ga"], False)
    assert row.completed, row.message
    assert row.growth <= GROWTH_TARGET


@pytest.mark.parametrize("case", [BERZERI16, CHAIN], ids=lambda c: c.key)
def test_energy_conserving_keeps_the_energy_with_few_rejections(case: cases.HardCase) -> None:
    """The energy-conserving scheme with error control: abs(dE) < 1e-6 of max T with at most
    5 % rejected steps (measured: 3e-12 and 2e-12, 0.6 % and 0.2 %)."""
    row = runs.run_ours(case, runs.INTEGRATORS["ec"], False)
    assert row.completed, row.message
    assert row.drift < DRIFT_TARGET
    assert row.rejected_fraction <= REJECTED_TARGET


@pytest.mark.parametrize(
    "key, window",
    [("stiff1e4", 1.0), ("stiff100", 1.0), ("whirl", cases.WHIRL_WINDOW / 2)],
)
def test_the_defaults_give_the_pin_force_and_the_tension(key: str, window: float) -> None:
    """The pin force of the stiff pendulum against 5/2 m g, the whirling beam's tension against
    rho A w^2 L^2 / 2: within 1 % (measured: 1.0011, 1.0035, 0.9983)."""
    row = runs.run_ours(reduced(key, window), runs.INTEGRATORS["ga"], False)
    assert row.completed, row.message
    assert abs(row.answer - 1.0) < ANSWER_TARGET


def test_a_fixed_step_that_cannot_resolve_the_fold_says_where_and_why() -> None:
    """adaptive = false: the run stops at its first bad step and names the element, its
    stretch and the fastest point; error control completes the same run."""
    case = reduced("chain", 6.0)
    row = runs.run_ours(case, runs.INTEGRATORS["ga_fixed"], False)
    assert not row.completed
    assert "At the last accepted state the smallest stretch is |r'| = " in row.message
    assert "at beam link" in row.message and "m/s" in row.message


@pytest.mark.parametrize("load", ["force", "moment"])
def test_every_integrator_stops_a_blown_up_run_at_once(load: str) -> None:
    """The 1e12 N and the 1e9 N m cantilever (the moment in the C engine too, with a
    compiler): every integrator of the suite fails within a few attempts, naming the time."""
    for name in ("ga", "ga_fixed", "ec", "rk4"):
        row = runs.run_blow_up(cases.BLOW_UPS[load], runs.INTEGRATORS[name])
        assert not row.completed
        assert row.steps + row.rejected < 100, (name, row.message)
        assert " failed at t = " in row.message and "Try " in row.message, row.message
