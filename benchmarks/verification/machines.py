"""Section 5: the machines (damping, bodies, motors, sliders, follower and distributed loads)
against closed forms and published results, and the C engine against the Python loop on the
machine scenes."""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import replace

import numpy as np

from ancf_runtime import (
    Beam,
    DynamicOptions,
    Joint,
    Load,
    Model,
    Point,
    Probe,
    System,
    run_dynamic,
    run_modes,
    run_static,
)
from ancf_runtime.core.bodies import Body
from ancf_runtime.core.motors import Motor
from ancf_runtime.solvers.cengine import library

from .. import cases
from .. import machine_references as refs
from .section import Context, Section

# The steel cantilever of scenes/damped_cantilever.toml: L = 1 m, 10 mm square.
L = 1.0
STEEL = {"density": 7850.0, "youngs_modulus": 2.1e11, "area": 1e-4, "second_moment": 8.3333e-10}
EI = STEEL["youngs_modulus"] * STEEL["second_moment"]
BEAM_MASS = STEEL["density"] * STEEL["area"] * L


def _cantilever(elements: int, loads=(), bodies=()) -> tuple[System, Beam]:
    model = Model()
    beam = model.add_beam(Beam("beam", (0.0, 0.0), (L, 0.0), elements, **STEEL))
    model.add_joint(Joint("clamp", beam.start_point))
    for load in loads:
        model.add_load(load)
    for body in bodies:
        model.add_body(body)
    return System(model), beam


def _damping(section: Section) -> None:
    scene, system = cases.scene_system("damped_cantilever")
    tau_a, tau_b = (scene.model.beams[0].damping.axial, scene.model.beams[0].damping.bending)
    modes = run_modes(system, modes=6)
    omega = 2 * np.pi * modes.extra["frequencies_hz"]
    axial = modes.extra["axial_fraction"] > 0.5
    expected = np.where(axial, tau_a, tau_b) * omega / 2
    zeta = modes.extra["damping_ratio"]
    section.table(
        f"Modal damping ratios of scenes/damped_cantilever.toml (tau_a = {tau_a:g} s, "
        f"tau_b = {tau_b:g} s, 8 elements): phi^T C phi / 2 omega against tau omega / 2",
        ["mode", "f (Hz)", "kind", "zeta", "tau omega / 2", "relative difference"],
        [
            [k + 1, f / (2 * np.pi), "axial" if a else "bending", z, e, z / e - 1]
            for k, (f, a, z, e) in enumerate(zip(omega, axial, zeta, expected, strict=True))
        ],
    )
    probes = (Probe("tip", "position", scene.model.beams[0].end_point),)
    runs = {}
    for engine in ("c", "python"):
        options = replace(scene.dynamic, engine=engine)
        result = run_dynamic(system, options, probes)
        runs[engine] = result
    c, python = runs["c"], runs["python"]
    _, peaks = refs.peaks(c.t, c.probes["tip"][:, 1] - c.probes["tip"][0, 1], after=0.5)
    measured = refs.damping_ratio_from_peaks(peaks[:8])
    energy = c.energy
    drift = np.abs(energy["total"] - energy["total"][0]).max()
    section.say(
        f"The scene's free decay (energy-conserving, h = 1 ms, 3 s, C engine: "
        f"`{c.extra['engine']}`): from 8 peaks of the tip after 0.5 s the logarithmic decrement "
        f"gives zeta = {section.value('measured zeta', measured)} against tau_b omega_1 / 2 = "
        f"{section.value('tau omega / 2', tau_b * omega[0] / 2)} "
        f"({section.value('relative', measured / (tau_b * omega[0] / 2) - 1, digits=2)}). "
        f"The dissipated work reaches {section.value('dissipated', energy['dissipated'][-1], 'J')} "
        f"of {section.value('external', energy['external'].max(), 'J')} put in by the pulse, and "
        f"total = T + U - W + W_d stays within {section.value('drift', drift, 'J', 2)} of its start "
        "value (Newton's tolerance: the midpoint rule dissipates exactly the work it sums). The C "
        f"engine and the Python loop differ by at most "
        f"{section.value('C vs Python q', np.abs(c.q - python.q).max(), 'm', 2)} "
        f"(max |q| = {np.abs(python.q).max():.3g} m)."
    )
    mass_alpha = 2.0
    model = Model(mass_damping=mass_alpha)
    beam = model.add_beam(Beam("beam", (0.0, 0.0), (L, 0.0), 8, **STEEL))
    model.add_joint(Joint("clamp", beam.start_point))
    modes = run_modes(System(model), modes=4)
    omega = 2 * np.pi * modes.extra["frequencies_hz"]
    worst = np.abs(modes.extra["damping_ratio"] / (mass_alpha / (2 * omega)) - 1).max()
    section.say(
        f"Mass-proportional damping alpha = {mass_alpha:g} 1/s: the first four modal ratios are "
        f"alpha / 2 omega to {section.value('mass damping worst', worst, digits=2)}."
    )


def _tip_masses(section: Section) -> None:
    rows = []
    for ratio in (0.2, 1.0, 5.0):
        expected = refs.tip_mass_frequency(ratio, EI, BEAM_MASS, L)
        row = [ratio, expected / (2 * np.pi)]
        for elements in (2, 4, 8):
            body = Body("tip", Point("beam", L), ratio * BEAM_MASS)
            system, _ = _cantilever(elements, bodies=(body,))
            omega = 2 * np.pi * run_modes(system, modes=1).extra["frequencies_hz"][0]
            row.append(omega / expected - 1)
        rows.append(row)
    section.table(
        "First frequency of the steel cantilever with a tip point mass M against Blevins' "
        "equation 1 + cos L cosh L + (M/m) L (cos L sinh L - sin L cosh L) = 0 (table 8-8)",
        ["M / m", "Blevins f_1 (Hz)", "2 elements", "4 elements", "8 elements"],
        rows,
    )
    inertia = 0.05 * BEAM_MASS * L**2
    system, _ = _cantilever(8, bodies=(Body("tip", Point("beam", L), BEAM_MASS, inertia),))
    omega = 2 * np.pi * run_modes(system, modes=2).extra["frequencies_hz"]
    errors = [
        omega[k] / (refs.tip_body_root(1.0, 0.05, k + 1) ** 2 * math.sqrt(EI / (BEAM_MASS * L**3)))
        - 1
        for k in range(2)
    ]
    section.say(
        "A rigid tip body (M/m = 1, J/(m L^2) = 0.05, 8 elements): the first two frequencies are "
        f"those of the tip conditions EI w'' = J omega^2 w', EI w''' = -M omega^2 w to "
        f"{section.value('rigid body f1', errors[0], digits=2)} and "
        f"{section.value('rigid body f2', errors[1], digits=2)}."
    )


def _line_loads(section: Section) -> None:
    rows = []
    for load in (1e-3, 2.0, 6.0, 10.0):
        q = load * EI / L**3
        rx, ry = refs.uniform_load_elastica(load)
        row = [load, -load / 8 if load < 0.1 else ry]
        for elements in (4, 16):
            system, beam = _cantilever(
                elements, loads=(Load("distributed", None, (0.0, -q), beam="beam"),)
            )
            result = run_static(
                system,
                load_steps=1 if load < 0.1 else 10,
                probes=(Probe("tip", "position", beam.end_point),),
            )
            x, y = result.probes["tip"][-1] / L
            row.append(math.hypot(x - rx, y - ry) if load >= 0.1 else y / (-load / 8) - 1)
        rows.append(row)
    section.table(
        "Cantilever under a uniform dead load q (static, green-lagrange + exact): at q L^3 / EI = "
        "1e-3 the tip deflection over q L^4 / 8 EI minus 1; above, the distance of the tip from "
        "the inextensible elastica (scipy solve_bvp), in units of L",
        ["q L^3 / EI", "reference y_tip / L", "4 elements", "16 elements"],
        rows,
    )
    rows = []
    for load in (1.0, 3.0, 6.0):
        rx, ry, _ = refs.follower_elastica(load)
        row = [load, rx, ry]
        for elements in (4, 16):
            force = Load("follower", Point("beam", L), (0.0, -load * EI / L**2))
            system, beam = _cantilever(elements, loads=(force,))
            result = run_static(
                system, load_steps=10, probes=(Probe("tip", "position", beam.end_point),)
            )
            x, y = result.probes["tip"][-1] / L
            row += [math.hypot(x - rx, y - ry)]
        row.append(result.stats.newton_iterations / max(result.stats.steps, 1))
        rows.append(row)
    section.table(
        "Cantilever under a tip force that stays normal to the tip (a follower force, F L^2 / EI): "
        "the distance of the tip from the follower elastica in units of L, and Newton iterations "
        "per load step with 16 elements (the follower's own Jacobian keeps Newton quadratic)",
        ["F L^2 / EI", "x_tip / L", "y_tip / L", "4 elements", "16 elements", "iterations / step"],
        rows,
    )


def _mechanisms(section: Section) -> None:
    scene, system = cases.scene_system(
        "flexible_slider_crank",
        "beams.rod.youngs_modulus=2e14",
        "beams.crank.youngs_modulus=2e14",
        "solver.end_time=0.1",
    )
    result = run_dynamic(system, scene.dynamic, scene.probes)
    theta = np.array([scene.model.joints[0].rotation.evaluate(t)[0] for t in result.t])
    error = np.abs(result.probes["slider"][:, 0] - refs.slider_position(theta, 0.152, 0.304)).max()
    scene, system = cases.scene_system("flexible_slider_crank")
    flexible = run_dynamic(system, scene.dynamic, scene.probes)
    deflection = np.abs(flexible.probes["rod_midspan"][:, 1]).max()
    section.say(
        "Slider-crank (scenes/flexible_slider_crank.toml, spin-up to 150 rad/s in 0.15 s): with "
        "crank and rod 1000 x stiffer the slider follows the rigid mechanism's "
        "a cos theta + sqrt(b^2 - a^2 sin^2 theta) to "
        f"{section.value('stiff slider-crank error', error, 'm', 2)} over the first 0.1 s "
        f"(past a dead centre, theta = {theta[-1]:.3g} rad). The steel rod of the scene bends by "
        f"up to {section.value('rod midspan deflection', deflection, 'm', 3)} at its middle "
        f"during 0.3 s (engine: {flexible.extra['engine']}; the driven crank's node turns with "
        "its drive, section 5.2)."
    )
    torque, tip = 0.5, 0.2
    model = Model()
    material = {**STEEL, "youngs_modulus": 2.1e13}
    beam = model.add_beam(Beam("arm", (0.0, 0.0), (L, 0.0), 2, **material))
    model.add_joint(Joint("pin", beam.start_point))
    model.add_body(Body("tip", beam.end_point, tip))
    model.add_motor(Motor("hub", beam.start_point, torque=torque))
    probe = (Probe("angle", "motor_angle", None, motor="hub"),)
    result = run_dynamic(System(model), DynamicOptions(time_step=2e-3, end_time=0.5), probe)
    inertia = BEAM_MASS * L**2 / 3 + tip * L**2
    expected = torque * result.t**2 / (2 * inertia)
    worst = np.abs(result.probes["angle"][:, 0] - expected).max() / expected[-1]
    section.say(
        f"A torque motor of {torque:g} N m on a stiff pinned arm with a {tip:g} kg tip mass turns "
        f"it as a rigid body, theta = tau t^2 / 2 J with J = m L^2 / 3 + M L^2, to "
        f"{section.value('torque motor', worst, digits=2)} of the final angle over 0.5 s."
    )


def _moments(section: Section) -> None:
    """Moment loads in the C engine: the damped roll-up against the circle, and the pendulum
    under three moments against the Python loop."""
    scene, system = cases.rolled_cantilever()
    result = run_dynamic(system, replace(scene.dynamic, engine="c"), scene.probes)
    beam, moment = system.model.beam("beam"), system.model.loads[0].value
    ei = beam.youngs_modulus * beam.second_moment
    radius = ei / moment
    arc = radius * np.array([math.sin(beam.length / radius), 1.0 - math.cos(beam.length / radius)])
    tip_error = np.abs(result.probes["tip"][-1] - arc).max()
    strain_energy = moment**2 * beam.length / (2.0 * ei)
    work_error = np.abs(result.energy["external"] - moment * result.probes["tip_angle"][:, 0])
    dissipated = result.energy["dissipated"][-1] / strain_energy - 1.0
    system, _ = cases.moment_pendulum()
    options = DynamicOptions(integrator="generalized-alpha", time_step=2e-3, end_time=1.0)
    c = run_dynamic(system, replace(options, engine="c"))
    python = run_dynamic(system, replace(options, engine="python"))
    difference = np.abs(c.q - python.q).max() / np.abs(python.q).max()
    section.say(
        "Moment loads run in the C engine as torque motors' moments (the same point_moment "
        "kernel). scenes/cantilever_rollup.toml as a damped dynamic run (M = (pi/2) EI / L at "
        f"t = 0, engineering + reissner, 8 elements, {result.stats.steps} steps in "
        f"{result.extra['engine']}): after 0.4 s the tip is "
        f"{section.value('rolled tip error', tip_error, 'm', 2)} from the quarter circle of "
        "radius EI / M, the work of the moment is M theta_tip to "
        f"{section.value('moment work error', work_error.max() / strain_energy, digits=2)} of "
        "U = M^2 L / 2 EI, and the dissipated work is the other half of the work, U, to "
        f"{section.value('dissipated half', abs(dissipated), digits=2)}. The pendulum under a "
        "constant, a ramped and a harmonic moment (generalized-alpha, 1 s, "
        f"{python.stats.steps} steps): C and Python differ by "
        f"{section.value('moment pendulum C vs Python', difference, digits=2)} of max |q|, with "
        "the same steps and Newton iterations."
    )


def _engines(section: Section) -> None:
    """The C engine against the Python loop on the machine scenes: the largest state
    difference over the whole run, and the wall time of its first WINDOW seconds (median of
    3 runs each, side by side)."""
    window = 0.3
    rows = []
    for name in ("damped_cantilever", "two_link_arm", "flexible_slider_crank"):
        scene, system = cases.scene_system(name)
        reason = library.plan(system, scene.dynamic)[1]
        times, results = {}, {}
        engines = ("c", "python") if not reason else ("python",)
        for engine in engines:
            options = replace(scene.dynamic, engine=engine)
            results[engine] = run_dynamic(system, options, scene.probes)
            short = replace(options, end_time=min(window, options.end_time))
            walls = []
            for _ in range(3):
                start = time.perf_counter()
                run_dynamic(system, short, scene.probes)
                walls.append(time.perf_counter() - start)
            times[engine] = statistics.median(walls)
        python = results["python"]
        if reason:
            rows.append([name, python.stats.steps, "-", times["python"], "-", reason])
            continue
        c = results["c"]
        difference = np.abs(c.q - python.q).max() / np.abs(python.q).max()
        rows.append(
            [
                name,
                python.stats.steps,
                difference,
                times["python"],
                times["c"],
                f"{times['python'] / times['c']:.1f} x",
            ]
        )
    section.table(
        "The machine scenes in both engines: max |q_C - q_Python| / max |q| over the whole run, "
        f"and the wall time of its first {window:g} s (median of 3 runs each, side by side)",
        ["scene", "steps", "C vs Python", "Python (s)", "C (s)", "speed-up or why Python"],
        rows,
    )


def section_machines(ctx: Context) -> Section:
    section = Section("machines", "5.1 Damping, bodies, motors, sliders and line loads", ctx)
    section.say(
        "Each machine against a closed form or a published result (tests/test_damping.py, "
        "test_bodies.py, test_line_loads.py, test_sliders.py, test_motors.py, "
        "test_cengine_machines.py and test_cengine_moments.py assert the same numbers with "
        "tolerances)."
    )
    _damping(section)
    _tip_masses(section)
    _line_loads(section)
    _mechanisms(section)
    _moments(section)
    _engines(section)
    return section
