"""Sections 3.4 and 3.6, rotating beams: Kane's spin-up beam and a whirling pendulum."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ancf_runtime import Probe

from ..cases import (
    GRAVITY,
    KANE,
    KANE_LENGTH,
    KANE_RAMP,
    PAPER,
    PAPER_LENGTH,
    paper_pendulum,
    spin_up_beam,
)
from ..markdown import fmt
from ..plotting import pyplot, time_axes
from ..references import (
    bending_frequency,
    chord_strain,
    euler_bernoulli_roots,
    rotating_bar_stretch,
    rotating_bar_tension,
)
from .runs import (
    EC,
    GA,
    RUN_HEADERS,
    Scheme,
    bending_frequencies,
    run_row,
    simulate,
    tip_angle,
    tip_probes,
)
from .section import Context, Section


def section_spin_up(ctx: Context) -> Section:
    sec = Section("spin", "3.4 The spin-up beam of Kane, Ryan & Banerjee (1987)", ctx)
    omega1 = bending_frequency(
        euler_bernoulli_roots("clamp", 1)[0],
        KANE.bending_stiffness,
        KANE.mass_per_length,
        KANE_LENGTH,
    )
    sec.say(
        "L = 10 m, rho A = 1.2 kg/m, EI = 14000 N m^2, EA = 2.8e7 N (E = 70 GPa, A = 4e-4 m^2, I = 2e-7 m^4, density "
        "3000 kg/m^3), no gravity. The clamp follows theta(t) of Rotation('spin-up', w, T = 15 s). 10 elements, "
        "green-lagrange + exact (full quadrature). The first bending frequency of the clamped beam is "
        f"{sec.value('Kane omega_1 (Euler-Bernoulli)', omega1, 'rad/s')} (FE with 10 elements: "
        f"{sec.value('Kane omega_1 (FE)', bending_frequencies(spin_up_beam(1.0)[0], 1, rigid_below=0.05)[0], 'rad/s')}). "
        "The deflection [u1, u2] of the tip is taken in the frame of the clamp. A rigid rotating bar stretches by "
        "u1 = rho A w^2 L^3 / (3 EA)."
    )
    speeds = ctx.pick((2.0, 4.0, 10.0), (4.0,))
    end = ctx.pick(20.0, 17.5)
    steps = ctx.pick((2e-3, 5e-4), (2e-3,))
    rows, curves, excess = [], {}, {}
    for w in speeds:
        for h in steps:
            scheme = Scheme("generalized-alpha", h, 0.8)
            system, beam = spin_up_beam(w)
            result = simulate(
                system,
                scheme,
                end,
                (Probe("deflection", "deflection", beam.end_point),),
                sample=1e-2,
            )
            u1, u2 = result.probes["deflection"][:, 0], result.probes["deflection"][:, 1]
            after = result.t > KANE_RAMP + 1.0
            bar = rotating_bar_stretch(KANE.mass_per_length, w, KANE_LENGTH, KANE.axial_stiffness)
            excess[(w, h)] = np.mean(u1[after]) / bar - 1
            chord = KANE_LENGTH * chord_strain(scheme.alpha_f, w, scheme.time_step) / bar
            rows.append(
                [
                    w,
                    w / omega1,
                    scheme.label(),
                    np.min(u2),
                    np.max(np.abs(u2[after])),
                    np.mean(u1[after]),
                    bar,
                    excess[(w, h)],
                    chord,
                    *run_row(result),
                ]
            )
            curves[(w, h)] = result
    sec.table(
        f"Spin-up, {fmt(end)} s (green-lagrange + exact, full quadrature, 10 elements)",
        [
            "w (rad/s)",
            "w / omega_1",
            "integrator",
            "min u2 (m)",
            f"max abs(u2), t > {KANE_RAMP + 1:g} s (m)",
            f"mean u1, t > {KANE_RAMP + 1:g} s (m)",
            "rigid bar u1 (m)",
            "u1 / bar - 1",
            "chord error / bar",
            *RUN_HEADERS,
        ],
        rows,
    )
    fig, ax = pyplot().subplots(figsize=(6.5, 4.0))
    for w in speeds:
        r = curves[(w, steps[-1])]
        ax.plot(r.t, r.probes["deflection"][:, 1], label=f"w = {w:g} rad/s")
    time_axes(ax, "Spin-up: tip deflection in the rotating frame", "u2 (m)")
    sec.figure(
        fig,
        "spin_up_deflection",
        f"Spin-up tip deflection u2 (generalized-alpha rho_inf 0.8, h = {fmt(steps[-1])} s, 10 elements)",
    )
    system, _ = spin_up_beam(speeds[-1])
    failed = simulate(system, replace(EC, time_step=2e-3, max_step_cuts=4), 1.0, ())
    bounded = all(r[9] for r in rows)
    text = (
        f"{'Every run completes: ANCF stays bounded' if bounded else 'NOT every run completes'} below and above omega_1. The tip lags by at most "
        f"{sec.value('spin-up: largest lag', max(abs(r[3]) for r in rows), 'm')} during the spin-up and vibrates by at most "
        f"{sec.value('spin-up: largest vibration after the ramp', max(r[4] for r in rows), 'm')} once the hub turns steadily. "
        + (
            "There is no divergence of the kind linear floating-frame models show above omega_1. "
            if bounded
            else ""
        )
        + "The stretch u1 "
        f"matches the rigid bar's to {sec.value('spin-up: worst abs(u1/bar - 1), finest step', max(abs(excess[(w, steps[-1])]) for w in speeds))} "
        f"at h = {fmt(steps[-1])} s"
    )
    if len(steps) > 1:
        coarse = excess[(speeds[0], steps[0])]
        text += (
            f", and to {sec.value('spin-up: u1 / bar - 1 at h = 2 ms', coarse)} at h = {fmt(steps[0])} s. "
            "The root stretches (the driven clamp holds the slope's direction only): when it prescribed "
            "the whole slope, u1 came out 33 % too large at h = 2 ms, the size of the chord error of section "
            "3.1 that the column 'chord error / bar' gives"
        )
    sec.say(text + ".")
    if failed.status == "failed":
        sec.say(
            "**The energy-conserving scheme cannot run a prescribed rotation.** Its run ends with status "
            f"failed: '{failed.message}' (w = {fmt(speeds[-1])} rad/s, h = 2 ms, max_step_cuts 4, end_time "
            "1 s)."
        )
    else:
        sec.say(
            "**The energy-conserving scheme runs the prescribed rotation** (w = "
            f"{fmt(speeds[-1])} rad/s, h = 2 ms, max_step_cuts 4, end_time 1 s): status {failed.status}, "
            f"{failed.stats.steps} steps, {failed.stats.rejected_steps} rejected. It used to fail at the first "
            "steps, when its discrete gradient compared U(q_n+1, t_n+1) with U(q_n, t_n) in reduced "
            "coordinates; the driven node in the drive's frame (section 5.2) writes the step at the "
            "midpoint frame with an exact matrix."
        )
    return sec


def section_whirling(ctx: Context) -> Section:
    sec = Section("whirl", "3.6 A whirling pendulum: tension dominates", ctx)
    w0 = 20.0
    end = ctx.pick(2.0, 0.3)
    tension = rotating_bar_tension(PAPER.mass_per_length, w0, PAPER_LENGTH)
    sec.say(
        "The paper pendulum (green-lagrange + exact, full quadrature, 4 elements) starts horizontal, turning "
        f"rigidly at w0 = {fmt(w0)} rad/s (Model(initial_angular_velocity=20)), with gravity. The rigid tension "
        f"at the pin is rho A w0^2 L^2 / 2 = {sec.value('whirl: rigid pin tension', tension, 'N')}, "
        f"{sec.value('whirl: tension / weight', tension / (PAPER.mass_per_length * PAPER_LENGTH * GRAVITY))} times the weight. "
        "Energy error = max abs(E - E0) / E0."
    )
    schemes = [
        (GA, end),
        (replace(GA, time_step=1e-4), end),
        (EC, end),
        (replace(EC, time_step=1e-4), end),
        (Scheme("rk4", 2e-5), end),
        (Scheme("adaptive-explicit", 1e-4, tolerance=1e-6), ctx.pick(0.05, 0.02)),
        (Scheme("radau", 5e-3, tolerance=1e-6), ctx.pick(0.2, 0.05)),
    ]
    rows, excess = [], {}
    for scheme, window in schemes:
        system, arm = paper_pendulum(angular_velocity=w0)
        result = simulate(system, scheme, window, tip_probes(arm))
        energy0 = result.energy["total"][0]
        force = float(np.mean(result.probes["root_force"]))
        excess[scheme] = force / tension - 1
        turns = (tip_angle(result)[-1] - tip_angle(result)[0]) / (2 * math.pi)
        rows.append(
            [
                scheme.label(),
                window,
                float(np.max(np.abs(result.energy["total"] - energy0)) / energy0),
                force,
                excess[scheme],
                PAPER.axial_stiffness
                * chord_strain(scheme.alpha_f, w0, scheme.time_step)
                / tension,
                turns,
                *run_row(result),
            ]
        )
    sec.table(
        "Whirling pendulum (green-lagrange + exact, full quadrature, 4 elements)",
        [
            "integrator",
            "window (s)",
            "energy error / E0",
            "mean N(0) (N)",
            "mean N(0) / rigid - 1",
            "chord prediction / rigid",
            "revolutions",
            *RUN_HEADERS,
        ],
        rows,
    )
    fine = [
        s
        for s, _ in schemes
        if s.integrator in ("generalized-alpha", "energy-conserving") and s.time_step < 1e-3
    ]
    sec.say(
        f"{'Every integrator completes' if all(r[7] for r in rows) else 'NOT every integrator completes'}; the energy "
        f"errors range from {sec.value('whirl: smallest energy error', min(r[2] for r in rows))} to "
        f"{sec.value('whirl: largest energy error', max(r[2] for r in rows))} of E0 (the largest: {max(rows, key=lambda r: r[2])[0]}). "
        "The pin tension does not come out the same: at "
        f"h = 1 ms generalized-alpha reports {sec.value('whirl: GA 1 ms tension / rigid', 1 + excess[GA])} times the rigid "
        f"tension and the energy-conserving scheme {sec.value('whirl: EC 1 ms tension / rigid', 1 + excess[EC])} times. The "
        "chord error EA alpha_f (1 - alpha_f) (w0 h)^2 / 2 predicts the excess (column 'chord prediction'). At "
        f"h = 0.1 ms both are within {sec.value('whirl: worst tension error at 0.1 ms', max(abs(excess[s]) for s in fine))} "
        "of the rigid value. The explicit methods come within "
        f"{sec.value('whirl: worst explicit tension error', max(abs(excess[s]) for s, _ in schemes if s.integrator in ('rk4', 'adaptive-explicit', 'radau')))}. "
        "Their pin tension carries the axial vibration that the unstretched start excites, which the implicit "
        "schemes damp or alias, so means over short windows differ by a few percent."
    )
    return sec
