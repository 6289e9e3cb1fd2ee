"""Running the suite: every case with every integrator, Exudyn beside it, the blow-ups."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ..cases import DEFAULT_MODEL, EXUDYN_MODEL
from .cases import BLOW_UPS, CASES
from .runs import (
    DEFAULT_INTEGRATORS,
    EXUDYN_STEPS,
    INTEGRATORS,
    Row,
    exudyn_available,
    exudyn_ladder,
    run_blow_up,
    run_exudyn,
    run_ours,
    stop_delay,
)

BLOW_UP_INTEGRATORS = ("ga", "ga_fixed", "ec", "rk4", "dopri", "radau")
QUICK_EXUDYN_STEPS = EXUDYN_STEPS[:2]


@dataclass
class Suite:
    """What one run of the suite measured."""

    quick: bool
    cases: tuple[str, ...]
    rows: list[Row] = field(default_factory=list)  # ours, default formulation
    exudyn: list[Row] = field(default_factory=list)  # ours (Exudyn's formulation) and Exudyn's
    blow_ups: list[Row] = field(default_factory=list)
    delays: dict[str, float] = field(default_factory=dict)  # failed fixed-step runs: stop delay
    exudyn_missing: str = ""

    def of(self, case: str, rows: Sequence[Row] | None = None) -> list[Row]:
        return [r for r in (self.rows if rows is None else rows) if r.case == case]


def echo(row: Row) -> None:
    print(
        f"  {row.case:10s} {row.code:6s} {row.setting[:48]:48s} "
        f"{'ok    ' if row.completed else 'FAILED'} t {row.last_t:8.4g}  growth {row.growth:9.2e}  "
        f"drift {row.drift:9.2e}  answer {row.answer:8.5g}  wall {row.wall:8.3f} s  "
        f"steps {row.steps}  rejected {row.rejected}"
        + ("" if row.completed else f"\n      {row.message[:300]}"),
        flush=True,
    )


def run_suite(
    cases: Sequence[str] = tuple(CASES),
    integrators: Sequence[str] = DEFAULT_INTEGRATORS,
    quick: bool = False,
    exudyn: bool = True,
    blow_ups: bool = True,
) -> Suite:
    suite = Suite(quick, tuple(cases))
    suite.exudyn_missing = exudyn_available() if exudyn else "not requested (--no-exudyn)"
    for key in cases:
        case = CASES[key]
        print(f"[{key}] {case.title}", flush=True)
        for name in integrators:
            row = run_ours(case, INTEGRATORS[name], quick)
            suite.rows.append(row)
            echo(row)
            if name == "ga_fixed" and not row.completed and not quick:
                suite.delays[key] = stop_delay(case, INTEGRATORS[name], row, DEFAULT_MODEL)
                print(f"      stopped {suite.delays[key]:.3g} s after its last accepted step")
        if case.exudyn and not suite.exudyn_missing:
            row = run_ours(case, INTEGRATORS["ga"], quick, EXUDYN_MODEL)
            suite.exudyn.append(row)
            echo(row)
            ladder = exudyn_ladder(case, quick, QUICK_EXUDYN_STEPS if quick else EXUDYN_STEPS)
            if key == "berzeri32" and not quick:  # the field note: Exudyn's own tolerances
                ladder.append(run_exudyn(case, EXUDYN_STEPS[0], quick, default_tolerances=True))
            for row in ladder:
                echo(row)
            suite.exudyn += ladder
    if blow_ups:
        print("[blow-ups]", flush=True)
        for blow_up in BLOW_UPS.values():
            names = BLOW_UP_INTEGRATORS if blow_up.load == "force" else ("radau",)
            for name in names:
                row = run_blow_up(blow_up, INTEGRATORS[name])
                suite.blow_ups.append(row)
                echo(row)
    return suite
