"""Sections 6.1-6.3: stability and buckling, path following through limit points, curved beams,
against closed forms and published values (benchmarks.structures)."""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from ancf_runtime import (
    Arc,
    Beam,
    DynamicOptions,
    Joint,
    Load,
    Model,
    Probe,
    System,
    run_dynamic,
    run_static,
)
from ancf_runtime.app.pipeline import run_scene
from ancf_runtime.core.probes import evaluate_probe
from ancf_runtime.solvers.analyses import run_buckling, run_modes
from ancf_runtime.solvers.continuation import solve_arc_length
from ancf_runtime.solvers.modal import solve_modes
from ancf_runtime.solvers.static import solve_static

from ..cases import SCENES
from ..plotting import pyplot
from ..structures import (
    DADEPPO_SCHMIDT_LIMIT,
    EULER_RATIOS,
    RING,
    RING_RADIUS,
    STIFF,
    TRUSS,
    TRUSS_BAR,
    TRUSS_RISE,
    column,
    first_limit,
    post_buckled_column,
    ring_omega_squared,
    truss,
    truss_force,
    truss_limit,
    welded_ring,
)
from .section import Context, Section

CLAMPED_ROOT = 1.8751040687119611  # beta_1 L of the cantilever
#: scenes/cantilever_modes.toml held by a 6 N tip force and released (a pluck)
PLUCK = [
    'analysis="dynamic"',
    'loads=[{type = "force", at = "beam.end", value = [0.0, -6.0]}]',
    "initial.static=true",
    'solver.integrator="energy-conserving"',
    "solver.time_step=5e-4",
    "solver.end_time=0.25",
]


def _tip(system: System, beam: Beam, q: np.ndarray) -> np.ndarray:
    return evaluate_probe(system, Probe("tip", "position", beam.end_point), np.atleast_2d(q), None)


def _slender_cantilever(elements: int, axial_ratio: float) -> System:
    area = 1e-4
    model = Model()
    beam = model.add_beam(
        Beam("b", (0, 0), (1, 0), elements, 1000.0, 1e9, area, area / axial_ratio)
    )
    model.add_joint(Joint("clamp", beam.start_point))
    return System(model)


def section_stability(ctx: Context) -> Section:
    sec = Section("stability", "6.1 Stability, linear buckling and modes about a loaded state", ctx)
    counts = ctx.pick((8, 16, 32), (8, 16))
    rows = []
    for support in ("fixed-free", "pinned-pinned"):
        for elements in counts:
            system, _ = column(elements, 1.0, material=STIFF, support=support)
            factors = run_buckling(system, modes=3).extra["buckling_factors"]
            rows.append([support, elements, *(factors / EULER_RATIOS[support] - 1)])
    sec.table(
        'analysis = "buckling" about the reference: critical load factors of a compression of '
        "one Euler load, relative error against Euler's (2k-1)^2 (fixed-free) and k^2 "
        "(pinned-pinned, the end on a roller made of a long stiff link); L/h = 1000",
        ["support", "elements", "mode 1", "mode 2", "mode 3"],
        rows,
    )
    sec.say(
        "The higher modes converge at fourth order; the first stops at 4 P/EA (8.2e-7), the "
        "pre-buckling shortening of the extensible column."
    )

    rows = []
    omega = CLAMPED_ROOT**2 * math.sqrt(1e9 * 1e-4 / 1e8 / (1000.0 * 1e-4))
    for elements in ctx.pick((16, 32, 64), (16, 32)):
        system = _slender_cantilever(elements, 1e8)
        _, storage = system.residual(system.initial_state()[0], 0.0, jacobian=True)
        k = system.layout.to_sparse(storage).toarray()
        dense = scipy.linalg.eigh((k + k.T) / 2, system.mass.toarray(), eigvals_only=True)
        first = math.sqrt(max(dense[0], 0.0))
        shifted = solve_modes(system, modes=1).angular_frequencies[0]
        rows.append([elements, abs(first / omega - 1), abs(shifted / omega - 1)])
    sec.table(
        "First cantilever frequency at EA L^2/EI = 1e8: relative error of scipy.linalg.eigh(K, M) "
        "(absolute error eps omega_max^2) and of the runtime's shift-invert",
        ["elements", "eigh(K, M)", "shift-invert"],
        rows,
    )

    system, _ = column(16, 1.15)
    straight = solve_static(system)
    lost = straight.extra().get("stability_lost_at", math.nan)
    bent_system, bent_beam = column(16, 1.15, 1e-4)
    bent = solve_static(bent_system)
    sway = abs(_tip(bent_system, bent_beam, bent.final)[0, 1])
    first_mode = solve_modes(bent_system, modes=1, qbar=bent.qbar[-1]).omega_squared[0]
    counts = []
    for ratio in (0.5, 5.0, 12.0, 30.0):
        s, _ = column(16, ratio)
        counts.append(solve_static(s, follow_unstable=True, load_steps=1).negative_eigenvalues[-1])
    sec.say(
        "The fixed-free column (L/h = 100, 16 elements) at 1.15 P_cr: without an imperfection load "
        f"stepping stays straight and fails, naming the loss of stability at load factor "
        f"{sec.value('stability lost at', lost)} (1/1.15 = 0.8696); with a side force of 1e-4 P "
        f"every step stays stable (a step across which the count changes is halved), the tip "
        f"sways {sec.value('sway / L', sway)} (the elastica: "
        f"{sec.value('elastica sway / L', post_buckled_column(1.15)[0])}) and omega_1^2 = "
        f"{sec.value('omega_1^2 about the bent state', first_mode, 'rad^2/s^2')} > 0. The straight "
        f"column at 0.5, 5, 12 and 30 P_cr has {', '.join(str(c) for c in counts)} negative "
        "eigenvalues: one per Euler load (1, 9, 25) P_cr below the load."
    )

    taut, _ = column(16, -10 / math.pi**2, material=STIFF, support="pinned-pinned")
    result = run_modes(taut, modes=4, about="static")
    bending = result.extra["omega_squared"][result.extra["axial_fraction"] < 0.5][:3]
    n = np.arange(1, 4)
    ei, mass = STIFF.bending_stiffness, STIFF.mass_per_length
    exact = ((n * np.pi) ** 4 * ei + (n * np.pi) ** 2 * 10 * ei) / mass
    sec.table(
        'about = "static": the pinned-pinned beam pulled by T = 10 EI/L^2, against '
        "omega_n^2 = (n pi)^4 EI/(rho A) + (n pi)^2 T/(rho A), 16 elements",
        ["n", "omega_n^2 (rad^2/s^2)", "closed form", "relative error"],
        [[k, w, e, w / e - 1] for k, w, e in zip(n, bending, exact, strict=True)],
    )
    return sec


def section_paths(ctx: Context) -> Section:
    sec = Section(
        "paths", "6.2 Path following: a snap-through, the post-buckled column, the deep arch", ctx
    )
    solution = solve_arc_length(truss(1.5), max_load_step=0.1)
    limit = truss_limit(TRUSS.axial_stiffness, TRUSS_RISE, TRUSS_BAR)
    w = TRUSS_RISE - solution.q[:, 9]
    path = truss_force(w, TRUSS.axial_stiffness, TRUSS_RISE, TRUSS_BAR)
    deviation = float(np.abs(solution.load_factor * 1.5 * limit - path).max() / limit)
    falling = (w > TRUSS_RISE * (1 - 1 / math.sqrt(3))) & (w < TRUSS_RISE * (1 + 1 / math.sqrt(3)))
    sec.say(
        "The two-bar truss (half span 1 m, rise 0.1 m, Green-Lagrange bars, exact for the element) "
        "under 1.5 P_max, by arc-length: every one of the "
        f"{sec.value('truss samples', len(w))} converged states lies on the closed form "
        f"P(w) = EA (2 h w - w^2)(h - w)/l0^3 within {sec.value('max |P - P(w)| / P_max', deviation)}; "
        "the path rises to the limit point, falls through P < 0 and rises on the inverted branch "
        "to the full load, and the states with one negative eigenvalue are exactly those with "
        f"dP/dw < 0 ({sec.value('counts match', bool(np.array_equal(solution.negative_eigenvalues, falling.astype(int))))})."
    )

    rows = []
    for ratio in ctx.pick((1.15, 1.5, 2.0, 3.0), (1.15, 2.0)):
        system, beam = column(16, ratio, 1e-4)
        followed = solve_arc_length(system)
        tip = _tip(system, beam, followed.final)[0]
        sway, height = post_buckled_column(ratio)
        rows.append(
            [ratio, abs(tip[1]), sway, abs(tip[1]) / sway - 1, tip[0], height, followed.stats.steps]
        )
    sec.table(
        "The post-buckled fixed-free column by arc-length (16 elements, side force 1e-4 P) against "
        "the elastica (Timoshenko & Gere): tip sway and height over L",
        ["P / P_cr", "sway", "elastica", "rel. error", "height", "elastica", "steps"],
        rows,
    )

    rows, paths = [], {}
    for elements in ctx.pick((24, 32, 40, 64), (24, 40)):
        result = run_scene(
            SCENES / "deep_arch.toml",
            [f"beams.arch.elements={elements}", "solver.max_load_step=0.01"],
        )
        limit = 10 * first_limit(result.time, result.extra["path_length"])
        rows.append(
            [elements, limit, limit / DADEPPO_SCHMIDT_LIMIT - 1, len(result.time) - 1, result.ok]
        )
        paths[elements] = result
    sec.table(
        "The deep arch (scenes/deep_arch.toml: R = 100 m, 215 degrees, clamped-hinged, EA R^2/EI "
        "= 3e4) by arc-length: the first limit load P R^2/EI (parabola through the samples "
        "around the peak) against DaDeppo & Schmidt's 8.97",
        ["elements", "P R^2/EI", "rel. to 8.97", "steps", "reached the full load"],
        rows,
    )
    sec.say(
        "Coarse meshes are too stiff (membrane locking of the curved cubic element); from 40 "
        "elements on the limit is within 0.1 % of the published value. After it the path goes "
        "down an unstable branch (one negative eigenvalue), snaps back and rises on the far branch, "
        "where the arch hangs below its supports, to the full load P R^2/EI = 10."
    )
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for elements, result in paths.items():
        crown = result.probes["crown"]
        unstable = result.extra["negative_eigenvalues"] > 0
        down = crown[0, 1] - crown[:, 1]
        ax.plot(down / 100.0, 10 * result.time, "-", label=f"{elements} elements")
        ax.plot(down[unstable] / 100.0, 10 * result.time[unstable], "r.", ms=2)
    ax.axhline(DADEPPO_SCHMIDT_LIMIT, color="k", ls=":", label="DaDeppo & Schmidt 8.97")
    ax.set(
        xlabel="crown deflection / R",
        ylabel="P R^2 / EI",
        title="Deep arch: load against crown deflection",
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    sec.figure(fig, "structures_deep_arch", "The deep arch's path; red: unstable states")
    return sec


def _curved_engines() -> str:
    """The C engine against the Python loop on a swinging curved beam (the reference of the
    curved elements is the engine's extra per-element input)."""
    model = Model(gravity=(0.0, -9.81))
    beam = model.add_beam(Beam("hook", (1, 0), (0, 1), 8, **RING.params(), arc=Arc(radius=1.0)))
    model.add_joint(Joint("pin", beam.start_point))
    system = System(model)
    if system.backend != "c":
        return "The C engine did not run here (no C compiler): its curved-beam check is skipped."
    probes = (Probe("tip", "position", beam.end_point),)
    runs = {}
    for engine in ("c", "python"):
        options = DynamicOptions(
            integrator="energy-conserving", time_step=1e-3, end_time=0.5, engine=engine
        )
        runs[engine] = run_dynamic(system, options, probes)
    c, python = runs["c"], runs["python"]
    gap = float(np.abs(c.probes["tip"] - python.probes["tip"]).max())
    total = c.energy["total"]
    drift = float(np.abs(total - total[0]).max() / c.energy["kinetic"].max())
    return (
        "The C engine runs curved beams (the elements' reference is its extra per-element "
        "input): a pinned quarter-circle hook (R = 1 m, 8 elements) swinging under gravity for "
        f"0.5 s, energy-conserving, takes {c.stats.steps} steps in C and {python.stats.steps} in "
        f"the Python loop, the tips {gap:.3g} m apart at most, the total energy within "
        f"{drift:.3g} of the largest kinetic energy."
    )


def section_curved(ctx: Context) -> Section:
    sec = Section("curved", "6.3 Curved beams: a welded ring and a quarter circle", ctx)
    rows = []
    for elements in ctx.pick((8, 16, 32), (8, 16)):
        system, _, _ = welded_ring(elements)
        force, _ = system.residual(system.initial_state()[0], 0.0)
        modes = solve_modes(system, modes=7)
        exact = ring_omega_squared(
            np.array([2, 3]), RING.bending_stiffness, RING.mass_per_length, RING_RADIUS
        )
        rows.append(
            [
                2 * elements,
                float(np.abs(force).max()),
                float(np.abs(modes.omega_squared[:3]).max() / modes.round_off * 1e-13),
                *(modes.omega_squared[[3, 5]] / exact - 1),
            ]
        )
    sec.table(
        "A free ring of two half circles welded at both ends (R = 1 m, EA R^2/EI = 1e4): the "
        "elastic force in the reference (N; EA = 1e5 N), the rigid-body omega^2 over the "
        "stiffness scale, and the flexural pairs n = 2, 3 against the inextensible ring's "
        "EI n^2 (n^2-1)^2 / (rho A R^4 (n^2+1))",
        ["elements", "max abs(f) at rest", "rigid omega^2 / scale", "n = 2", "n = 3"],
        rows,
    )
    rows = []
    ei = RING.bending_stiffness
    for elements in ctx.pick((4, 8, 16), (4, 8)):
        model = Model()
        beam = model.add_beam(
            Beam("arc", (1, 0), (0, 1), elements, **RING.params(), arc=Arc(radius=1.0))
        )
        model.add_joint(Joint("clamp", beam.start_point))
        force = 1e-6 * ei
        model.add_load(Load("force", beam.end_point, (force, 0.0)))
        system = System(model)
        result = run_static(system)
        tip = _tip(system, beam, result.q[-1])[0]
        scale = force / ei
        rows.append(
            [elements, tip[0] / scale / (3 * math.pi / 4 - 2) - 1, (tip[1] - 1) / scale / 0.5 - 1]
        )
    sec.table(
        "A quarter-circle cantilever (R = 1 m, clamped at (R, 0)) under a small tip force F_x: "
        "tip displacement against Castigliano's F R^3/EI (3 pi/4 - 2, 1/2), relative errors",
        ["elements", "dx", "dy"],
        rows,
    )
    sec.say(
        "From 8 elements on the tip is within 5e-4 of the closed forms, whose inextensible arc "
        "leaves out a stretch of the order of EI/(EA R^2) = 1e-4."
    )
    sec.say(_curved_engines())
    result = run_scene(SCENES / "cantilever_modes.toml", PLUCK)
    tip = result.probes["tip"][:, 1]
    crossings = result.time[1:][np.diff(np.sign(tip)) != 0]
    measured = 1 / (2 * np.mean(np.diff(crossings)))
    expected = CLAMPED_ROOT**2 * math.sqrt(2000.0 / 7.85) / (2 * math.pi)
    sec.say(
        "[initial] static = true: the cantilever of scenes/cantilever_modes.toml held by a tip "
        "force and released vibrates at "
        f"{sec.value('plucked frequency', measured, 'Hz')} (Euler-Bernoulli f_1 = "
        f"{sec.value('f_1', expected, 'Hz')})."
    )
    return sec
