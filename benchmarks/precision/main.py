"""Work-precision benchmark of ancf_runtime side by side with Exudyn (ANCFCable2D).

Both codes integrate the same scenes with the same element model, Exudyn's ANCFCable2D and our
Formulation(axial="engineering", bending="reissner", quadrature="full") (see exudyn_peer.py
for what Exudyn's element computes). For every setting it measures

- the wall time of the solve only: model building is excluded on both sides (our System(...),
  Exudyn's items and mbs.Assemble()). Ours is SolverStats.wall_time of run_dynamic (start of the
  stepper to the last step; the result assembly afterwards, energies/probes/reactions of the
  stored samples, is reported separately as "call"); Exudyn's is the mbs.SolveDynamic call.
  Each setting runs once untimed (warm-up, C compilation), then the timed runs of a scene go
  round-robin over all its settings (ours and Exudyn alternate: A B C A B C ...); the figure is
  the median of the timed runs (--repeats, 5 by default; 3 for a setting whose warm-up took
  more than 10 s, whose warm-up then counts as the first of the 3);
- the error: the maximum over the run of the Euclidean tip position error at the stored output
  times (every 0.02 s, a multiple of every swept step), against a converged reference of the same
  formulation and mesh: our generalized-alpha at h = 3.90625e-6 s with Newton tolerance 1e-12,
  cached under benchmarks/.cache/ (key: scene, formulation, reference settings, runtime version
  and the generated kernel sources) and interpolated (cubic Hermite on tip position and velocity
  stored every 2.5e-4 s) at any output time off its grid.

It also checks that Exudyn's converged answer matches ours (both at a fine step against the
reference), the effect of Exudyn's Newton tolerance, Exudyn's step count with its default Newton
tolerances on the 16-element pendulum (the stall), and the start-to-result time of the CLI.

Run from the repository root: ``python benchmarks/work_precision.py [--quick] [--scenes ...]``
(or ``python -m benchmarks.work_precision``).
Writes benchmarks/results/work_precision[_quick].md, .json and one PNG per scene.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shlex
import sys
import time
import warnings

import numpy as np

import ancf_runtime

from .. import REPO_ROOT
from ..machine import available_cpus, cpu_name, git_state, load_average
from .checks import Checks, cli_timing, formulation_check, newton_check, overhead_check, stall_demo
from .reference import REFERENCE_STEP, REFERENCE_TOLERANCE, Reference, reference
from .runs import NEWTON_TOLERANCE, OUTPUT_INTERVAL, SPECTRAL_RADIUS
from .scaling import QUICK_SIZES, SIZES
from .scaling import measure as measure_scaling
from .scaling import table as scaling_table
from .scenes import DEFAULT_SCENES, FORMULATION, PEER_MISSING, SCENES, Scene, peer
from .sweep import (
    ADAPTIVE_LARGEST_STEP,
    ERROR_TOLERANCES,
    QUICK_STEPS,
    SLOW_REPEATS,
    SLOW_SECONDS,
    STEPS,
    VERY_SLOW_SECONDS,
    Point,
    measure,
    points_of,
)
from .tables import plot, ratios, table, targets

RESULTS_DIR = REPO_ROOT / "benchmarks" / "results"


def header(command: str, load_start: float | None) -> list[str]:
    import scipy

    affinity = available_cpus()
    return [
        "# Work-precision: ancf_runtime vs Exudyn",
        "",
        f"- machine: {cpu_name()}, nproc {os.cpu_count()}"
        + (f" (usable {affinity})" if affinity else "")
        + f", {platform.system()} {platform.release()}"
        + (
            f", 1-min load average {load_start:.2f} at the start and {os.getloadavg()[0]:.2f} at "
            "the end (a load above 1 means other processes shared the CPUs)"
            if load_start is not None
            else ""
        ),
        f"- date: {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M UTC}",
        f"- versions: ancf_runtime {ancf_runtime.__version__} (git {git_state(' + uncommitted changes')}), Exudyn "
        f"{peer.version() if peer else 'not installed'}, numpy {np.__version__}, scipy "
        f"{scipy.__version__}, Python {platform.python_version()}",
        f"- command: `{command}`",
    ]


def method_notes(scenes: list[Scene], refs: dict[str, Reference], repeats: int) -> list[str]:
    lines = [
        "",
        "## Method",
        "",
        f"- formulation on both sides: ours {FORMULATION.describe()}; Exudyn ObjectANCFCable2D "
        "(eps = |r'| - 1, kappa = (r' x r'')/(r'.r'), Gauss 5 axial / 3 bending points, "
        "useReducedOrderIntegration=0, strainIsRelativeToReference=0, massPerLength = rho A, "
        "axialStiffness = EA, bendingStiffness = EI, gravity by LoadMassProportional); the pin is "
        "two CoordinateConstraints (x, y of node 0 to ground), the revolute two "
        "CoordinateConstraints between the coincident nodes (Lagrange multipliers, index 3); ours "
        "eliminates the same coordinates.",
        f"- ours: generalized-alpha rho_inf = {SPECTRAL_RADIUS} (Arnold & Bruls: equilibrium at "
        "t_n+1), energy-conserving (midpoint + element-wise discrete gradient), at fixed steps and "
        "with error control (adaptive = true) over error_tolerance "
        f"{', '.join(f'{t:g}' for t in ERROR_TOLERANCES)} with time_step = {ADAPTIVE_LARGEST_STEP:g} s "
        "the first and largest step (err=...); generalized-alpha with modified and with auto "
        "Newton (a factorization kept while it converges, or while that is cheaper than a fresh "
        "one; its error left below 1e-13 of the state by Hairer's rate estimate; auto is the "
        "default) at fixed steps and with error control; rk4 at 0.8 x its stability limit "
        "2.785/omega_max (omega_max from the dense eigenproblem at the initial state), rounded "
        "down to 3 significant digits: the largest step a user would take, added when it is "
        "not a swept step, and at the swept steps below it; adaptive-explicit "
        "(Dormand-Prince 5(4), Python loop) at the listed tolerances; Newton: full, increment test "
        f"{NEWTON_TOLERANCE:g} relative to the state (DynamicOptions' tolerance); kernels backend "
        "'c' and the C stepper engine where it exists, one point with the Python loop and one "
        "with the NumPy kernels.",
        f"- Exudyn: {peer.ExudynSettings().describe() if peer else 'n/a'} (EigenSparse instead "
        "of EXUdense for more than 24 coordinates: measured faster there). Steps = "
        "currentStepIndex - 1 (accepted steps; a value above the nominal count is Exudyn's silent "
        "step reduction); Newton iterations = it.newtonStepsCount (jac = it.newtonJacobiCount); "
        "Exudyn does not count rejected steps (n/a).",
        f"- wall time: solve only, model building excluded on both sides; median of {repeats} "
        f"timed runs after one untimed warm-up, round-robin over all settings of a scene (ours and "
        f"Exudyn alternate); a setting whose warm-up exceeds {SLOW_SECONDS:g} s gets "
        f"{SLOW_REPEATS} runs with the warm-up as the first, beyond {VERY_SLOW_SECONDS:g} s (or "
        "diverged) the warm-up is the only run. 'call' = our whole run_dynamic call "
        "incl. the result assembly (energies, probes, ground reactions of the stored samples). "
        f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')} (one BLAS "
        "thread unless given: a spinning OpenBLAS worker competed with the timed runs).",
        f"- error: max over the stored samples (every {OUTPUT_INTERVAL:g} s; adaptive-explicit "
        "every 10th step) of |tip - tip_ref(t)|, tip_ref from our generalized-alpha at "
        f"h = {REFERENCE_STEP:g} s, Newton tolerance {REFERENCE_TOLERANCE:g}, same formulation "
        "and mesh. Errors near the reference self-check below are limited by the reference "
        "itself (its own error is about a third of the self-check for a second-order method).",
    ]
    for s in scenes:
        r = refs[s.key]
        lines.append(
            f"- reference {s.key}: {'cached' if r.cached else 'computed now'} "
            f"({r.path.relative_to(REPO_ROOT)}, {r.engine} engine, {r.wall:.1f} s to compute); "
            f"self-check max |ref(h) - ref(2h)| = {r.self_error:.1e} m"
        )
    return lines


# ---------------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="one scene, 3 steps, 3 repeats")
    parser.add_argument("--scenes", nargs="+", choices=sorted(SCENES), help="scenes to run")
    parser.add_argument("--repeats", type=int, help="timed runs per setting (default 5, quick 3)")
    parser.add_argument("--no-cli", action="store_true", help="skip the CLI timing")
    parser.add_argument("--no-stall-demo", action="store_true", help="skip the stall demo")
    parser.add_argument("--refresh-reference", action="store_true", help="recompute references")
    parser.add_argument(
        "--no-scaling", action="store_true", help="skip the cost per element and step table"
    )
    parser.add_argument(
        "--no-checks",
        action="store_true",
        help="skip the formulation, Newton-tolerance and overhead checks against Exudyn",
    )
    parser.add_argument(
        "--suffix",
        default=None,
        help="write work_precision<SUFFIX>.md/.json (default: _quick with --quick, else none)",
    )
    args = parser.parse_args(argv)
    command = "python " + shlex.join([os.path.relpath(sys.argv[0], REPO_ROOT), *sys.argv[1:]])
    warnings.simplefilter("ignore", DeprecationWarning)
    repeats = args.repeats or (3 if args.quick else 5)
    keys = args.scenes or (["pendulum4"] if args.quick else list(DEFAULT_SCENES))
    steps = QUICK_STEPS if args.quick else STEPS
    started = time.perf_counter()
    load_start = load_average()
    if peer is None:
        print(f"Exudyn is not available: {PEER_MISSING}; only our side runs", flush=True)
    scenes = [SCENES[k] for k in keys]
    points: list[Point] = []
    refs: dict[str, Reference] = {}
    checks = Checks()
    for scene in scenes:
        print(f"[{scene.key}] {scene.title}", flush=True)
        refs[scene.key] = reference(scene, args.refresh_reference)
        if peer is not None and not args.no_checks:
            formulation_check(scene, refs[scene.key], checks)
            newton_check(scene, checks)
            overhead_check(scene, checks)
        scene_points = points_of(scene, steps, args.quick, repeats)
        measure(scene_points, refs[scene.key])
        points += scene_points
    if peer is not None and not args.quick and not args.no_stall_demo:
        print("[stall demo]", flush=True)
        stall_demo(checks)
    scaling = []
    if not args.no_scaling:
        print("[scaling]", flush=True)
        scaling = measure_scaling(QUICK_SIZES if args.quick else SIZES, repeats)
    if not args.quick and not args.no_cli:
        print("[cli]", flush=True)
        cli_timing(checks)
    elif args.quick:
        checks.add("CLI timing: skipped in --quick")

    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    suffix = args.suffix if args.suffix is not None else "_quick" if args.quick else ""
    lines = header(command, load_start) + method_notes(scenes, refs, repeats)
    lines += ["", "## Checks", ""] + [f"- {line}" for line in checks.lines]
    lines += ["", "## Targets of issue 12: our time / Exudyn's at equal tip error", ""]
    lines += [
        "Both times interpolated (log-log) along the work-precision fronts of our curve and of "
        "Exudyn's generalized-alpha; * = an upper bound (see below; for our curves also where "
        "every run of the curve is more accurate than the error, as RK4 at its largest stable "
        "step: its cheapest run's time). Exudyn's time is never taken beyond its measured runs, "
        "and only its generalized-alpha is measured (not its explicit integrators). 'our best "
        "curve': the fastest of our curves at that error; 'defaults': generalized-alpha with "
        "error control and auto Newton, the defaults' scheme.",
        "",
        *targets(points, keys),
    ]
    if scaling:
        lines += ["", "## Cost per element and step", "", *scaling_table(scaling), ""]
        lines.append(
            "benchmarks.cases.chain(N): the paper's element N times, engineering + reissner on "
            "both sides (above 10,000 elements two beams welded end to start), generalized-alpha "
            "rho_inf 0.9 at a fixed h = 1 ms (Exudyn with its "
            "modified Newton and the benchmark's tolerances), falling from rest; (wall(k steps) - "
            "wall(2 steps)) / (k - 2), medians of the repeats (benchmarks/precision/scaling.py)."
        )
    lines += ["", "## Results", "", *table(points)]
    for scene in scenes:
        lines += ["", f"### {scene.title}: our time / Exudyn's at equal error", ""]
        lines += ratios(points, scene.key)
        lines += ["", f"plot: {plot(points, scene, refs[scene.key], RESULTS_DIR, suffix)}"]
    lines += ["", f"Total benchmark time: {time.perf_counter() - started:.0f} s."]
    report = "\n".join(lines) + "\n"
    (RESULTS_DIR / f"work_precision{suffix}.md").write_text(report)
    raw = {
        "command": command,
        "checks": checks.data,
        "scaling": [
            {"elements": r["elements"], **{k: vars(v) for k, v in r.items() if k != "elements"}}
            for r in scaling
        ],
        "points": [
            {
                "scene": p.scene,
                "code": p.code,
                "integrator": p.integrator,
                "setting": p.setting,
                "elements": p.elements,
                "backend": p.backend,
                "engine": p.first.engine,
                "steps": p.first.steps,
                "nominal_steps": p.first.nominal_steps,
                "rejected": p.first.rejected,
                "newton": p.first.newton,
                "jacobians": p.first.jacobians,
                "walls": p.walls,
                "calls": p.calls,
                "error": p.error,
                "ok": p.first.ok,
                "message": p.first.message,
            }
            for p in points
        ],
    }
    (RESULTS_DIR / f"work_precision{suffix}.json").write_text(json.dumps(raw, indent=1))
    print("\n" + report)
    print(f"written: {RESULTS_DIR.relative_to(REPO_ROOT)}/work_precision{suffix}.md (.json, .png)")
    return 0
