"""The three parts of the floating-frame comparison: Fig. 4, the spin-up beam, wall time against error."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ancf_runtime import floating_frame as ff

from ..markdown import pipe_table
from ..plotting import save
from .runs import (
    KANE6,
    KANE_SPEEDS,
    PENDULUM,
    SOFT,
    Measurement,
    Setting,
    measure,
    run,
    spin_up,
    sweep,
)


# ------------------------------------------------------------------------------ 1. Fig. 4
def figure4(plt, quick: bool, figures: Path) -> tuple[list[str], dict]:
    """The paper's Fig. 4 for both E: u2(t) of ANCF (4 and 32 elements) and both FFR models."""
    rows = []
    numbers = {}
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for ax, case, e in zip(axes, (PENDULUM, SOFT), (68.95, 6.895), strict=True):
        step = 2.5e-4 if quick else 1e-4
        ref = run(case, Setting("ancf", "generalized-alpha", step, 32, spectral_radius=1.0), 1e-3)
        runs = {
            "ANCF, 32 elements": ref,
            "ANCF, 4 elements (the paper's mesh)": run(
                case, Setting("ancf", "generalized-alpha", 1e-3, 4), 1e-3
            ),
            "FFR linear, 3 modes": run(case, Setting("linear", "energy-conserving", 1e-3), 1e-3),
            "FFR stiffened, 3 modes": run(
                case, Setting("stiffened", "energy-conserving", 1e-3), 1e-3
            ),
        }
        styles = ("k-", "k:", "C3--", "C0-.")
        for (label, result), style in zip(runs.items(), styles, strict=True):
            u = result.probes["u"][:, 1]
            ax.plot(result.t, u, style, lw=1.3, label=label)
            k = min(len(u), len(ref.t))
            error = float(np.abs(u[:k] - ref.probes["u"][:k, 1]).max())
            status = "ok" if result.ok else f"failed at t = {result.t[-1]:.3g} s"
            rows.append([str(e), label, f"{np.abs(u).max():.4g}", f"{error:.3g}", status])
            numbers[(e, label)] = (float(np.abs(u).max()), error)
        ax.set_ylabel("transverse tip deflection u2 (m)")
        ax.set_title(f"E = {e} GPa")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        if e == 6.895:
            energy = runs["FFR stiffened, 3 modes"].energy["total"]
            numbers["energy"] = float(np.abs(energy).max())
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Fig. 4: transverse tip deflection, ANCF against the floating frame")
    fig.tight_layout()
    save(fig, figures / "ff_fig4_tip_deflection.png", dpi=120)
    headers = ["E (GPa)", "model", "max abs(u2) (m)", "max error vs ANCF 32 el (m)", "status"]
    return pipe_table(headers, rows), numbers


# ------------------------------------------------------------------------------ 2. spin-up
def spin_up_section(plt, quick: bool, figures: Path) -> tuple[list[str], dict]:
    """Kane's beam at several speeds: ANCF against the linear and stiffened models."""
    rows = []
    numbers = {}
    fig, axes = plt.subplots(len(KANE_SPEEDS), 1, figsize=(8, 10), sharex=True)
    for ax, speed in zip(axes, KANE_SPEEDS, strict=True):
        case = spin_up(speed)
        ancf = run(case, Setting("ancf", "generalized-alpha", 5e-3 if quick else 2e-3, 16), 1e-2)
        runs = {v: run(case, Setting(v, "energy-conserving", 1e-2), 1e-2) for v in ff.VARIANTS}
        peak = float(np.abs(ancf.probes["u"][:, 1]).max())
        stiffened = runs["stiffened"]
        error = float(np.abs(stiffened.probes["u"][:, 1] - ancf.probes["u"][:, 1]).max())
        linear = runs["linear"]
        if linear.ok:
            linear_text = f"ok, max abs(u2) = {np.abs(linear.probes['u'][:, 1]).max():.3g} m"
        else:
            linear_text = (
                f"**failed** at t = {linear.t[-1]:.3g} s (critical speed "
                f"{linear.extra['critical_speed']:.3f} rad/s passed at "
                f"t = {linear.extra['first_supercritical_time']:.3g} s)"
            )
        stiffened_peak = np.abs(stiffened.probes["u"][:, 1]).max()
        rows.append(
            [f"{speed:g}", f"{peak:.4g}", f"{stiffened_peak:.4g}", f"{error:.2g}", linear_text]
        )
        numbers[speed] = {
            "peak": peak,
            "linear_peak": float(np.abs(linear.probes["u"][:, 1]).max()),
            "error": error,
            "linear_ok": linear.ok,
            "linear_end": float(linear.t[-1]),
            "critical": linear.extra["critical_speed"],
            "crossed": linear.extra["first_supercritical_time"],
            "message": linear.message,
        }
        ax.plot(ancf.t, ancf.probes["u"][:, 1], "k-", lw=1.5, label="ANCF, 16 elements")
        ax.plot(stiffened.t, stiffened.probes["u"][:, 1], "C0--", lw=1.3, label="FFR stiffened")
        ax.plot(linear.t, linear.probes["u"][:, 1], "C3-", lw=1.0, label="FFR linear")
        if not linear.ok:
            ax.axvline(linear.t[-1], color="C3", ls=":", lw=1)
            ax.annotate(
                "linear: failed (diverged)",
                (linear.t[-1], 0.0),
                xytext=(5, 8),
                textcoords="offset points",
                color="C3",
                fontsize=8,
            )
        ax.set_ylim(-1.6 * peak, 1.6 * peak)
        ax.set_ylabel("u2 (m)")
        ax.set_title(f"spin-up to {speed:g} rad/s in 15 s", fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Kane, Ryan & Banerjee's beam: tip deflection in the rotating frame")
    fig.tight_layout()
    save(fig, figures / "ff_spin_up.png", dpi=120)
    headers = [
        "final speed (rad/s)",
        "ANCF max abs(u2) (m)",
        "stiffened max abs(u2) (m)",
        "stiffened error (m)",
        "linear",
    ]
    return pipe_table(headers, rows), numbers


SERIES_COLORS = {
    "ANCF (generalized-alpha, C engine)": "C0",
    "ANCF (generalized-alpha, Python engine)": "C1",
    "FFR linear (rk4, C engine)": "C2",
    "FFR stiffened (energy-conserving, C engine)": "C3",
    "FFR stiffened (rk4, C engine)": "C4",
    "FFR stiffened (energy-conserving, Python engine)": "C5",
}
TARGETS = (0.1, 0.03, 0.01, 3e-3, 1e-3)  # relative deflection errors of the tables


def series_of(m: Measurement) -> str:
    s, engine = m.setting, "C" if m.engine == "c" else "Python"
    if s.formulation == "ancf":
        return f"ANCF (generalized-alpha, {engine} engine)"
    return f"FFR {s.formulation} ({s.integrator}, {engine} engine)"


def pareto(points: list[Measurement]) -> list[Measurement]:
    """The settings no other setting beats in both wall time and error."""
    front, best = [], math.inf
    for m in sorted(points, key=lambda m: (m.wall, m.error)):
        if m.error < best:
            front.append(m)
            best = m.error
    return front


def fastest(
    measurements: list[Measurement], target: float, formulation: str, engine: str | None = None
) -> Measurement | None:
    """The quickest setting of a formulation ("ancf" or "ffr") with an error <= target."""
    ok = [
        m
        for m in measurements
        if m.error <= target
        and (m.setting.formulation == "ancf") == (formulation == "ancf")
        and (engine is None or m.engine == engine)
    ]
    return min(ok, key=lambda m: m.wall) if ok else None


def timing_section(plt, quick: bool, repeat: int, figures: Path) -> tuple[list[str], dict]:
    cases = (PENDULUM, KANE6, SOFT)
    lines, numbers, present = [], {}, set()
    fig, axes = plt.subplots(1, len(cases), figsize=(15, 4.8))
    for ax, case in zip(axes, cases, strict=True):
        print(f"timing {case.title}")
        every_time = 4e-2 if case.end_time > 2 else 4e-3  # a multiple of every swept step
        measurements, ref_error = measure(case, sweep(case, quick), repeat, every_time)
        numbers[case.name] = {"reference_error": ref_error, "measurements": measurements}
        by_series: dict[str, list[Measurement]] = {}
        for m in measurements:
            by_series.setdefault(series_of(m), []).append(m)
        present |= set(by_series)
        for series, points in sorted(by_series.items()):
            finite = [m for m in points if math.isfinite(m.error)]
            color = SERIES_COLORS.get(series, "C7")
            ax.loglog(
                [m.wall for m in finite],
                [m.error for m in finite],
                "o",
                color=color,
                ms=4,
                alpha=0.5,
            )
            front = pareto(finite)
            ax.loglog(
                [m.wall for m in front], [m.error for m in front], "-", color=color, label=series
            )
        ax.axhline(ref_error, color="grey", ls=":", lw=1)
        ax.set_title(case.title, fontsize=10)
        ax.set_xlabel("wall time of the integration (s), median")
        ax.grid(alpha=0.3, which="both")
        lines += [
            f"#### {case.title}",
            "",
            f"Reference: ANCF, 32 elements, trapezoidal; its error estimate (against 16 elements at "
            f"twice the step) is {ref_error:.2g}.",
            "",
        ]
        rows = []
        for target in TARGETS:
            a = fastest(measurements, target, "ancf")
            f = fastest(measurements, target, "ffr", engine="c")
            python = fastest(measurements, target, "ancf", engine="python")
            f_python = fastest(measurements, target, "ffr", engine="python")
            rows.append(
                [
                    f"{target:g}",
                    a.setting.label if a else "none reaches it",
                    f"{a.wall:.3g}" if a else "-",
                    f.setting.label if f else "none reaches it",
                    f"{f.wall:.3g}" if f else "-",
                    f"{a.wall / f.wall:.2g}" if a and f else "-",
                    f"{python.wall / f_python.wall:.2g}" if python and f_python else "-",
                ]
            )
            numbers[case.name][target] = (a, f)
            numbers[case.name][("python", target)] = (python, f_python)
        headers = ["error target", "fastest ANCF", "wall (s)", "fastest floating frame (C)"]
        headers += ["wall (s)", "ANCF / FFR", "both in Python: ANCF / FFR"]
        lines += [*pipe_table(headers, rows), ""]
    axes[0].set_ylabel("max abs(u2 - u2_ref) / max abs(u2_ref)")
    shown = [name for name in SERIES_COLORS if name in present]
    handles = [plt.Line2D([], [], color=SERIES_COLORS[n], marker="o", ms=4) for n in shown]
    axes[0].legend(handles, shown, fontsize=7, loc="lower left")
    fig.suptitle(f"Wall time against error (median of {repeat} runs; lines: Pareto fronts)")
    fig.tight_layout()
    save(fig, figures / "ff_work_precision.png", dpi=120)
    return lines, numbers


CLAIM_CASES = (("pendulum", "paper pendulum"), ("kane6", "spin-up to 6 rad/s"))
CLAIM_ROWS = (
    ("ANCF, C engine", "ancf", "c"),
    ("ANCF, Python engine", "ancf", "python"),
    ("floating frame, C engine", "ffr", "c"),
    ("floating frame, Python engine", "ffr", "python"),
)


def claim_table(timing: dict) -> list[str]:
    """The paper's timing claim re-measured: per case, at 10 % error and at the tightest error
    both formulations reach, the fastest setting of each formulation in each engine, its error
    against the reference and its median wall time, over the floating frame's in C."""
    rows = []
    for name, title in CLAIM_CASES:
        measurements = timing[name]["measurements"]
        both = [
            t
            for t in TARGETS
            if fastest(measurements, t, "ancf") and fastest(measurements, t, "ffr", engine="c")
        ]
        for target in sorted({TARGETS[0], *both[-1:]}, reverse=True):
            ffr_c = fastest(measurements, target, "ffr", engine="c")
            for label, formulation, engine in CLAIM_ROWS:
                m = fastest(measurements, target, formulation, engine)
                ran = any(
                    x.engine == engine
                    and (x.setting.formulation == "ancf") == (formulation == "ancf")
                    for x in measurements
                )
                missing = "none reaches it" if ran else "not run (no C engine for this model)"
                rows.append(
                    [
                        title,
                        f"{100 * target:g} %",
                        label,
                        m.setting.label if m else missing,
                        f"{100 * m.error:.2g} %" if m else "-",
                        f"{m.wall:.3g}" if m else "-",
                        f"{m.wall / ffr_c.wall:.3g}" if m and ffr_c else "-",
                    ]
                )
    headers = ["case", "error target", "formulation, engine", "fastest setting"]
    headers += ["its error", "wall (s)", "wall / floating frame in C"]
    return pipe_table(headers, rows)
