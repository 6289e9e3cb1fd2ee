"""The integrators of the suite and one measured run: ours through run_dynamic, or Exudyn's.

A run gives a :class:`Row`: whether it completed, its energy error, its physical answer
against the closed form, its wall time, steps and rejections by reason. Energies are those of
the stored samples (every 1 ms, or every step of a coarser fixed step): E = T + U + U_g - W,
growth = max (E - E0) / max T, drift = max |E - E0| / max T (E0 the initial total).
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ancf_runtime import DynamicOptions, Formulation, Result, System, run_dynamic
from ancf_runtime.core.probes import energies
from ancf_runtime.solvers.dynamics.radau import RADAU_MAX_UNKNOWNS

from ..cases import DEFAULT_MODEL, EXUDYN_MODEL
from ..verification.runs import stability_step
from .cases import BlowUp, HardCase

SAMPLE = 1e-3  # s between stored samples (the largest step of the defaults)
RK4_MARGIN = 0.9  # rk4 at this fraction of its stability limit


@dataclass(frozen=True)
class Integrator:
    """One integrator setting of the suite: DynamicOptions fields over the defaults.

    short: runs the case's short window only (rk4, adaptive-explicit, radau); rk4 takes
    RK4_MARGIN of its stability limit as its step.
    """

    key: str
    label: str
    settings: tuple[tuple[str, Any], ...] = ()
    short: bool = False

    def options(self, system: System, end_time: float) -> DynamicOptions:
        settings = dict(self.settings)
        if settings.get("integrator") == "rk4":
            settings["time_step"] = RK4_MARGIN * stability_step(system, 1.0)
        step = settings.get("time_step", DynamicOptions.time_step)
        every = max(1, round(SAMPLE / step)) if step < SAMPLE else 1
        return DynamicOptions(end_time=end_time, every=every, **settings)

    def feasible(self, system: System) -> str:
        """Why the integrator cannot run the model ("" if it can)."""
        if dict(self.settings).get("integrator") == "radau" and system.n > RADAU_MAX_UNKNOWNS:
            return f"radau takes at most {RADAU_MAX_UNKNOWNS} unknowns (this model: {system.n})"
        return ""


INTEGRATORS = {
    "ga": Integrator("ga", "generalized-alpha, error control (the defaults)"),
    "ga_fixed": Integrator("ga_fixed", "generalized-alpha, fixed h = 1 ms", (("adaptive", False),)),
    "ec": Integrator(
        "ec", "energy-conserving, error control", (("integrator", "energy-conserving"),)
    ),
    "rk4": Integrator("rk4", "rk4 at 0.9 x its stability limit", (("integrator", "rk4"),), True),
    "dopri": Integrator(
        "dopri",
        "adaptive-explicit (Dormand-Prince), tol 1e-6",
        (("integrator", "adaptive-explicit"), ("error_tolerance", 1e-6), ("time_step", 1e-4)),
        True,
    ),
    "radau": Integrator(
        "radau",
        "radau (scipy), tol 1e-6",
        (("integrator", "radau"), ("error_tolerance", 1e-6), ("time_step", 1e-3)),
        True,
    ),
}
DEFAULT_INTEGRATORS = tuple(INTEGRATORS)


@dataclass
class Row:
    """One measured run of a case."""

    case: str
    code: str  # "ours" or "exudyn"
    setting: str
    formulation: str
    window: float
    completed: bool
    last_t: float
    growth: float = math.nan
    drift: float = math.nan
    max_kinetic: float = math.nan
    answer: float = math.nan  # measured / closed form
    wall: float = math.nan
    steps: int = 0
    nominal_steps: int | None = None
    rejected: int | None = None
    rejected_newton: int | None = None
    rejected_error: int | None = None
    rejected_monitor: int | None = None
    newton_iterations: int | None = None
    factorizations: int | None = None
    engine: str = ""
    message: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    history: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    @property
    def rejected_fraction(self) -> float:
        """Rejected attempts / all attempts."""
        if self.rejected is None:
            return math.nan
        attempts = self.steps + self.rejected
        return self.rejected / attempts if attempts else 0.0

    def as_dict(self) -> dict[str, Any]:
        data = asdict(self)
        del data["history"]
        return {**data, "rejected_fraction": self.rejected_fraction}


def energy_numbers(total: np.ndarray, kinetic: np.ndarray) -> tuple[float, float, float]:
    """(growth, drift, max T): max (E - E0) / max T, max |E - E0| / max T, max T."""
    if len(total) == 0 or not np.all(np.isfinite(total)):
        return math.nan, math.nan, math.nan
    scale = float(np.max(kinetic))
    change = total - total[0]
    return float(np.max(change)) / scale, float(np.max(np.abs(change))) / scale, scale


def history(t: np.ndarray, total: np.ndarray, scale: float, points: int = 4000):
    """(t, (E - E0) / max T) at about `points` samples, for the figures."""
    every = max(1, len(t) // points)
    return t[::every].copy(), (total[::every] - total[0]) / scale


def describe(formulation: Formulation) -> str:
    return formulation.describe()


def run_ours(
    case: HardCase,
    integrator: Integrator,
    quick: bool,
    formulation: Formulation = DEFAULT_MODEL,
    end_time: float | None = None,
) -> Row:
    """One run of ours (model building untimed), measured."""
    system, probes = case.build(formulation)
    end = end_time if end_time is not None else case.end_time(quick, integrator.short)
    setting = integrator.label
    reason = integrator.feasible(system)
    if reason:
        return Row(
            case.key, "ours", setting, describe(formulation), end, False, 0.0, message=reason
        )
    options = integrator.options(system, end)
    gc.collect()
    result = run_dynamic(system, options, probes)
    row = row_of(case, result, setting, describe(formulation), end, options)
    row.extra["integrator"] = integrator.key
    return row


def run_blow_up(blow_up: BlowUp, integrator: Integrator, end_time: float = 1.0) -> Row:
    """A run that must fail at once: its wall time is the time to stop after the first bad
    step (the first steps already are). rk4 takes 1e-6 s (its limit is above that)."""
    system = blow_up.build()
    settings = dict(integrator.settings)
    if settings.get("integrator") == "rk4":
        settings["time_step"] = 1e-6
    options = DynamicOptions(end_time=end_time, **settings)
    result = run_dynamic(system, options)
    stats = result.stats
    return Row(
        blow_up.key,
        "ours",
        integrator.label,
        describe(system.model.formulation),
        end_time,
        result.ok,
        float(result.t[-1]),
        wall=stats.wall_time,
        steps=stats.steps,
        rejected=stats.rejected_steps,
        rejected_newton=stats.rejected_newton,
        rejected_error=stats.rejected_error,
        rejected_monitor=stats.rejected_monitor,
        engine=str(result.extra.get("engine", "")),
        message=result.message,
        extra={"integrator": integrator.key},
    )


def row_of(
    case: HardCase,
    result: Result,
    setting: str,
    formulation: str,
    window: float,
    options: DynamicOptions,
) -> Row:
    stats = result.stats
    growth = drift = scale = math.nan
    if not result.system.rotating:  # a driven clamp does work no one accounts for
        growth, drift, scale = energy_numbers(result.energy["total"], result.energy["kinetic"])
    answer = math.nan
    if case.answer is not None and len(result.t) > 1:
        answer = case.answer(result) / case.reference
    curve = None
    if math.isfinite(scale):
        curve = history(result.t, result.energy["total"], scale)
    return Row(
        case.key,
        "ours",
        setting,
        formulation,
        window,
        result.ok and result.t[-1] >= window * (1 - 1e-12),
        float(result.t[-1]),
        growth,
        drift,
        scale,
        answer,
        stats.wall_time,
        stats.steps,
        None,
        stats.rejected_steps,
        stats.rejected_newton,
        stats.rejected_error,
        stats.rejected_monitor,
        stats.newton_iterations,
        stats.factorizations,
        str(result.extra.get("engine", "")),
        result.message,
        {
            "time_step": options.time_step,
            "adaptive": options.adaptive,
            "takeovers": stats.takeovers,
        },
        curve,
    )


def stop_delay(case: HardCase, integrator: Integrator, row: Row, formulation: Formulation) -> float:
    """Wall time a failed run spent after its last accepted state: its wall time minus that of
    the same run ending at that state (s). The run stops at its first bad step, so this is the
    time from the first bad step to the stop, up to the noise of two timings."""
    if row.completed or row.last_t <= 0.0:
        return row.wall if not row.completed else math.nan
    again = run_ours(case, integrator, False, formulation, end_time=row.last_t)
    return row.wall - again.wall


# --------------------------------------------------------------------------------- Exudyn
EXUDYN_STEPS = (1e-3, 2.5e-4, 1e-4)  # its fixed steps: 1 ms, then finer
EXUDYN_BUDGET = 150.0  # s: a finer step whose predicted wall time is beyond this is skipped


def exudyn_available() -> str:
    """ "" when Exudyn runs here, else why not."""
    from ..precision.scenes import PEER_MISSING, peer

    return "" if peer is not None else PEER_MISSING


def run_exudyn(case: HardCase, step: float, quick: bool, default_tolerances: bool = False) -> Row:
    """Exudyn's ANCFCable2D (engineering + reissner) with generalized-alpha rho_inf 0.9 at a
    fixed step; the benchmark's Newton tolerances (exudyn_peer.ExudynSettings) or Exudyn's
    defaults. Energies and the pin force from its stored node states, by our System of the
    same formulation."""
    from .. import exudyn_peer as peer
    from ..precision.scenes import exudyn_of, settings_for

    system, _ = case.build(EXUDYN_MODEL)
    end = case.end_time(quick)
    q0, v0 = system.initial_state()
    rates = system.expand_rate(v0, 0.0, q0).reshape(-1, 4)
    model = exudyn_of(system.model, rates, states=True)
    settings = settings_for(system.model)
    label = f"generalized-alpha rho_inf 0.9, fixed h = {step:g} s"
    if default_tolerances:
        settings = replace(
            settings,
            relative_tolerance=peer.EXUDYN_DEFAULT_NEWTON.relative_tolerance,
            absolute_tolerance=peer.EXUDYN_DEFAULT_NEWTON.absolute_tolerance,
        )
        label += ", Exudyn's default Newton tolerances"
    gc.collect()
    started = time.perf_counter()
    run = peer.solve(model, settings, step, end, SAMPLE if step <= SAMPLE else step)
    wall = run.wall if run.wall else time.perf_counter() - started
    row = Row(
        case.key,
        "exudyn",
        label,
        describe(EXUDYN_MODEL),
        end,
        run.ok,
        float(run.time[-1]) if len(run.time) else 0.0,
        wall=wall,
        steps=run.steps,
        nominal_steps=run.nominal_steps,
        newton_iterations=run.newton_iterations,
        engine="exudyn",
        message=run.message if not run.ok else "",
        extra={"time_step": step, "jacobians": run.jacobians},
    )
    if run.displacements is not None and len(run.time):
        q = system.q_reference[None, :] + run.displacements
        e = energies(system, q, run.rates)
        total = e["kinetic"] + e["axial"] + e["bending"] + e["gravity"]
        row.growth, row.drift, row.max_kinetic = energy_numbers(total, e["kinetic"])
        row.extra["largest_total_energy"] = float(np.max(np.abs(total - total[0])))
        if math.isfinite(row.max_kinetic):
            row.history = history(run.time, total, row.max_kinetic)
        if case.pin_answer is not None:
            pin = run.pin_force
            row.answer = case.pin_answer(np.hypot(pin[:, 0], pin[:, 1])) / case.reference
    return row


def exudyn_ladder(
    case: HardCase, quick: bool, steps: tuple[float, ...] = EXUDYN_STEPS
) -> list[Row]:
    """Exudyn at each step of the ladder, while the predicted wall time stays in the budget."""
    rows: list[Row] = []
    for step in steps:
        if rows and rows[-1].wall * rows[-1].extra["time_step"] / step > EXUDYN_BUDGET:
            break
        rows.append(run_exudyn(case, step, quick))
    return rows


def best_exudyn(rows: list[Row]) -> Row | None:
    """Exudyn's best step: the completed run with the smallest energy drift."""
    done = [r for r in rows if r.completed and math.isfinite(r.drift)]
    return min(done, key=lambda r: r.drift) if done else None
