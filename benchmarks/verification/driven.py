"""Section 5.2: driven clamps as rotated nodes (ancf_runtime/core/frames.py), in the Python loop
and the C engine: the iteration matrices against finite differences, a constant angle against
the plain clamp, a spinning beam against its centripetal force and root stretch, and the
flexible slider-crank in both engines (tests/test_driven_clamps.py asserts the same numbers)."""

from __future__ import annotations

import statistics
import time
from dataclasses import replace

import numpy as np

from ancf_runtime import Beam, DynamicOptions, Joint, Model, Probe, Rotation, System, run_dynamic
from ancf_runtime.core.damping import Damping
from ancf_runtime.core.profiles import Constant
from ancf_runtime.core.results import SolverStats
from ancf_runtime.solvers.dynamics.machines import ancf_problem

from .. import cases
from ..cases import PAPER
from .section import Context, Section


def _driven(rotation, stretch: bool = True, gravity=(0.0, 0.0), elements: int = 4) -> System:
    system, beam = cases.clamped_beam(PAPER, 1.0, elements, gravity=gravity)
    model = system.model
    if rotation is not None:
        model.joints[0] = Joint("clamp", beam.start_point, rotation=rotation, stretch=stretch)
    return System(model)


def _matrix_error(system: System) -> tuple[float, float]:
    """Largest relative differences of the generalized-alpha matrix (c_a, c_v, c_q) = (1, 1, 1)
    and of the energy-conserving step's matrix from central differences, at a spin-up state."""
    problem, stats = ancf_problem(system), SolverStats()
    rng = np.random.default_rng(1)
    n = system.n
    q = system.initial_state()[0] + 1e-2 * rng.standard_normal(n)
    v, a = rng.standard_normal(n), rng.standard_normal(n)
    t = 0.5
    _, storage = problem.residual(q, v, a, t, (1.0, 1.0, 1.0), stats)
    matrix = problem.layout.to_sparse(storage).toarray()
    numeric = np.zeros_like(matrix)
    r = problem.residual
    for k in range(n):
        step = np.eye(n)[k]
        # q by 1e-6; v and a by 1, in which r is linear (the elastic forces would drown a small step)
        numeric[:, k] += (
            r(q + 1e-6 * step, v, a, t, None, stats)[0]
            - r(q - 1e-6 * step, v, a, t, None, stats)[0]
        ) / 2e-6
        numeric[:, k] += (
            r(q, v + step, a, t, None, stats)[0] - r(q, v - step, a, t, None, stats)[0]
        ) / 2
        numeric[:, k] += (
            r(q, v, a + step, t, None, stats)[0] - r(q, v, a - step, t, None, stats)[0]
        ) / 2
    ga = float(np.abs(matrix - numeric).max() / np.abs(numeric).max())
    q1 = q + 1e-3 * rng.standard_normal(n)
    h = 1e-2
    problem.start_energy(q, 0.4)
    _, storage = problem.energy_residual(q, v, q1, 0.4, h, True, stats)
    matrix = problem.layout.to_sparse(storage).toarray()
    for k in range(n):
        step = 1e-7 * np.eye(n)[k]
        plus = problem.energy_residual(q, v, q1 + step, 0.4, h, False, stats)[0]
        minus = problem.energy_residual(q, v, q1 - step, 0.4, h, False, stats)[0]
        numeric[:, k] = (plus - minus) / 2e-7
    ec = float(np.abs(matrix - numeric).max() / np.abs(numeric).max())
    return ga, ec


def _jacobians(section: Section) -> None:
    rows = []
    for stretch in (True, False):
        ga, ec = _matrix_error(_driven(Rotation("spin-up", 3.0, 1.0), stretch))
        rows.append(["stretch" if stretch else "rigid (stretch = false)", ga, ec])
    section.table(
        "Iteration matrices with a turning node (spin-up, t = 0.5 s: theta' and theta'' nonzero) "
        "against central differences: max |error| / max |entry|",
        ["form", "generalized-alpha (c_a = c_v = c_q = 1)", "energy-conserving step"],
        rows,
    )


def _constant_angle(section: Section) -> None:
    options = {"time_step": 1e-3, "end_time": 0.2, "adaptive": False, "engine": "python"}
    rows = []
    for integrator in ("generalized-alpha", "energy-conserving"):
        run = {}
        for label, rotation, stretch in (
            ("plain", None, True),
            ("0", Constant(0.0), True),
            ("2pi", Constant(2 * np.pi), True),
            ("rigid", Constant(0.0), False),
        ):
            system = _driven(rotation, stretch, gravity=(0.0, -9.81))
            opts = DynamicOptions(integrator=integrator, **options)
            run[label] = run_dynamic(
                system, opts, (Probe("tip", "position", system.model.beams[0].end_point),)
            )
        plain = run["plain"].q
        rows.append(
            [
                integrator,
                np.abs(run["0"].q - plain).max(),
                np.abs(run["2pi"].q - plain).max(),
                np.abs(run["rigid"].probes["tip"] - run["plain"].probes["tip"]).max(),
                np.abs(np.hypot(plain[:, 2], plain[:, 3]) - 1).max(),
            ]
        )
    section.table(
        "A constant angle against the plain clamp (the paper's beam, 4 elements, swinging under "
        "gravity from horizontal, 0.2 s): max |q - q_plain| (m) with theta = 0 and 2 pi, the tip "
        "of the rigid form against the plain clamp's (m), and the plain clamp's root strain",
        ["integrator", "theta = 0", "theta = 2 pi", "rigid form: tip", "plain: | |r'| - 1 |"],
        rows,
    )


def _spinning(section: Section) -> None:
    omega, rho_a, ea = 10.0, 1.0, 1e4
    centripetal = rho_a * omega**2 / 2
    rows = []
    for stretch in (True, False):
        beam = Beam(
            "beam", (0.0, 0.0), (1.0, 0.0), 4, density=1000.0, youngs_modulus=1e7, area=1e-3,
            second_moment=1e-7, damping=Damping(axial=0.01),
        )  # fmt: skip
        joint = Joint(
            "clamp", beam.start_point, rotation=Rotation("constant", omega), stretch=stretch
        )
        model = Model(beams=[beam], joints=[joint], initial_angular_velocity=omega)
        options = DynamicOptions(time_step=1e-3, end_time=1.0, spectral_radius=0.5, adaptive=False)
        result = run_dynamic(
            System(model), options, (Probe("N", "normal_force", beam.start_point),)
        )
        late = result.t > 0.8
        theta = omega * result.t[late]
        outward = np.c_[np.cos(theta), np.sin(theta)]
        pull = -np.einsum("si,si->s", result.reactions["joint0"][late, :2], outward)
        root = np.hypot(result.q[late, 2], result.q[late, 3]) - 1.0
        normal = float(result.probes["N"][late, 0].mean()) / centripetal - 1
        rows.append(
            [
                "stretch" if stretch else "rigid (stretch = false)",
                float(pull.mean()) / centripetal - 1,
                normal if stretch else "- (its root strain is 0)",
                float(np.abs(root).max()) if not stretch else float(root.mean()),
                float(root.mean()) / (centripetal / ea) - 1 if stretch else "-",
            ]
        )
    section.say(
        "A beam spun at omega = 10 rad/s by a driven clamp (theta = omega t), started in the rigid "
        "rotation: L = 1 m, rho A = 1 kg/m, EA = 1e4 N, EI = 1 N m^2, axial Kelvin-Voigt damping "
        "tau = 0.01 s to let the axial vibration of the unstretched start die out, "
        "generalized-alpha (rho_inf 0.5, h = 1 ms), 1 s. The root carries the centripetal force "
        f"rho A omega^2 L^2 / 2 = {centripetal:g} N and, stretching, settles at 1 + N / EA = "
        f"{1 + centripetal / ea:g}; means over the last 0.2 s."
    )
    section.table(
        "Spinning beam: the ground's pull on the root and the root's normal force against "
        "rho A omega^2 L^2 / 2 (relative), the root stretch |r'| - 1 (the rigid form: its largest "
        "abs), and against N / EA",
        ["form", "pull / (rho A w^2 L^2/2) - 1", "N(0) / (...) - 1", "|r'(0)| - 1", "vs N/EA"],
        rows,
    )


def _engines(section: Section) -> None:
    rows = []
    for stretch in (True, False):
        system = _driven(Rotation("spin-up", 3.0, 0.5), stretch, gravity=(0.0, -9.81))
        for integrator, h, end in (
            ("generalized-alpha", 1e-3, 0.5),
            ("energy-conserving", 1e-3, 0.5),
            ("rk4", 1e-5, 0.02),
        ):
            options = {"integrator": integrator, "time_step": h, "end_time": end, "adaptive": False}
            c = run_dynamic(system, DynamicOptions(engine="c", **options))
            python = run_dynamic(system, DynamicOptions(engine="python", **options))
            rows.append(
                [
                    "stretch" if stretch else "rigid",
                    integrator,
                    c.extra["engine"],
                    np.abs(c.q - python.q).max() / np.abs(python.q).max(),
                    f"{c.stats.newton_iterations} / {python.stats.newton_iterations}",
                ]
            )
    section.table(
        "The C engine against the Python loop with a driven clamp (the paper's beam, 4 elements, "
        "spin-up to 3 rad/s in 0.5 s under gravity): max |q_C - q_Python| / max |q| and the "
        "Newton iterations of both",
        ["form", "integrator", "engine", "C vs Python", "Newton C / Python"],
        rows,
    )
    scene, system = cases.scene_system("flexible_slider_crank")
    walls, stepper, results = {}, {}, {}
    for engine in ("c", "python"):
        options = replace(scene.dynamic, engine=engine)
        times, inner = [], []
        for _ in range(3):
            start = time.perf_counter()
            results[engine] = run_dynamic(system, options, scene.probes)
            times.append(time.perf_counter() - start)
            inner.append(results[engine].stats.wall_time)
        walls[engine], stepper[engine] = statistics.median(times), statistics.median(inner)
    difference = np.abs(results["c"].q - results["python"].q).max()
    section.say(
        "The flexible slider-crank (scenes/flexible_slider_crank.toml, 0.3 s, 1500 steps) now runs "
        f"in the C engine ({results['c'].extra['engine']}); it equals the Python loop to "
        f"{section.value('slider-crank C vs Python', difference, 'm', 2)} (max |q| = 1 m). "
        "Wall time of run_dynamic, medians of 3 runs side by side: "
        f"{section.value('slider-crank C wall', walls['c'], 's', 3)} in C against "
        f"{section.value('slider-crank Python wall', walls['python'], 's', 3)} in the Python loop; "
        f"the integration alone {section.value('slider-crank C stepper', stepper['c'], 's', 2)} "
        f"against {section.value('slider-crank Python stepper', stepper['python'], 's', 3)} "
        f"({stepper['python'] / stepper['c']:.0f} x). The rest of either run is the result: "
        "reactions, fields and probes from the stored samples, the same for both."
    )


def section_driven(ctx: Context) -> Section:
    section = Section("driven", "5.2 Driven clamps: rotated nodes in both engines", ctx)
    section.say(
        "A driven clamp's node keeps its slope in the rotating frame of the drive, r' = "
        "R(theta(t)) w, q = T(t) qt (ancf_runtime/core/frames.py): the clamp is a constant row in "
        "qt, n0 . w = 0 (the root stretches, the default) or w = t0 (`stretch = false`, the whole "
        "slope prescribed), and the mass, forces and Jacobians project with T(t)."
    )
    _jacobians(section)
    _constant_angle(section)
    _spinning(section)
    _engines(section)
    return section
