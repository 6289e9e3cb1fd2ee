"""The results as Markdown tables, work-precision fronts, time ratios at equal error, figures."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import REPO_ROOT
from ..markdown import or_na, pipe_table
from ..plotting import pyplot, save
from .reference import Reference
from .scenes import FORMULATION, Scene
from .sweep import DEFAULTS_CURVE, Point

TABLE_HEADERS = [
    "scene",
    "code",
    "integrator",
    "step/tol",
    "elements",
    "backend",
    "engine",
    "steps",
    "rejected",
    "Newton iterations",
    "wall median [s]",
    "min [s]",
    "runs",
    "call [s]",
    "max tip error [m]",
]


def table(points: list[Point]) -> list[str]:
    """Every setting of every scene: statistics, timing and error."""
    rows = []
    for p in points:
        m = p.first
        steps = str(m.steps)
        if m.nominal_steps is not None and m.steps != m.nominal_steps:
            steps += f" (nominal {m.nominal_steps})"
        newton = "0" if p.integrator in ("rk4", "adaptive-explicit") else str(m.newton)
        if m.jacobians is not None:
            newton += f" ({m.jacobians} jac)"
        error = or_na(p.error, ".2e") if m.ok else f"FAILED: {m.message[:60]}"
        rows.append(
            [
                p.scene,
                p.code,
                p.integrator,
                p.setting,
                str(p.elements),
                p.backend,
                m.engine,
                steps,
                "n/a" if m.rejected is None else str(m.rejected),
                newton,
                or_na(p.wall, ".4f"),
                or_na(min(p.walls, default=math.nan), ".4f"),
                str(len(p.walls)),
                or_na(p.call, ".4f"),
                error + (f" ({p.note})" if p.note else ""),
            ]
        )
    return pipe_table(TABLE_HEADERS, rows)


@dataclass(frozen=True)
class Front:
    """Work-precision front of one curve: for rising error, only the runs that are faster than
    every more accurate run; `largest` is the largest error any run of the curve had."""

    errors: np.ndarray
    walls: np.ndarray
    largest: float

    @classmethod
    def of(cls, points: list[Point]) -> Front:
        pairs = sorted(
            (p.error, p.wall) for p in points if math.isfinite(p.error) and math.isfinite(p.wall)
        )
        fx: list[float] = []
        fy: list[float] = []
        for x, y in pairs:
            if not fy or y < fy[-1]:
                fx.append(x)
                fy.append(y)
        return cls(np.array(fx), np.array(fy), pairs[-1][0] if pairs else math.nan)

    def time_at(self, error: float, bound_beyond: bool = False) -> tuple[float, bool]:
        """(wall at `error`, flat): log-log interpolation along the front; between the front's
        largest error and the largest measured error, the wall of the front's last run (that run
        is at least as accurate, so the time is an upper bound: flat = True); nan outside, or
        with bound_beyond (our curves) the same upper bound above every measured error too: a
        curve whose cheapest run is more accurate than `error` (RK4 at its largest stable step)
        reaches `error` in at most that run's time."""
        ex, ey = self.errors, self.walls
        if len(ex) == 0 or not math.isfinite(error) or error < ex[0]:
            return math.nan, False
        if error > ex[-1]:
            within = error <= self.largest or bound_beyond
            return (float(ey[-1]), True) if within else (math.nan, False)
        if len(ex) == 1:
            return float(ey[0]), False
        return float(np.exp(np.interp(np.log(error), np.log(ex), np.log(ey)))), False


def _cell(value: float, flat: bool, spec: str = ".4f") -> str:
    return or_na(value, spec) + ("*" if flat and math.isfinite(value) else "")


def ratios(points: list[Point], scene: str) -> list[str]:
    """Our time over Exudyn's at equal error, per point and at 1e-3 / 1e-5 m."""
    mine = [p for p in points if p.scene == scene]
    exu = [p for p in mine if p.code == "exudyn" and p.usable]
    if not exu:
        return ["(no Exudyn points)"]
    front = Front.of(exu)
    lines = [
        f"Exudyn's work-precision front spans max tip errors {front.errors[0]:.2e} .. "
        f"{front.errors[-1]:.2e} m (its runs reach up to {front.largest:.2e} m). Times are "
        "interpolated linearly in log-log along each front; * = beyond the front's largest error "
        "(a coarser step was not faster), the time of the front's last run, an upper bound; "
        "n/a = outside the measured range (no extrapolation).",
        "",
    ]
    rows = []
    for p in mine:
        if p.code != "ours" or not p.usable:
            continue
        t_exu, flat = front.time_at(p.error)
        label = f"{p.integrator} {p.setting} ({p.backend}, {p.first.engine})"
        ratio = p.wall / t_exu if math.isfinite(t_exu) else math.nan
        rows.append(
            [
                label,
                f"{p.error:.2e}",
                f"{p.wall:.4f}",
                _cell(t_exu, flat),
                _cell(ratio, flat, ".3f"),
            ]
        )
    headers = ["our setting", "our error [m]", "our wall [s]", "Exudyn wall at that error [s]"]
    lines += [*pipe_table([*headers, "ours / Exudyn"], rows), ""]
    rows = []
    for name, at in curve_ratios(points, scene).items():
        cells = [name]
        for e in ERRORS:
            t, r, flat = at[e]
            cells += [_cell(t, flat), _cell(r, flat, ".3f")]
        rows.append(cells)
    ratio = "ours / Exudyn"
    headers = ["curve", "wall at 1e-3 m [s]", ratio, "wall at 1e-5 m [s]", ratio]
    return lines + pipe_table(headers, rows)


ERRORS = (1e-3, 1e-5)  # m: the tip errors at which the times are compared
# Issue 12: at least 8x faster at 1e-3 m and 4x at 1e-5 m; 3x on the 64-element pendulum.
TARGETS = {"pendulum64": (1 / 3, 1 / 3)}
DEFAULT_TARGET = (1 / 8, 1 / 4)


def curve_ratios(
    points: list[Point], scene: str
) -> dict[str, dict[float, tuple[float, float, bool]]]:
    """For each of our curves of a scene: {error: (our wall, ours / Exudyn's, flat)}, both
    times interpolated along the fronts; flat: one of them is an upper bound (see Front)."""
    mine = [p for p in points if p.scene == scene and p.usable]
    exu = [p for p in mine if p.code == "exudyn"]
    if not exu:
        return {}
    exu_at = {e: Front.of(exu).time_at(e) for e in ERRORS}
    curves: dict[str, list[Point]] = {}
    for p in mine:
        if p.code == "ours":
            curves.setdefault(p.curve, []).append(p)
    out = {}
    for name, ps in curves.items():
        f = Front.of(ps)
        out[name] = {}
        for e in ERRORS:
            t, flat = f.time_at(e, bound_beyond=True)  # never beyond Exudyn's measured range
            t_exu, flat_exu = exu_at[e]
            r = t / t_exu if math.isfinite(t) and math.isfinite(t_exu) else math.nan
            out[name][e] = (t, r, flat or flat_exu)
    return out


def targets(points: list[Point], scenes: list[str]) -> list[str]:
    """The speed targets of issue 12 against the best of our curves and the defaults' curve."""
    rows = []
    for scene in scenes:
        ratios_of = curve_ratios(points, scene)
        if not ratios_of:
            continue
        goal = TARGETS.get(scene, DEFAULT_TARGET)
        cells = [scene]
        verdicts = []
        for e, target in zip(ERRORS, goal, strict=True):
            finite = {c: at[e] for c, at in ratios_of.items() if math.isfinite(at[e][1])}
            best = min(finite, key=lambda c: finite[c][1]) if finite else None
            ga = ratios_of.get(DEFAULTS_CURVE, {}).get(e, (math.nan, math.nan, False))
            if best is None:
                cells += [f"<= {target:.3f}", "n/a", "n/a", _cell(ga[1], ga[2], ".3f")]
                verdicts.append("n/a")
                continue
            _, r, flat = finite[best]
            cells += [f"<= {target:.3f}", best, _cell(r, flat, ".3f"), _cell(ga[1], ga[2], ".3f")]
            verdicts.append("holds" if r <= target else "does not hold")
        rows.append([*cells, " / ".join(verdicts)])
    headers = [
        "scene",
        "target at 1e-3 m",
        "our best curve",
        "ours / Exudyn",
        "defaults (GA error control, auto Newton)",
        "target at 1e-5 m",
        "our best curve",
        "ours / Exudyn",
        "defaults",
        "verdict (1e-3 / 1e-5 m)",
    ]
    return pipe_table(headers, rows)


def plot(points: list[Point], scene: Scene, ref: Reference, folder: Path, suffix: str) -> str:
    """The work-precision figure of a scene; its path, or why there is none."""
    try:
        fig, ax = pyplot().subplots(figsize=(7, 5))
    except ImportError:
        return "matplotlib is not installed: plot skipped"
    curves: dict[str, list[Point]] = {}
    for p in points:
        if p.scene == scene.key and p.usable and math.isfinite(p.error):
            curves.setdefault(p.curve, []).append(p)
    for name, ps in curves.items():
        ps = sorted(ps, key=lambda p: p.error)
        style = "s--" if name.startswith("Exudyn") else "o-"
        ax.loglog([p.error for p in ps], [p.wall for p in ps], style, label=name)
    ax.axvline(ref.self_error, color="0.5", ls=":", lw=1)
    ax.annotate(
        "reference self-check",
        (ref.self_error, 0.02),
        xycoords=("data", "axes fraction"),
        rotation=90,
        fontsize=7,
        color="0.4",
        ha="right",
        va="bottom",
    )
    ax.set_xlabel("max tip position error [m]")
    ax.set_ylabel("wall time of the solve, median [s]")
    ax.set_title(f"{scene.title}\n{FORMULATION.describe()}, {scene.end_time:g} s", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    path = folder / f"work_precision_{scene.key}{suffix}.png"
    fig.tight_layout()
    return str(save(fig, path, dpi=120).relative_to(REPO_ROOT))
