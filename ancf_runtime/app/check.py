"""`ancf check`: the model a scene builds and its numerical setup, in lines for people."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..core.model import Rotation
from ..solvers.stability import CENTRAL_DIFFERENCE_STABILITY, RK4_STABILITY, reference_limit

if TYPE_CHECKING:
    from ..core.system import System
    from .scene import Scene


def _fmt_point(point) -> str:
    return f"{point.beam}@{point.arc_length:g} m"


def _rotation_text(rotation) -> str:
    """A driven clamp's angle: the rate form in rad/s, else its profile (rad)."""
    if isinstance(rotation, Rotation):
        return f"{rotation.profile} {rotation.angular_velocity:g} rad/s"
    return f"{rotation.describe()} (rad)"


def describe(scene: Scene, system: System) -> list[str]:
    """The lines `ancf check` prints: the model the scene builds and its numerical setup."""
    model, options = scene.model, scene.options
    lines = [f"scene: {scene.path} (sha256 {scene.sha256[:16]})", f"title: {scene.title}"]
    if scene.dynamic is not None:
        steps = math.ceil(options.end_time / options.time_step - 1e-9)
        lines.append(
            f"analysis: dynamic, {options.integrator}, time_step {options.time_step:g} s, "
            f"end_time {options.end_time:g} s ({steps} steps), keep every {scene.output.every}"
        )
    elif scene.analysis == "static":
        lines.append(
            f"analysis: static, {options.load_steps} initial load steps, tolerance {options.tolerance:g}"
            + (", arc-length continuation" if options.continuation == "arc-length" else "")
        )
    elif scene.analysis == "buckling":
        lines.append(f"analysis: buckling, the lowest {options.modes}, about the {options.about}")
    else:
        lines.append(f"analysis: modes, the lowest {options.modes}, about the {options.about}")
    lines.append(f"gravity: [{model.gravity[0]:g}, {model.gravity[1]:g}] m/s^2")
    for b in model.beams:
        shape = ""
        if b.curved:
            shape = f"arc of radius {b.geometry.radius:g} m through {math.degrees(b.geometry.sweep):g} deg, "
        lines.append(
            f"beam {b.name}: ({b.start[0]:g}, {b.start[1]:g}) -> ({b.end[0]:g}, {b.end[1]:g}) m, {shape}"
            f"L = {b.length:g} m, {b.elements} elements, E = {b.youngs_modulus:g} Pa, A = {b.area:g} m^2, "
            f"I = {b.second_moment:g} m^4, density {b.density:g} kg/m^3"
        )
    lines += [
        f"joint {name}: {j.type} at "
        + ", ".join(_fmt_point(p) for p in (j.at, j.other) if p)
        + (f", rotation {_rotation_text(j.rotation)}" if j.rotation else "")
        for name, j in zip(model.joint_names(), model.joints, strict=True)
    ] or ["joints: none"]
    lines += [_load_line(ld) for ld in model.loads]
    lines += _machine_lines(model)
    lines += [
        f"probe {p.name}: {p.type} at {p.where}" + (" m" if p.at is not None else "")
        for p in scene.probes
    ]
    joints = len(model.joints)
    lines.append(
        f"constraints: {system.n_full - system.n} equations from {joints} joint{'s' * (joints != 1)}"
    )
    lines.append(
        f"degrees of freedom: {system.n_full} full, {system.n} independent "
        f"({system.n_full - system.n} constraint equations eliminated)"
    )
    for group in system.groups:
        lines.append(
            f"kernel variant: {group.module.name} ({group.formulation.describe()}), "
            f"{len(group.elements)} elements, {system.backend} backend"
        )
    lines.append(
        f"linear solver: {system.layout.kind} LU, bandwidth {system.layout.bandwidth}, n = {system.n}"
    )
    lines.append(_step_limit_line(scene, system))
    if scene.dynamic is not None:
        from ..solvers.dynamics.budget import system_budget

        budget = system_budget(system, scene.dynamic, scene.probes, scene.output.fields)
        lines.append(
            f"stored samples: {budget.describe()} (limit solver.max_stored_mb = "
            f"{scene.dynamic.max_stored_mb:g} MB)"
        )
    return lines


def _load_line(load) -> str:
    if load.type == "distributed":
        text = f"load: distributed {load.value} N/m on beam {load.beam} ({load.frame} frame)"
    else:
        text = f"load: {load.type} {load.value} at {_fmt_point(load.at)}"
    return text + (f", time profile {load.time.describe()}" if load.time is not None else "")


def _machine_lines(model) -> list[str]:
    """Damping, bodies and motors, one line each."""
    lines = [
        f"damping of beam {b.name}: axial {b.damping.axial:g} s, bending {b.damping.bending:g} s"
        for b in model.beams
        if b.damping is not None and b.damping.active
    ]
    if model.mass_damping:
        lines.append(f"mass damping: {model.mass_damping:g} 1/s")
    lines += [
        f"mass {b.name}: {b.mass:g} kg at {_fmt_point(b.at)}, inertia {b.inertia:g} kg m^2, "
        f"offset [{b.offset[0]:g}, {b.offset[1]:g}] m"
        for b in model.bodies
    ]
    for m in model.motors:
        where = ", ".join(_fmt_point(p) for p in m.points) + (" (ground)" if m.base is None else "")
        what = (
            f"servo to angle {m.angle.describe()}, stiffness {m.stiffness:g} N m/rad, "
            f"damping {m.damping:g} N m s/rad"
            if m.servo
            else f"torque {m.torque.describe()}"
        )
        lines.append(f"motor {m.name}: {what}, at {where}")
    return lines


def _step_limit_line(scene: Scene, system: System) -> str:
    try:
        limit = reference_limit(system)
    except (ArithmeticError, ValueError, RuntimeError) as error:  # RuntimeError: SingularMatrix
        return f"step limit (explicit methods): not available ({error})"
    h_central = limit.step_limit(CENTRAL_DIFFERENCE_STABILITY)
    rk4 = limit.step_limit(RK4_STABILITY)
    text = (
        f"step limit (explicit methods): omega_max = {limit.omega_max:.4g} rad/s "
        f"({limit.method} of Mbar^-1 K at the reference), h < 2/omega_max = {h_central:.3g} s "
        f"(rk4: 2 sqrt(2)/omega_max = {rk4:.3g} s); element bound h < "
        f"{limit.safe_step_limit(CENTRAL_DIFFERENCE_STABILITY):.3g} s (safe)"
    )
    dynamic = scene.dynamic
    if dynamic is not None and math.isfinite(h_central):
        text += f"; time_step is {dynamic.time_step / h_central:.3g} x 2/omega_max"
        if dynamic.integrator == "rk4" and dynamic.time_step > rk4:
            text += " (rk4 will be unstable: reduce time_step or use an implicit integrator)"
    return text
