"""Build the model, the probes and the floating-frame choice from a scene's tables."""

from __future__ import annotations

import math
from typing import Any

from ...core.errors import ModelError
from ...core.model import (
    LOAD_FRAMES,
    MAX_NAME_LENGTH,
    Beam,
    Formulation,
    Joint,
    Load,
    Model,
    Point,
    Rotation,
)
from ...core.probes import MOTOR_PROBES, Probe
from ...core.profiles import Profile
from ...core.reference_shape import Arc
from ...kernels.user_formulations import FormulationSource
from .errors import SceneError
from .formulation import read_formulation, read_parameters
from .machines import read_damping, read_masses, read_motors
from .profiles import profile_from_table, read_profile
from .schema import (
    AXIAL_MODELS,
    BEAM_FORMULATIONS,
    BENDING_MODELS,
    JOINT_TYPES,
    LOAD_TYPES,
    MAX_ELEMENTS,
    NAME_PATTERN,
    PROBE_TYPES,
    QUADRATURES,
    ROTATION_PROFILES,
)
from .tables import Table, suggest, type_name


def read_name(table: Table, seen: set[str], what: str) -> str:
    name = table.string("name")
    if len(name) > MAX_NAME_LENGTH:
        raise table.error(
            "name", f"a {what} name has at most {MAX_NAME_LENGTH} characters, got {len(name)}"
        )
    if not NAME_PATTERN.fullmatch(name):
        raise table.error(
            "name",
            f"{name!r} is not a valid {what} name: use letters, digits, '_' and '-', starting with a letter or '_'",
        )
    if name in seen:
        raise table.error("name", f"duplicate {what} name {name!r}; each {what} needs its own name")
    seen.add(name)
    return name


def _reduced_model(table: Table) -> tuple[int, bool] | None:
    """`formulation = "floating-frame"` with its `modes` and `stiffening`; None for ANCF."""
    formulation = table.choice("formulation", BEAM_FORMULATIONS, "ancf", "beam formulation")
    if formulation == "ancf":
        for key in ("modes", "stiffening"):
            if table.has(key):
                raise table.error(
                    key, 'only a beam with formulation = "floating-frame" takes this key'
                )
        return None
    return table.integer("modes", 3, minimum=1, maximum=6), table.boolean("stiffening", False)


def _beam(table: Table, seen: set[str], formulation: FormulationSource | None = None) -> Beam:
    name = read_name(table, seen, "beam")
    start, end = table.vector("start", unit="m"), table.vector("end", unit="m")
    length = math.hypot(end[0] - start[0], end[1] - start[1])
    if not (math.isfinite(length) and length > 0):
        raise table.error("end", f"the beam's length must be positive and finite, got {length:g} m")
    values = {
        "elements": table.integer("elements", maximum=MAX_ELEMENTS),
        "density": table.number("density", positive=True, unit="kg/m^3"),
        "youngs_modulus": table.number("youngs_modulus", positive=True, unit="Pa"),
        "area": table.number("area", positive=True, unit="m^2"),
        "second_moment": table.number("second_moment", positive=True, unit="m^4"),
        "damping": read_damping(table),
        "parameters": read_parameters(table, formulation),
    }
    if table.has("arc"):
        values["arc"] = _arc(table.table("arc", "beams.arc"))
    try:
        return Beam(name, start, end, **values)
    except ModelError as error:
        key = "arc" if error.subject[-1:] == ("arc",) else ""
        raise SceneError(table.file, table.key(key) if key else table.path, str(error)) from None
    except ValueError as error:
        raise SceneError(table.file, table.path, str(error)) from None


def _arc(table: Table) -> Arc:
    """`arc = { radius = R }` (signed, m: positive turns counter-clockwise from start to end, the
    arc of at most 180 degrees) or `arc = { through = [x, y] }` (the circle through the point)."""
    if table.has("radius") == table.has("through"):
        raise SceneError(
            table.file,
            table.path,
            "an arc takes exactly one of radius (m, signed: > 0 turns counter-clockwise) and "
            "through ([x, y], a point of the arc)",
        )
    if table.has("radius"):
        radius = table.number("radius", unit="m")
        if radius == 0.0:
            raise table.error("radius", "must be non-zero (in m; its sign picks the side)")
        return Arc(radius=radius)
    return Arc(through=table.vector("through", unit="m"))


def parse_point(text: Any, model: Model, file: str, key: str) -> Point:
    """A beam point from "<beam>.start", "<beam>.end" or "<beam>@<arc length in m>"."""
    form = 'write "<beam>.start", "<beam>.end" or "<beam>@<arc length in m>"'
    if not isinstance(text, str):
        raise SceneError(file, key, f"expected a point string ({form}), got {type_name(text)}")
    if "@" in text:
        name, _, rest = text.rpartition("@")
        try:
            s = float(rest)
        except ValueError:
            raise SceneError(
                file, key, f"{text!r}: {rest!r} is not an arc length; {form}"
            ) from None
        if not math.isfinite(s):
            raise SceneError(file, key, f"{text!r}: the arc length must be a finite number")
    elif text.endswith((".start", ".end")):
        name, _, end = text.rpartition(".")
        s = None if end == "end" else 0.0
    else:
        raise SceneError(file, key, f"{text!r} is not a point; {form}")
    names = [b.name for b in model.beams]
    if name not in names:
        raise SceneError(
            file,
            key,
            f"{text!r}: no beam named {name!r}; {suggest(name, names)}beams: {', '.join(names) or 'none'}",
        )
    beam = model.beam(name)
    s = beam.length if s is None else s
    if s < -1e-12 * beam.length or s > beam.length * (1 + 1e-12):
        raise SceneError(
            file,
            key,
            f"{text!r} is off beam {name!r}: the arc length must be in [0, {beam.length:g}] m",
        )
    return Point(name, min(max(s, 0.0), beam.length))


def _reference_position(model: Model, point: Point) -> tuple[float, float]:
    beam = model.beam(point.beam)
    if beam.curved:
        x, y = beam.position_at(point.arc_length)
        return float(x), float(y)
    d = beam.direction
    return (beam.start[0] + point.arc_length * d[0], beam.start[1] + point.arc_length * d[1])


def _rotation(table: Table) -> Profile:
    """A clamp's rotation: the angle profile (rad), or the rate form with angular_velocity."""
    if not table.has("angular_velocity"):
        if table.has("ramp_time"):
            raise table.error(
                "ramp_time", "ramp_time belongs to the angular_velocity form; use duration"
            )
        return profile_from_table(table)
    profile = table.choice("profile", ROTATION_PROFILES, what="rotation profile")
    omega = table.number("angular_velocity", unit="rad/s")
    if profile == "spin-up":
        ramp = table.number("ramp_time", positive=True, unit="s")
    else:
        ramp = table.number("ramp_time", 0.0, minimum=0.0, unit="s")
    return Rotation(profile, omega, ramp)


def _joint(table: Table, model: Model, names: set[str]) -> Joint:
    kind = table.choice("type", JOINT_TYPES, what="joint type")
    direction = None
    if kind == "slider":
        direction = table.vector("direction")
        if direction == (0.0, 0.0):
            raise table.error("direction", "the direction of a slider's line must not be zero")
    elif table.has("direction"):
        raise table.error("direction", f"only a slider takes a direction, not a {kind}")
    if kind in ("revolute", "weld"):
        if table.has("at"):
            raise table.error(
                "at", f'a {kind} joint connects two points: use between = ["p1", "p2"]'
            )
        pair = table.raw("between")
        if not isinstance(pair, list) or len(pair) != 2:
            raise table.error("between", f"expected an array of two points, got {type_name(pair)}")
        a, b = (
            parse_point(p, model, table.file, table.key(f"between[{i}]"))
            for i, p in enumerate(pair)
        )
        pa, pb = _reference_position(model, a), _reference_position(model, b)
        gap = math.hypot(pa[0] - pb[0], pa[1] - pb[1])
        scale = max(model.beam(a.beam).length, model.beam(b.beam).length)
        if gap > 1e-9 * scale:
            raise table.error(
                "between",
                f"the two points are {gap:.6g} m apart in the reference shape; a {kind} joint must connect coincident points",
            )
        other = b
    else:
        if table.has("between"):
            raise table.error(
                "between", f'a {kind} joint holds one point to the ground: use at = "p"'
            )
        a, other = parse_point(table.raw("at"), model, table.file, table.key("at")), None
    rotation = None
    if table.has("rotation"):
        if kind != "clamp":
            raise table.error(
                "rotation", f"only a clamp can have a prescribed rotation, not a {kind}"
            )
        rotation = _rotation(table.table("rotation", "joints.rotation"))
    stretch = True
    if table.has("stretch"):
        if rotation is None:
            raise table.error(
                "stretch", "only a driven clamp (a clamp with a rotation) takes stretch"
            )
        stretch = table.boolean("stretch")
    name = read_name(table, names, "joint") if table.has("name") else None
    try:
        return Joint(kind, a, other, rotation, direction, name, stretch)
    except ValueError as error:
        raise SceneError(table.file, table.path, str(error)) from None


def _load(table: Table, model: Model) -> Load:
    kind = table.choice("type", LOAD_TYPES, what="load type")
    beam, frame, at = None, "global", None
    if kind == "distributed":
        if table.has("at"):
            raise table.error("at", 'a distributed load covers a whole beam: use beam = "<name>"')
        names = [b.name for b in model.beams]
        beam = table.choice("beam", tuple(names), what="beam")
        frame = table.choice("frame", LOAD_FRAMES, "global", "frame")
        value: Any = table.vector("value", unit="N/m")
    else:
        for key in ("beam", "frame"):
            if table.has(key):
                raise table.error(key, f"only a distributed load takes {key}, not a {kind}")
        at = parse_point(table.raw("at"), model, table.file, table.key("at"))
        value = (
            table.number("value", unit="N m")
            if kind == "moment"
            else table.vector("value", unit="N")
        )
    ramp = table.number("ramp_time", 0.0, minimum=0.0, unit="s")
    time = read_profile(table, "time")
    if time is not None and ramp > 0:
        raise table.error("time", "give ramp_time or a time profile, not both")
    try:
        return Load(kind, at, value, ramp, time, beam, frame)
    except ValueError as error:
        raise SceneError(table.file, table.path, str(error)) from None


def read_model(root: Table) -> Model:
    section = root.table("model", "model")
    source = read_formulation(section)  # a user formulation file, or None
    try:
        formulation = Formulation(
            section.choice("axial", AXIAL_MODELS, "green-lagrange", "axial model"),
            section.choice("bending", BENDING_MODELS, "exact", "bending model"),
            section.choice("quadrature", QUADRATURES, "full", "quadrature"),
            file=None if source is None else str(source.path),
        )
    except ValueError as error:
        raise SceneError(root.file, "model", str(error)) from None
    model = Model(formulation=formulation, gravity=section.vector("gravity", [0.0, 0.0], "m/s^2"))
    model.mass_damping = section.number("mass_damping", 0.0, minimum=0.0, unit="1/s")
    names: set[str] = set()
    for table in root.tables("beams", "beams", required=True):
        model.add_beam(_beam(table, names, source))
    joint_names: set[str] = set()
    for table in root.tables("joints", "joints"):
        model.add_joint(_joint(table, model, joint_names))
    for table in root.tables("loads", "loads"):
        model.add_load(_load(table, model))
    read_masses(root, model, set(), parse_point, read_name)
    read_motors(root, model, set(), parse_point, read_name)
    initial = root.table("initial", "initial")
    model.initial_angular_velocity = initial.number("angular_velocity", 0.0, unit="rad/s")
    if model.initial_angular_velocity != 0.0 and not any(j.pivot for j in model.joints):
        raise initial.error(
            "angular_velocity", "a rigid initial rotation needs a pin or clamp to rotate about"
        )
    return model


def read_probe(table: Table, model: Model, seen: set[str], analysis: str) -> Probe:
    name = read_name(table, seen, "probe")
    kind = table.choice("type", PROBE_TYPES, what="probe type")
    if kind == "velocity" and analysis != "dynamic":
        raise table.error("type", f'a velocity probe needs analysis = "dynamic", not {analysis!r}')
    motor = None
    if kind in MOTOR_PROBES:
        if table.has("at"):
            raise table.error("at", f'a {kind} probe names its motor: motor = "<name>"')
        names = tuple(m.name for m in model.motors)
        if not names:
            raise table.error("type", f"a {kind} probe needs a motor; the scene has no [[motors]]")
        motor, at = table.choice("motor", names, what="motor"), None
    else:
        if table.has("motor"):
            raise table.error("motor", "only motor_angle and motor_torque probes take a motor")
        at = parse_point(table.raw("at"), model, table.file, table.key("at"))
    frame = None
    if table.has("frame"):
        if kind != "deflection":
            raise table.error("frame", f"only a deflection probe takes a frame, not a {kind} probe")
        frame = parse_point(table.raw("frame"), model, table.file, table.key("frame"))
    try:
        return Probe(name, kind, at, frame, motor)
    except ValueError as error:
        raise SceneError(table.file, table.path, str(error)) from None


def read_floating_frame(
    root: Table, model: Model, probes: tuple, analysis: str
) -> tuple[str, int, bool] | None:
    """The beam that uses the floating-frame model, checked against what that model can do."""
    chosen = []
    for i, table in enumerate(root.tables("beams", "beams", required=True)):
        settings = _reduced_model(table)
        if settings is not None:
            chosen.append((i, model.beams[i].name, *settings))
    if not chosen:
        return None
    i, name, modes, stiffening = chosen[0]
    key = f"beams[{i}].formulation"
    if analysis != "dynamic":
        raise SceneError(
            root.file, key, f'the floating-frame model runs dynamic analyses only, not "{analysis}"'
        )
    from ... import floating_frame

    try:
        floating_frame.check_supported(model, name, probes)
    except ValueError as error:
        raise SceneError(
            root.file, key, f"the floating-frame model cannot run this scene: {error}"
        ) from None
    return name, modes, stiffening
