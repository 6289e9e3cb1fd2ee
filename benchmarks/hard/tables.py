"""The suite's tables and the targets of issue 12, from measured rows."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ..markdown import fmt
from .cases import CASES
from .runs import Row

GROWTH_TARGET = 1e-3  # defaults: the energy never grows by more than this x max T
ANSWER_TARGET = 0.01  # defaults: pin force and tension within 1 % of the closed form
DRIFT_TARGET = 1e-6  # energy-conserving: |E - E0| below this x max T
REJECTED_TARGET = 0.05  # energy-conserving: at most this fraction of rejected attempts
STOP_TARGET = 1.0  # s: a blown-up run stops within this wall time after its first bad step

RUN_HEADERS = [
    "integrator",
    "window (s)",
    "completed",
    "last t (s)",
    "energy growth / max T",
    "abs(dE) / max T",
    "answer / closed form",
    "wall (s)",
    "steps",
    "rejected: Newton / error / monitor",
    "rejected %",
]
EXUDYN_HEADERS = [
    "code",
    "setting",
    "claims",
    "last t (s)",
    "energy growth / max T",
    "abs(dE) / max T",
    "largest abs(E - E0) (J)",
    "answer / closed form",
    "wall (s)",
    "steps (nominal)",
]


def rejections(row: Row) -> str:
    if row.rejected is None:
        return "n/a"
    return f"{row.rejected_newton} / {row.rejected_error} / {row.rejected_monitor}"


def steps_cell(row: Row) -> str:
    """The accepted steps, and the energy-conserving takeovers of the run if any."""
    takeovers = row.extra.get("takeovers", 0)
    if not takeovers:
        return str(row.steps)
    return f"{row.steps} ({takeovers} takeover{'s' if takeovers > 1 else ''})"


def percent(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{100 * value:.2g}"


def run_cells(row: Row) -> list:
    return [
        row.setting,
        row.window,
        row.completed,
        row.last_t,
        row.growth,
        row.drift,
        row.answer,
        row.wall,
        steps_cell(row),
        rejections(row),
        percent(row.rejected_fraction),
    ]


def exudyn_cells(row: Row) -> list:
    if row.code == "exudyn":
        claims = "success" if row.completed else f"failed: {row.message[:80]}"
        steps = f"{row.steps} ({row.nominal_steps})"
    else:
        claims = "completed" if row.completed else "failed"
        steps = str(row.steps)
    return [
        row.code,
        row.setting,
        claims,
        row.last_t,
        row.growth,
        row.drift,
        row.extra.get("largest_total_energy", row.drift * row.max_kinetic),
        row.answer,
        row.wall,
        steps,
    ]


def failures(rows: Iterable[Row]) -> list[str]:
    """The messages of the runs that did not complete, one line each."""
    return [f"{CASES[r.case].title}, {r.setting}: {r.message}" for r in rows if not r.completed]


@dataclass(frozen=True)
class Target:
    """One target of the issue: what, what was measured, whether it holds."""

    what: str
    measured: str
    holds: bool | None  # None: nothing measured


def worst(rows: Sequence[Row], attribute: str) -> tuple[float, str]:
    """The largest value of a row attribute (NaN rows skipped) and its case."""
    values = [(getattr(r, attribute), r.case) for r in rows]
    values = [(v, c) for v, c in values if math.isfinite(v)]
    return max(values) if values else (math.nan, "")


def targets(rows: Sequence[Row], blow_ups: Sequence[Row], delays: dict[str, float]) -> list[Target]:
    """The targets of issue 12 over the measured rows."""
    ours = [r for r in rows if r.code == "ours" and r.formulation == rows[0].formulation]
    by = {k: [r for r in ours if r.extra.get("integrator") == k] for k in ("ga", "ga_fixed", "ec")}
    out = []
    ga = by["ga"]
    missing = [r.case for r in ga if not r.completed]
    out.append(
        Target(
            "defaults: every case completes",
            f"{len(ga) - len(missing)} of {len(ga)}"
            + (f" (not: {', '.join(missing)})" if missing else ""),
            (not missing) if ga else None,
        )
    )
    growth, where = worst(ga, "growth")
    out.append(
        Target(
            f"defaults: energy growth <= {GROWTH_TARGET:g} x max T",
            f"worst {fmt(growth)} ({where})",
            growth <= GROWTH_TARGET if math.isfinite(growth) else None,
        )
    )
    answered = [r for r in ga if math.isfinite(r.answer) and CASES[r.case].pin_answer is not None]
    off = [abs(r.answer - 1) for r in answered]
    out.append(
        Target(
            f"defaults: pin force and tension within {ANSWER_TARGET:.0%}",
            ", ".join(f"{r.case} {fmt(r.answer, 5)}" for r in answered),
            max(off) <= ANSWER_TARGET if off else None,
        )
    )
    fixed_failed = [r for r in by["ga_fixed"] if not r.completed]
    said = [r for r in fixed_failed if "At the last accepted state" in r.message]
    out.append(
        Target(
            "adaptive = false: a case the fixed step cannot resolve stops at its first bad step, "
            "saying where and why",
            f"{len(fixed_failed)} fixed-step runs stop; {len(said)} name the element, its "
            "stretch and the fastest point"
            + (f"; stopped after {fmt(max(delays.values()))} s at most" if delays else ""),
            (len(said) == len(fixed_failed)) if fixed_failed else None,
        )
    )
    ec = by["ec"]
    missing = [r.case for r in ec if not r.completed]
    out.append(
        Target(
            "energy-conserving: every case completes",
            f"{len(ec) - len(missing)} of {len(ec)}"
            + (f" (not: {', '.join(missing)})" if missing else ""),
            (not missing) if ec else None,
        )
    )
    drift, where = worst(ec, "drift")
    out.append(
        Target(
            f"energy-conserving: abs(dE) < {DRIFT_TARGET:g} x max T",
            f"worst {fmt(drift)} ({where})",
            drift < DRIFT_TARGET if math.isfinite(drift) else None,
        )
    )
    fraction, where = worst(ec, "rejected_fraction")
    out.append(
        Target(
            f"energy-conserving: at most {REJECTED_TARGET:.0%} rejected steps",
            f"worst {percent(fraction)} % ({where})",
            fraction <= REJECTED_TARGET if math.isfinite(fraction) else None,
        )
    )
    if blow_ups:
        slowest = max(blow_ups, key=lambda r: r.wall)
        out.append(
            Target(
                f"a blown-up run stops within {STOP_TARGET:g} s of wall time after its first bad step",
                f"slowest {fmt(slowest.wall)} s ({slowest.case}, {slowest.setting})",
                all(r.wall <= STOP_TARGET and not r.completed for r in blow_ups),
            )
        )
    return out


def verdict(holds: bool | None) -> str:
    return "not measured" if holds is None else ("**holds**" if holds else "**does not hold**")
