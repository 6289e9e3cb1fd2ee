"""The scene format's tables and keys: what each table may hold (docs/scene-format.md), and
the type of every key (TYPES), from which app.scene.jsonschema writes the JSON Schema.

The [solver] keys are the fields of the analyses' settings (solvers.settings), so the scene
and the solvers share one definition of every setting; their types come from the settings'
metadata.
"""

from __future__ import annotations

import re
from dataclasses import fields

from ...core import probes
from ...core.model import (
    AXIAL_MODELS,
    BENDING_MODELS,
    JOINT_TYPES,
    LOAD_TYPES,
    MAX_ELEMENTS,
    QUADRATURES,
    ROTATION_PROFILES,
)
from ...core.profiles import PROFILE_KINDS
from ...core.quantities import FIELD_ALIASES
from ...kernels import BACKENDS
from ...solvers.settings import ANALYSES, OPTIONS_OF_ANALYSIS

__all__ = [
    "ANALYSES",
    "AXIAL_MODELS",
    "BACKENDS",
    "BEAM_FORMULATIONS",
    "BENDING_MODELS",
    "COLOR_BY",
    "JOINT_TYPES",
    "KEYS",
    "LOAD_TYPES",
    "MAX_ELEMENTS",
    "NAME_PATTERN",
    "PROBE_TYPES",
    "PROFILE_TABLE_KEYS",
    "QUADRATURES",
    "ROTATION_PROFILES",
    "SOLVER_KEYS",
    "scene_fields",
]

#: The keys of a time profile's inline table (app.scene.profiles checks them per profile).
PROFILE_TABLE_KEYS = (
    "profile",
    "value",
    "duration",
    "rate",
    "amplitude",
    "frequency",
    "phase",
    "mean",
    "size",
    "start",
    "points",
    "file",
)
NAME_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*")
BEAM_FORMULATIONS = ("ancf", "floating-frame")
PROBE_TYPES = tuple(probes.PROBE_TYPES)
COLOR_BY = ("time", *FIELD_ALIASES)  # [output] color_by: instants by time, or a field


def scene_fields(options_class: type) -> list:
    """The fields of a settings class that a scene's [solver] table may set."""
    return [f for f in fields(options_class) if f.metadata.get("scene", True)]


SOLVER_KEYS: tuple[str, ...] = (
    *dict.fromkeys(f.name for cls in OPTIONS_OF_ANALYSIS.values() for f in scene_fields(cls)),
    "backend",
)

# The allowed keys of every table ("" is the top level); docs/scene-format.md documents each.
KEYS: dict[str, tuple[str, ...]] = {
    "": (
        "title",
        "analysis",
        "model",
        "beams",
        "joints",
        "loads",
        "initial",
        "solver",
        "output",
        "probes",
        "masses",
        "motors",
    ),
    "model": ("axial", "bending", "quadrature", "gravity", "formulation", "mass_damping"),
    "beams": (
        "name",
        "start",
        "end",
        "elements",
        "density",
        "youngs_modulus",
        "area",
        "second_moment",
        "formulation",
        "modes",
        "stiffening",
        "parameters",
        "damping",
        "arc",
    ),
    "beams.damping": ("axial", "bending"),
    "beams.arc": ("radius", "through"),
    "joints": ("type", "at", "between", "rotation", "stretch", "name", "direction"),
    "joints.rotation": ("angular_velocity", "ramp_time", *PROFILE_TABLE_KEYS),
    "loads": ("type", "at", "value", "ramp_time", "time", "beam", "frame"),
    "profile": PROFILE_TABLE_KEYS,
    "masses": ("name", "at", "mass", "inertia", "offset"),
    "motors": ("name", "at", "between", "torque", "angle", "stiffness", "damping"),
    "initial": ("angular_velocity", "from", "at", "static", "release"),
    "solver": SOLVER_KEYS,
    "output": (
        "every",
        "plots",
        "animate",
        "snapshots",
        "frames",
        "fields",
        "vtk",
        "scale",
        "color_by",
    ),
    "probes": ("name", "type", "at", "frame", "motor"),
}


# The value of every key that is not a [solver] setting, as a JSON Schema fragment (with the
# unit in the description), and REQUIRED where the reader needs the key; TABLE and TABLES name
# nested tables (KEYS has their keys).
TABLE, TABLES = "table", "array of tables"
PROFILE = "time profile"  # a number (a constant) or an inline table of KEYS["profile"]
REQUIRED = "required"
POINT_TEXT = 'a beam point: "<beam>.start", "<beam>.end" or "<beam>@<arc length in m>"'
POINT = {"type": "string", "pattern": r"^[A-Za-z_][A-Za-z0-9_-]*(\.start|\.end|@.+)$"}
NAME = {"type": "string", "pattern": "^" + NAME_PATTERN.pattern + "$"}
PAIR = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
POSITIVE = {"type": "number", "exclusiveMinimum": 0}
NOT_NEGATIVE = {"type": "number", "minimum": 0}


def _enum(values: tuple[str, ...]) -> dict:
    return {"type": "string", "enum": list(values)}


def _profile_types(required: bool) -> dict[str, tuple]:
    """The keys of a time profile's inline table (units in app.scene.profiles)."""
    return {
        "profile": (
            _enum(PROFILE_KINDS),
            "constant, ramp, spin-up, harmonic, rest-to-rest or table",
            *((REQUIRED,) if required else ()),
        ),
        "value": ({"type": "number"}, "constant and ramp: the settled value; default 1"),
        "duration": (POSITIVE, "s: ramp, spin-up and rest-to-rest"),
        "rate": ({"type": "number"}, "spin-up: the final rate (value per s)"),
        "amplitude": ({"type": "number"}, "harmonic: default 1"),
        "frequency": (NOT_NEGATIVE, "harmonic: Hz"),
        "phase": ({"type": "number"}, "harmonic: rad; default 0"),
        "mean": ({"type": "number"}, "harmonic: the value it oscillates about; default 0"),
        "size": ({"type": "number"}, "rest-to-rest: the change of value"),
        "start": (NOT_NEGATIVE, "rest-to-rest: s, when the move begins; default 0"),
        "points": (
            {"type": "array", "items": PAIR, "minItems": 1},
            "table: [[t, value], ...], t in s, piecewise linear",
        ),
        "file": ({"type": "string"}, "table: a CSV file of t, value rows next to the scene"),
    }


def _integer(minimum: int, maximum: int | None = None) -> dict:
    return {"type": "integer", "minimum": minimum, **({"maximum": maximum} if maximum else {})}


TYPES: dict[str, dict[str, tuple]] = {  # table -> key -> (type, description[, REQUIRED])
    "": {
        "title": ({"type": "string"}, "written to summary.json and the plot titles"),
        "analysis": (_enum(ANALYSES), "dynamic (time integration), static, modes or buckling"),
        "model": (TABLE, "element formulation and gravity"),
        "beams": (TABLES, "stress-free beams, straight or arcs (at least one)", REQUIRED),
        "joints": (TABLES, "supports and connections"),
        "loads": (TABLES, "point, follower and distributed forces and moments"),
        "initial": (TABLE, "initial state"),
        "solver": (TABLE, "settings of the analysis"),
        "output": (TABLE, "what is stored and drawn"),
        "probes": (TABLES, "quantities to record"),
        "masses": (TABLES, "point masses and rigid bodies attached at beam points"),
        "motors": (TABLES, "torques and servos on slope angles"),
    },
    "model": {
        "axial": (_enum(AXIAL_MODELS), "axial strain model"),
        "bending": (_enum(BENDING_MODELS), "curvature model"),
        "quadrature": (_enum(QUADRATURES), "Gauss rule of the element"),
        "gravity": (PAIR, "[gx, gy] in m/s^2"),
        "formulation": (
            {"type": "string"},
            "a user formulation: a Python file of energy densities, relative to the scene",
        ),
        "mass_damping": (NOT_NEGATIVE, "alpha in 1/s: the damping force alpha M v"),
    },
    "beams": {
        "name": (NAME, "unique among the beams", REQUIRED),
        "start": (PAIR, "[x, y] in m", REQUIRED),
        "end": (PAIR, "[x, y] in m", REQUIRED),
        "elements": (_integer(1, MAX_ELEMENTS), "equal elements along the beam", REQUIRED),
        "density": (POSITIVE, "kg/m^3", REQUIRED),
        "youngs_modulus": (POSITIVE, "Pa", REQUIRED),
        "area": (POSITIVE, "m^2", REQUIRED),
        "second_moment": (POSITIVE, "second moment of area, m^4", REQUIRED),
        "formulation": (_enum(BEAM_FORMULATIONS), "ANCF, or the floating-frame comparison model"),
        "modes": (_integer(1, 6), "floating frame only: modes of the beam"),
        "stiffening": ({"type": "boolean"}, "floating frame only: geometric stiffening"),
        "parameters": (
            {"type": "object", "additionalProperties": {"type": "number"}},
            "with [model] formulation: the formulation's parameters, in its units",
        ),
        "damping": (TABLE, "Kelvin-Voigt material damping"),
        "arc": (TABLE, "a circular stress-free reference shape from start to end"),
    },
    "beams.arc": {
        "radius": (
            {"type": "number", "not": {"const": 0}},
            "m, signed: > 0 turns left (counter-clockwise) from start to end, at most a half circle",
        ),
        "through": (
            PAIR,
            "[x, y] in m: a point the arc passes through (any arc short of a circle)",
        ),
    },
    "beams.damping": {
        "axial": (NOT_NEGATIVE, "retardation time tau_a of the axial strain in s"),
        "bending": (NOT_NEGATIVE, "retardation time tau_b of the curvature in s"),
    },
    "joints": {
        "type": (
            _enum(JOINT_TYPES),
            "pin and clamp hold a point; revolute and weld join two; slider keeps one on a line",
            REQUIRED,
        ),
        "at": (POINT, f"pin, clamp and slider: {POINT_TEXT}"),
        "between": (
            {"type": "array", "items": POINT, "minItems": 2, "maxItems": 2},
            "revolute and weld: two points at the same place",
        ),
        "rotation": (TABLE, "clamp only: a prescribed angle theta(t), at a node"),
        "stretch": (
            {"type": "boolean"},
            "driven clamp only: true (default) lets the root stretch, false holds |r'| = 1",
        ),
        "name": (NAME, "labels the joint's reactions (default joint<i>)"),
        "direction": (PAIR, "slider only: [dx, dy], the direction of its line"),
    },
    "joints.rotation": {
        **_profile_types(required=True),
        "angular_velocity": (
            {"type": "number"},
            f"w in rad/s: the rate form, with profile {' or '.join(ROTATION_PROFILES)}",
        ),
        "ramp_time": (NOT_NEGATIVE, "T in s with angular_velocity (> 0 for spin-up)"),
    },
    "profile": _profile_types(required=True),
    "loads": {
        "type": (
            _enum(LOAD_TYPES),
            "a point force, a concentrated moment, a follower force or a line load",
            REQUIRED,
        ),
        "at": (POINT, f"not for distributed loads: {POINT_TEXT}"),
        "value": (
            {"oneOf": [PAIR, {"type": "number"}]},
            "force: [Fx, Fy] in N; follower: [along, across the slope] in N; moment: N m, "
            "counter-clockwise; distributed: [qx, qy] in N/m",
            REQUIRED,
        ),
        "ramp_time": (NOT_NEGATIVE, "s: dynamic runs ramp the load up linearly"),
        "time": (PROFILE, "the load factor's time profile; default 1"),
        "beam": (NAME, "distributed only: the beam it covers"),
        "frame": (_enum(("global", "local")), "distributed only: components global or local"),
    },
    "masses": {
        "name": (NAME, "unique among the masses", REQUIRED),
        "at": (POINT, POINT_TEXT, REQUIRED),
        "mass": (POSITIVE, "kg", REQUIRED),
        "inertia": (NOT_NEGATIVE, "kg m^2 about the centre of mass; default 0"),
        "offset": (PAIR, "m: the centre of mass from at, in the frame of the slope; default 0"),
    },
    "motors": {
        "name": (NAME, "unique among the motors", REQUIRED),
        "at": (POINT, f"the driven point (against the ground without between): {POINT_TEXT}"),
        "between": (
            {"type": "array", "items": POINT, "minItems": 2, "maxItems": 2},
            "[base, driven]: the torque acts on the second, its reaction on the first",
        ),
        "torque": (PROFILE, "N m, counter-clockwise"),
        "angle": (PROFILE, "rad: a servo drives the relative slope angle to it"),
        "stiffness": (POSITIVE, "servo: N m/rad"),
        "damping": (NOT_NEGATIVE, "servo: N m s/rad; default 0"),
    },
    "initial": {
        "angular_velocity": ({"type": "number"}, "rad/s about the first pin or clamp"),
        "from": (
            {"type": "string"},
            "dynamic: restart from a stored result.npz (relative to the scene), at its sample `at`",
        ),
        "at": ({"type": "number"}, "s: the stored time to start from (default: its last sample)"),
        "static": (
            {"type": "boolean"},
            "dynamic: start from the static equilibrium under the loads and gravity",
        ),
        "release": (
            {"type": "boolean"},
            "with static: release the loads at t = 0 (default true: a pluck); gravity stays",
        ),
    },
    "output": {
        "every": (_integer(1), "store every n-th time step"),
        "plots": ({"type": "boolean"}, "write the PNG plots"),
        "animate": ({"type": "boolean"}, "write animation.gif"),
        "snapshots": (_integer(1, 50), "instants in shapes.png"),
        "frames": (_integer(2, 2000), "frames of animation.gif at most"),
        "fields": ({"type": "boolean"}, "store the fields along the beams in result.npz"),
        "vtk": ({"type": "boolean"}, "write the ParaView series vtk/result.pvd"),
        "scale": (POSITIVE, "deformation magnification of shapes.png and animation.gif"),
        "color_by": (_enum(COLOR_BY), "shapes.png: instants by time, or the beams by a field"),
    },
    "probes": {
        "name": (NAME, "unique among the probes", REQUIRED),
        "type": (_enum(PROBE_TYPES), "the quantity", REQUIRED),
        "at": (POINT, f"every type but motor_angle and motor_torque: {POINT_TEXT}"),
        "frame": (POINT, "deflection only: the point whose slope is the frame"),
        "motor": (NAME, "motor_angle and motor_torque: the motor's name"),
    },
}
