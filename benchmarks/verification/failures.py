"""Section 3.7 (runs that must fail, through the API and the CLI) and the reproductions of what
looked wrong in the runtime."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from ancf_runtime import Joint, Probe, Rotation, System

from .. import REPO_ROOT
from ..cases import (
    GRAVITY,
    KANE,
    KANE_LENGTH,
    PAPER_LENGTH,
    SCENES,
    berzeri_pendulum,
    clamped_beam,
    double_pendulum,
    paper_pendulum,
)
from ..markdown import fmt
from ..references import hanging_stretch
from .runs import (
    EC,
    GA,
    GA_UNDAMPED,
    EnergyHistory,
    Scheme,
    simulate,
    stability_step,
    static_tip,
    tip_probes,
)
from .section import Context, Section


def section_failure(ctx: Context) -> Section:
    sec = Section("failure", "3.7 Runs that must fail", ctx)
    system, _ = paper_pendulum()
    cases = [
        (
            f"rk4 with h = 1 ms (stability limit {fmt(stability_step(system, margin=1.0))} s)",
            paper_pendulum(),
            Scheme("rk4", 1e-3),
        ),
        (
            "generalized-alpha, h = 50 ms, max_iterations 6, max_step_cuts 2 (Berzeri pendulum, 16 elements)",
            berzeri_pendulum(16),
            Scheme("generalized-alpha", 0.05, max_step_cuts=2, max_iterations=6),
        ),
    ]
    rows = []
    for name, (case_system, arm), scheme in cases:
        result = simulate(case_system, scheme, 2.0, tip_probes(arm))
        finite = bool(np.all(np.isfinite(result.probes["tip"])) and np.all(np.isfinite(result.q)))
        rows.append(
            [
                name,
                result.status,
                result.t[-1],
                len(result.t),
                finite,
                result.stats.rejected_steps,
                result.message,
            ]
        )
    sec.table(
        "Failing runs through the API (green-lagrange + exact, full quadrature)",
        [
            "run",
            "status",
            "last converged t (s)",
            "stored samples",
            "partial results finite",
            "rejected",
            "message",
        ],
        rows,
    )
    code, summary, files = cli_failure()
    sec.say(
        "Through the CLI, `ancf run scenes/paper_pendulum.toml --set solver.integrator=rk4 --set solver.time_step=1e-3` "
        f"exits with code {sec.value('CLI exit code', code)}. Its summary.json says status '{summary.get('status')}' with "
        f"the message '{summary.get('message')}'. The results folder holds {', '.join(files)}, and result.npz loads with finite arrays."
    )
    return sec


def cli_failure() -> tuple[int, dict, list[str]]:
    """Run the CLI on a scene that must fail; (exit code, summary.json, files written)."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "failed"
        command = [
            sys.executable,
            "-c",
            "import sys; from ancf_runtime.app.cli import main; sys.exit(main(sys.argv[1:]))",
            "run",
            str(SCENES / "paper_pendulum.toml"),
            "--set",
            "solver.integrator=rk4",
            "--set",
            "solver.time_step=1e-3",
            "--out",
            str(out),
            "--no-plots",
            "--quiet",
        ]
        path = [str(REPO_ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]
        environment = dict(os.environ, PYTHONPATH=os.pathsep.join(path))
        process = subprocess.run(
            command, capture_output=True, text=True, env=environment, timeout=600, check=False
        )
        summary_path = out / "summary.json"
        summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
        files = sorted(p.name for p in out.iterdir()) if out.exists() else []
        if (out / "result.npz").exists():
            with np.load(out / "result.npz") as data:
                if not all(
                    np.all(np.isfinite(data[k])) for k in data.files if data[k].dtype.kind == "f"
                ):
                    files.append("(result.npz has non-finite values)")
        return process.returncode, summary, files


def section_findings(ctx: Context) -> Section:
    """Reproductions of what looked wrong in the runtime, with the numbers they give."""
    sec = Section("findings", "Reproductions", ctx)
    _finding_divergence(sec, ctx)
    driven, _ = clamped_beam(KANE, KANE_LENGTH, 10, rotation=Rotation("constant", 1.0))
    ec = simulate(driven, replace(EC, time_step=2e-3), 0.1, ())
    ga = simulate(driven, replace(GA, time_step=2e-3), 0.1, ())
    sec.say(
        "2. **energy-conserving + a prescribed rotation failed at the first step** (fixed). Reproduction: "
        "KANE beam, 10 elements, no gravity, clamp with `Rotation('constant', 1.0)`, "
        "`DynamicOptions(integrator='energy-conserving', time_step=2e-3, end_time=0.1)`. It ended with status "
        "failed at t = 7.8e-06 s after 13 rejections: the discrete gradient compared U(q1, t + h) with "
        "U(q0, t) in reduced coordinates, so the moving clamp broke Newton. With the driven node in the "
        "drive's frame (section 5.2) the step is written at the midpoint frame with an exact matrix: it now "
        f"ends with status {ec.status} at t = {sec.value('EC driven: last t', ec.t[-1], 's')} after "
        f"{sec.value('EC driven: rejected steps', ec.stats.rejected_steps)} rejections (generalized-alpha: "
        f"status {ga.status}, {sec.value('GA driven: steps', ga.stats.steps)} steps)."
    )
    stretch = {}
    for key, rotation, free in (
        ("plain", None, True),
        ("driven", Rotation("constant", 0.0), True),
        ("rigid", Rotation("constant", 0.0), False),
    ):
        system, beam = clamped_beam(
            KANE, KANE_LENGTH, 10, rotation=rotation, gravity=(GRAVITY, 0.0)
        )
        if rotation is not None:
            model = system.model
            model.joints[0] = Joint("clamp", beam.start_point, rotation=rotation, stretch=free)
            system = System(model)
        _, tip = static_tip(system, beam, load_steps=1)
        exact = hanging_stretch(KANE.mass_per_length, GRAVITY, KANE_LENGTH, KANE.axial_stiffness)
        stretch[key] = (tip[0] - KANE_LENGTH) / exact - 1
    sec.say(
        "3. **A driven clamp fixed the root stretch** (fixed: it now stretches unless the scene asks "
        "`stretch = false`). A driven clamp prescribed the whole slope r'(0) = R(theta) t0, so the axial "
        "strain at the root was held at 0. A KANE beam (10 elements) hanging along its axis under gravity, "
        "against rho A g L^2 / 2EA: the relative error of its stretch is "
        f"{sec.value('driven clamp: axial stretch error', stretch['driven'])} with `Rotation('constant', 0.0)`, "
        f"{sec.value('static clamp: axial stretch error', stretch['plain'])} with the ordinary clamp, and "
        f"{sec.value('stretch = false: axial stretch error', stretch['rigid'])} with `stretch = false` "
        "(the old behaviour, an error of O(element length))."
    )
    system, _ = paper_pendulum()
    sliver = simulate(system, replace(GA, time_step=1e-5), 1.0, (), sample=1e-2)
    sec.say(
        "4. **A sliver step at the end of a run.** The driver accumulates t += h, so 1e5 steps of 1e-5 s end "
        "just short of 1 s and one more step of ~1e-11 s follows: generalized-alpha with h = 1e-5 s and "
        f"end_time = 1 s reports {sec.value('sliver: steps for 1 s at 1e-5 s', sliver.stats.steps)} steps. That is harmless "
        "for the results, but step counts and `every` grids are off by one; computing t = k h would avoid it."
    )
    sec.say(
        "5. **The chord error** (sections 3.1, 3.4, 3.6) is not a bug, but it is worth documenting. The "
        "midpoint rule of the energy-conserving scheme evaluates elastic forces at the mean of absolute "
        "positions, so axial forces, pin reactions and axial strain energy of rotating stiff beams are wrong "
        "by EA (w h)^2 / 8. Positions stay second-order accurate. Users who read forces from that scheme "
        "need (w h)^2 EA / 8 << N. Generalized-alpha no longer has it: since issue 12 it holds the "
        "equations of motion at t_n+1 (Arnold & Bruls 2007), where the Chung-Hulbert form it had before "
        "evaluated the forces at q_n+1-alpha_f and was off by EA alpha_f (1 - alpha_f) (w h)^2 / 2."
    )
    return sec


def _finding_divergence(sec: Section, ctx: Context) -> None:
    """Generalized-alpha diverges on the double pendulum and stores absurd 'converged' states."""
    end = 12.0
    runs = [
        ("C engine", 4, GA),
        ("C engine, rho_inf 1", 4, GA_UNDAMPED),
        ("C engine, 8 elements per beam", 8, GA),
    ]
    runs += ctx.pick([("Python engine", 4, replace(GA, engine="python"))], [])
    rows = []
    for label, elements, scheme in runs:
        system, _, arm2 = double_pendulum(elements=elements)
        result = simulate(
            system, scheme, end, (Probe("tip", "position", arm2.end_point),), sample=1e-3
        )
        history = EnergyHistory.of(result)
        reach = float(np.max(np.hypot(*result.probes["tip"].T)))
        rows.append(
            [
                label,
                elements,
                scheme.label(),
                result.status,
                history.blow_up,
                result.t[-1],
                reach,
                np.max(result.energy["total"]),
                result.extra.get("engine", "-"),
            ]
        )
    sec.table(
        f"Generalized-alpha on the double pendulum (green-lagrange + exact, full quadrature), {fmt(end)} s; a tip can be at most 3.6 m from A",
        [
            "run",
            "elements per beam",
            "integrator",
            "status",
            "blow-up at t (s)",
            "last stored t (s)",
            "max stored abs(r_tip) (m)",
            "max stored E (J)",
            "engine",
        ],
        rows,
    )
    if math.isnan(rows[0][4]) and rows[0][3] == "ok":
        sec.say(
            f"1. Generalized-alpha (rho_inf 0.9, h = 1 ms) did not diverge on the double pendulum within {fmt(end)} s."
        )
        return
    if math.isnan(rows[0][4]):
        sec.say(
            "1. Generalized-alpha (rho_inf 0.9) at a fixed h = 1 ms stops on the double pendulum at "
            f"t = {sec.value('divergence: fixed-step stop', rows[0][5], 's')}, at its first bad step "
            "(the divergence monitor checks every step; the message names the element and its "
            "stretch), and keeps no blown-up state: the largest stored energy is "
            f"{sec.value('divergence: max stored energy', rows[0][7], 'J')} and no stored tip is beyond "
            "the 3.6 m the beams reach. Before issue 12 the driver kept converged states of a diverged "
            "run (tips far beyond that reach, energies of 1e9 J). With error control, the default, the "
            "run completes 100 s (section 3.3)."
        )
        return
    sec.say(
        "1. **Generalized-alpha diverges on the double pendulum, and the driver keeps the diverged states.** "
        "Reproduction: `double_pendulum()` of this script (E = 68.95 GPa, 4 elements per beam), "
        "`DynamicOptions(time_step=1e-3, spectral_radius=0.9, end_time=12)`. The total energy first drains "
        "(the folds at B excite vibrations that are damped) and then explodes. Newton keeps converging on states "
        f"whose tip is up to {sec.value('divergence: max stored tip distance', rows[0][6], 'm')} from the pin and whose "
        f"energy reaches {sec.value('divergence: max stored energy', rows[0][7], 'J')}, while the driver cuts h down to "
        f"h / 2^max_step_cuts = {sec.value('smallest step', GA.time_step / 2**GA.max_step_cuts, 's')}. Only then does the run "
        "end as failed, and the 'results up to the last converged state' it keeps include all of that garbage. "
        "The explicit steppers test for divergence (|q| or |v| beyond a large multiple of their scales); the "
        "implicit ones do not, and a test on |q| alone would hardly catch a tip "
        f"{sec.value('divergence: stored reach / beam reach', rows[0][6] / (2 * PAPER_LENGTH))} times farther out "
        "than the beams reach. A test on the "
        "energy (E - E0 - W_external > the kinetic energy scale) or on the stretch would stop the run at the "
        "blow-up and keep the last physical state. Section 3.3 compares h = 0.5 ms and rho_inf = 0.6."
    )
