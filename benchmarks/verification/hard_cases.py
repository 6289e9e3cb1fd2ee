"""Sections 3.1-3.3, hard cases: the hard-case suite (benchmarks/hard/) as report sections.

One run of the suite (`python -m benchmarks.hard_cases`, or this section of
`python benchmarks/report.py`) measures every case with every integrator and Exudyn beside it;
this module writes what it measured: 3.1 the stiff and the whirling beam against their closed
forms, 3.2 the very flexible beams, 3.3 the 100 s double pendulum, the runs that blow up and
the targets of issue 12.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..cases import DEFAULT_MODEL, EXUDYN_MODEL, GRAVITY, PAPER, PAPER_LENGTH
from ..hard.cases import BLOW_UPS, CASES, PIN_FORCE, WHIRL_SPEED
from ..hard.runs import Row, best_exudyn
from ..hard.suite import Suite, run_suite
from ..hard.tables import (
    EXUDYN_HEADERS,
    RUN_HEADERS,
    exudyn_cells,
    failures,
    run_cells,
    targets,
    verdict,
)
from ..markdown import fmt
from ..plotting import pyplot, time_axes
from ..references import rigid_bottom_angular_velocity
from .section import Context, Section

GROUPS = {
    "stiff": ("stiff100", "stiff1e4", "whirl"),
    "flexible": ("berzeri32", "berzeri64", "chain", "spin_up"),
    "long": ("double",),
}
SUITE_NOTE = (
    "Integrators: generalized-alpha with error control (the defaults: rho_inf 0.9, time_step = 1 ms "
    "the first and largest step, error_tolerance 1e-4), generalized-alpha at a fixed h = 1 ms "
    "(adaptive = false), the energy-conserving scheme with error control (error_tolerance 1e-4), and, "
    "in a short window, rk4 at 0.9 x its stability limit, adaptive-explicit (Dormand-Prince, "
    "tolerance 1e-6) and radau (scipy, tolerance 1e-6; models up to 200 unknowns). Energy "
    "E = T + U + U_g - W of the samples stored every 1 ms: growth = max (E - E0) / max T, "
    "abs(dE) = max abs(E - E0) / max T. Rejected steps by reason (Newton failed / local error "
    "above the tolerance / refused by the divergence monitor), rejected % of all attempts. Wall "
    "times are the solver's (stats.wall_time) on a shared machine. 'k takeovers' beside the steps: "
    "where generalized-alpha with error control found no step that did not gain energy (a beam "
    "folding inside an element), the energy-conserving scheme took over from the last stored "
    "sample for 50 ms, k times in the run (ancf_runtime/solvers/dynamics/takeover.py); its steps "
    "and rejections are counted in the row."
)
EXUDYN_NOTE = (
    "Exudyn 1.13.6: ObjectANCFCable2D (engineering strain, Reissner curvature, full quadrature), "
    "generalized-alpha rho_inf 0.9 at fixed steps (Exudyn has no error control for implicit "
    "schemes; its adaptiveStep halves a step whose Newton fails), Newton tolerances of "
    "benchmarks/exudyn_peer.py (relative 1e-6); its energy is computed by our kernels of the same "
    "formulation from its stored node coordinates and velocities, its pin force from the "
    "constraint forces of the pin. 'claims': what SolveDynamic reports. Ours beside it: the "
    "defaults on the same formulation. Exudyn's best step: the completed run with the smallest "
    "abs(dE) of h = 1, 0.25, 0.1 ms (a finer step is skipped when its predicted wall time exceeds 150 s)."
)


def case_table(sec: Section, suite: Suite, keys: Sequence[str]) -> None:
    rows = [[CASES[r.case].title, *run_cells(r)] for k in keys for r in suite.of(k)]
    if rows:
        sec.table(
            f"{DEFAULT_MODEL.describe()}: every integrator",
            ["case", *RUN_HEADERS],
            rows,
        )


def exudyn_table(sec: Section, suite: Suite, keys: Sequence[str]) -> None:
    if suite.exudyn_missing:
        sec.say(f"Exudyn did not run: {suite.exudyn_missing}.")
        return
    rows = []
    for key in keys:
        mine = suite.of(key, suite.exudyn)
        exu = [r for r in mine if r.code == "exudyn"]
        best = best_exudyn([r for r in exu if "default" not in r.setting])
        shown = [r for r in mine if r.code == "ours" or r is best or r.extra["time_step"] == 1e-3]
        rows += [[CASES[key].title, *exudyn_cells(r)] for r in shown]
    if rows:
        sec.table(
            f"Side by side with Exudyn ({EXUDYN_MODEL.describe()})", ["case", *EXUDYN_HEADERS], rows
        )


def failure_lines(sec: Section, rows: Sequence[Row]) -> None:
    lines = failures(rows)
    if lines:
        sec.say("Runs that stopped, in their own words:")
        sec.lines.extend(f"- {line}" for line in lines)
        sec.lines.append("")


def pick(suite: Suite, case: str, integrator: str) -> Row | None:
    for r in suite.of(case):
        if r.extra.get("integrator") == integrator:
            return r
    return None


def stiff_text(sec: Section, suite: Suite) -> None:
    ga = [r for k in GROUPS["stiff"] if (r := pick(suite, k, "ga")) is not None]
    ec = [r for k in GROUPS["stiff"] if (r := pick(suite, k, "ec")) is not None]
    if ga:
        sec.say(
            "**Generalized-alpha** (Arnold & Bruls: equilibrium at t_n+1) gives the closed forms: "
            + ", ".join(
                f"{CASES[r.case].title}: {sec.value(f'hard: GA answer, {r.case}', r.answer, digits=5)}"
                for r in ga
            )
            + " of the rigid value (pin force 5/2 m g = "
            f"{sec.value('hard: 5/2 m g', PIN_FORCE, 'N')}, tension rho A w^2 L^2 / 2). The "
            "Chung-Hulbert form that the runtime had before evaluated the forces at "
            "q_n+1-alpha_f and reported 11,600 x the pin force and 2.9 x the tension."
        )
    bottom = rigid_bottom_angular_velocity(PAPER_LENGTH, GRAVITY)
    strain = (bottom * 1e-3) ** 2 / 8
    sec.say(
        "**The chord error of absolute coordinates**, which the energy-conserving scheme keeps. The "
        "midpoint rule evaluates the elastic force at (q_n + q_n+1)/2. For a beam turning at omega, the "
        "mean of two points on a circle lies inside the chord, so the force sees the beam shortened by "
        "the strain (omega h)^2 / 8, whatever E is, and its stored states carry that strain: the axial "
        f"force is off by EA (omega h)^2 / 8. At the bottom of the rigid swing, omega = sqrt(3g/L) = "
        f"{sec.value('omega at the bottom', bottom, 'rad/s')}; at h = 1 ms the strain is "
        f"{sec.value('chord strain at the bottom (midpoint, h = 1 ms)', strain)}, which puts "
        + ", ".join(
            f"{sec.value(f'chord force at E x {f:g}', PAPER.stiffer(f).axial_stiffness * strain, 'N')} into the pin at E x {f:g}"
            for f in (1e2, 1e4)
        )
        + ". Error control does not see it: it is a steady offset of the shape, not a local error of "
        "the trajectory (the positions move by the strain times L, far below the tolerance). In "
        "the table the energy-conserving answers are "
        + ", ".join(f"{r.case} {fmt(r.answer)}" for r in ec)
        + ". It falls as h^2: a pin force within 1 % at E x 1e4 needs h of order 10 ns."
    )


def plotted(row: Row) -> bool:
    """The runs of the energy figure: ours (defaults and energy-conserving), Exudyn at 1 ms."""
    if row.history is None:
        return False
    if row.code == "exudyn":
        return row.extra["time_step"] == 1e-3 and "default" not in row.setting
    return (
        row.extra.get("integrator") in ("ga", "ec") and row.formulation == DEFAULT_MODEL.describe()
    )


def energy_figure(sec: Section, suite: Suite, keys: Sequence[str], name: str) -> None:
    curves = [
        (k, r) for k in keys for r in [*suite.of(k), *suite.of(k, suite.exudyn)] if plotted(r)
    ]
    if not curves:
        return
    fig, axes = pyplot().subplots(1, len(keys), figsize=(5.5 * len(keys), 4.0), squeeze=False)
    for ax, key in zip(axes[0], keys, strict=True):
        for k, r in curves:
            if k == key:
                label = f"{r.code}: {r.setting}"
                ax.plot(*r.history, lw=0.8, label=label[:60])
        time_axes(ax, CASES[key].title, "(E - E0) / max T")
        ax.set_ylim(-1.05, 0.25)
        ax.legend(fontsize=7)
    sec.figure(fig, name, "Total energy of the hard cases, each run until it stops")


def blow_up_table(sec: Section, suite: Suite) -> None:
    if not suite.blow_ups:
        return
    rows = [
        [
            BLOW_UPS[r.case].title,
            r.setting,
            "failed" if not r.completed else "completed",
            r.last_t,
            r.wall,
            r.steps,
            r.rejected,
            r.message,
        ]
        for r in suite.blow_ups
    ]
    sec.table(
        "Runs that blow up: the time to stop (first bad step at the start)",
        ["model", "integrator", "status", "last t (s)", "wall (s)", "steps", "rejected", "message"],
        rows,
    )


def target_table(sec: Section, suite: Suite) -> None:
    found = targets(suite.rows, suite.blow_ups, suite.delays)
    sec.table(
        "The targets of issue 12, measured",
        ["target", "measured", "verdict"],
        [[t.what, t.measured, verdict(t.holds)] for t in found],
    )


def dissipation_text(sec: Section, suite: Suite) -> None:
    """What the targets do not say: how much energy the defaults' numerical damping takes, and
    what Exudyn's runs that claim success hold at their end."""
    ga = [r for k in suite.cases if (r := pick(suite, k, "ga")) is not None]
    lossy = sorted((r for r in ga if r.drift == r.drift and r.drift > 1e-3), key=lambda r: -r.drift)
    if lossy:
        sec.say(
            "**What the targets do not say.** The defaults never gain energy, but rho_inf = 0.9 "
            "damps what the step does not resolve, and over many small steps that adds up: the "
            "defaults lose "
            + ", ".join(
                f"{sec.value(f'hard: GA energy loss, {r.case}', r.drift, digits=2)} of max T on "
                f"the {CASES[r.case].title} over {fmt(r.window)} s"
                for r in lossy
            )
            + ". Only the energy-conserving scheme keeps the energy of these runs (to the abs(dE) "
            "column above), at a wall time up to "
            + fmt(
                max(
                    (e.wall / r.wall for r in lossy if (e := pick(suite, r.case, "ec"))),
                    default=float("nan"),
                ),
                2,
            )
            + " x that of the defaults."
        )
    silent = [
        r
        for r in suite.exudyn
        if r.code == "exudyn" and r.completed and r.growth == r.growth and r.growth > 1e-2
    ]
    if silent:
        sec.say(
            "Exudyn reports success on runs whose energy grew: "
            + ", ".join(
                f"{CASES[r.case].title} ({r.setting}): by {fmt(r.growth, 3)} of max T, "
                f"{fmt(r.extra.get('largest_total_energy', float('nan')), 3)} J at most"
                for r in silent
            )
            + "."
        )


def sections_of(suite: Suite, ctx: Context) -> Section:
    """Sections 3.1-3.3 as one Section (3.2 and 3.3 are headings inside it)."""
    sec = Section(
        "hard", "3.1 Stiff and whirling beams: pin force and tension against closed forms", ctx
    )
    quick = " (quick: shortened windows)" if suite.quick else ""
    sec.say(
        "The hard-case suite (`python -m benchmarks.hard_cases`, benchmarks/hard/) runs every case with "
        f"every integrator{quick}. {SUITE_NOTE}"
    )
    sec.say(
        f"The paper pendulum with E x 100 and E x 1e4 swings from horizontal; a rigid rod pulls on its "
        f"pin with at most 5/2 m g. The paper beam whirls at {WHIRL_SPEED:g} rad/s without gravity, "
        "for two whole revolutions; its rigid tension at the pin is rho A w^2 L^2 / 2 (the mean pin force)."
    )
    case_table(sec, suite, GROUPS["stiff"])
    stiff_text(sec, suite)
    exudyn_table(sec, suite, GROUPS["stiff"])
    sec.say(EXUDYN_NOTE)

    sec.lines += [
        "### 3.2 Very flexible beams: Berzeri-Shabana at 32 and 64 elements, a chain, the spin-up beam",
        "",
    ]
    sec.say(
        "Berzeri & Shabana's pendulum (L = 1.2 m, E = 0.7 MPa) at 32 and 64 elements, released "
        "horizontal, 20 s; a chain of three such beams joined by revolutes, pinned at one end, 10 s; "
        "Kane's spin-up beam (scenes/spin_up_beam.toml: to 6 rad/s in 15 s, above its first bending "
        "frequency 3.80 rad/s, no gravity), 20 s, whose answer is the stretch u1 once the hub turns "
        "steadily against the rigid bar's rho A w^2 L^3 / (3 EA). The driven clamp does work no "
        "energy balance accounts for, so its energy columns are empty and the monitor does not watch it."
    )
    case_table(sec, suite, GROUPS["flexible"])
    exudyn_table(sec, suite, GROUPS["flexible"])
    failure_lines(sec, [r for k in GROUPS["flexible"] for r in suite.of(k)])

    sec.lines += ["### 3.3 The double pendulum for 100 s, runs that blow up, and the targets", ""]
    case_table(sec, suite, GROUPS["long"])
    exudyn_table(sec, suite, GROUPS["long"])
    failure_lines(sec, [r for k in GROUPS["long"] for r in suite.of(k)])
    energy_figure(
        sec,
        suite,
        [k for k in ("berzeri64", "chain", "double") if k in suite.cases],
        "hard_cases_energy",
    )
    blow_up_table(sec, suite)
    if suite.delays:
        sec.say(
            "Failed fixed-step runs stop "
            + ", ".join(
                f"{CASES[k].title}: {sec.value(f'hard: stop delay, {k}', d, 's')}"
                for k, d in suite.delays.items()
            )
            + " after their last accepted step (their wall time minus that of the same run ending "
            "at that step)."
        )
    target_table(sec, suite)
    dissipation_text(sec, suite)
    return sec


def section_hard(ctx: Context) -> Section:
    return sections_of(run_suite(quick=ctx.quick), ctx)
