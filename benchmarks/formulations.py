"""User formulations (docs/formulations.md): the studies too long for the tests.

- the cubic bending law's roll-up (scenes/hardening_rollup.toml) against its circle as the
  elements are refined;
- the time per element of the user formulation's C kernel next to the shipped variants';
- what generating and checking a formulation costs, per file.

Writes benchmarks/results/formulations.md (or --out).

    python benchmarks/formulations.py [--quick] [--out FILE]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

if not __package__:  # run as a file: the repository root instead of benchmarks/ on the path
    sys.path[0] = str(Path(__file__).resolve().parent.parent)

import numpy as np

from ancf_runtime import Probe, kernels, run_static
from ancf_runtime.app.scene import build_system, load_scene
from benchmarks import REPO_ROOT, references
from benchmarks.bench_kernels import make_batch, time_call
from benchmarks.machine import run_banner
from benchmarks.markdown import fmt, pipe_table

ROLLUP = REPO_ROOT / "scenes" / "hardening_rollup.toml"
HARDENING = REPO_ROOT / "scenes" / "materials" / "hardening.py"
REWRITES = REPO_ROOT / "tests" / "formulations"
OUT = REPO_ROOT / "benchmarks" / "results" / "formulations.md"


def rollup_rows(elements: list[int]) -> list[list[str]]:
    """Tip angle and tip position against the coupled circle, and against M = EI k + c k^3."""
    rows = []
    for n in elements:
        scene = load_scene(ROLLUP, [f"beams.beam.elements={n}"])
        beam = scene.model.beams[0]
        probe = Probe("angle", "slope_angle", beam.end_point)
        result = run_static(build_system(scene), scene.options, probes=(*scene.probes, probe))
        ei, ea = beam.youngs_modulus * beam.second_moment, beam.youngs_modulus * beam.area
        p = dict(beam.parameters)
        moment = scene.model.loads[0].value
        kappa, eps = references.cubic_rollup(moment, ei, p["c"], ea, p["k"])
        uncoupled, _ = references.cubic_rollup(moment, ei, p["c"])
        theta = (1 + eps) * kappa * beam.length
        circle = np.array([math.sin(theta), 1 - math.cos(theta)]) / kappa
        angle = result.probes["angle"][-1, 0]
        rows.append(
            [
                str(n),
                fmt(abs(angle - theta) / theta, 2),
                fmt(float(np.linalg.norm(result.probes["tip"][-1] - circle)), 2),
                fmt(abs(angle - uncoupled * beam.length) / theta, 2),
                str(result.stats.newton_iterations),
            ]
        )
    return rows


def kernel_rows(n: int, rounds: int) -> list[list[str]]:
    """Microseconds per element of elastic_force with its Jacobian, C backend: the modules
    timed in turn, `rounds` times, the fastest round of each (other jobs share the machine)."""
    batch = make_batch(n)
    parameters = [np.full(n, 1e8), np.full(n, 5.0)]
    rewrite = REWRITES / "green_lagrange_exact.py"
    modules = {
        "user: hardening.py": (kernels.load_formulation(HARDENING, "full", "c"), parameters),
        "user: green_lagrange_exact.py": (kernels.load_formulation(rewrite, "full", "c"), []),
        "shipped: elastic_gl_exact_full": (kernels.load_variant(backend="c"), []),
        "shipped: elastic_eng_reissner_full": (
            kernels.load_variant("engineering", "reissner", "full", backend="c"),
            [],
        ),
    }
    inputs = (batch.e, batch.length, batch.youngs_modulus, batch.area, batch.second_moment)
    best = dict.fromkeys(modules, float("inf"))
    for _ in range(rounds):
        for name, (module, extra) in modules.items():

            def call(module=module, extra=extra) -> None:
                module.elastic_force(*inputs, *extra, batch.force, batch.jacobian)

            best[name] = min(best[name], time_call(call, 3, 0.02) / n * 1e6)
    return [[name, fmt(seconds, 3)] for name, seconds in best.items()]


def generation_rows(files: list[Path]) -> list[list[str]]:
    """CPU seconds to derive, emit and check each formulation (full quadrature)."""
    from codegen.generate import generate_formulation_files

    rows = []
    for path in files:
        with tempfile.TemporaryDirectory() as out:
            start = time.process_time()
            record = generate_formulation_files(path, "full", out)
            seconds = time.process_time() - start
        worst = max(v for v in record["checks"].values() if v is not None)
        rows.append([path.name, fmt(seconds, 2), fmt(worst, 2)])
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer meshes, one formulation")
    parser.add_argument("--out", type=Path, default=OUT, help=f"the report (default {OUT})")
    args = parser.parse_args(argv)
    elements = [8, 16] if args.quick else [8, 16, 32, 64]
    files = [HARDENING] if args.quick else [HARDENING, *sorted(REWRITES.glob("*.py"))]
    lines = [
        "# User formulations: studies",
        "",
        run_banner(),
        "",
        "## The cubic bending law's roll-up (scenes/hardening_rollup.toml)",
        "",
        "Against the circle of curvature kappa and stretch eps solving EI kappa + c kappa^3 = "
        "M (1 + eps) and EA eps + k eps^3 = M kappa (benchmarks/references.py), and against the "
        "uncoupled closed form kappa = pi / L.",
        "",
        *pipe_table(
            ["elements", "tip angle error", "tip error (m)", "against kappa = pi", "Newton"],
            rollup_rows(elements),
        ),
        "",
        "## elastic_force with its Jacobian, C backend, 1,000 elements (the fastest of 5 rounds)",
        "",
        "A formulation file costs what its formulas cost: the shipped variant written as a file "
        "is the same program. The hardening law's quartic terms bring powers above 4, which the "
        "printers leave to pow().",
        "",
        *pipe_table(["module", "us per element"], kernel_rows(1000, 2 if args.quick else 5)),
        "",
        "## Generating and checking a formulation (full quadrature)",
        "",
        *pipe_table(["file", "CPU s", "largest check value"], generation_rows(files)),
        "",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
