"""The scene format's tables and keys: what each table may hold (docs/scene-format.md).

The [solver] keys are the fields of the analyses' settings (solvers.settings), so the scene
and the solvers share one definition of every setting.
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
from ...kernels import BACKENDS
from ...solvers.settings import ANALYSES, OPTIONS_OF_ANALYSIS

__all__ = [
    "ANALYSES",
    "AXIAL_MODELS",
    "BACKENDS",
    "BEAM_FORMULATIONS",
    "BENDING_MODELS",
    "JOINT_TYPES",
    "KEYS",
    "LOAD_TYPES",
    "MAX_ELEMENTS",
    "NAME_PATTERN",
    "PROBE_TYPES",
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
    "model": ("axial", "bending", "quadrature", "gravity", "mass_damping"),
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
        "damping",
    ),
    "beams.damping": ("axial", "bending"),
    "joints": ("type", "at", "between", "rotation", "direction"),
    "joints.rotation": ("angular_velocity", "ramp_time", *PROFILE_TABLE_KEYS),
    "loads": ("type", "at", "value", "ramp_time", "time", "beam", "frame"),
    "profile": PROFILE_TABLE_KEYS,
    "masses": ("name", "at", "mass", "inertia", "offset"),
    "motors": ("name", "at", "between", "torque", "angle", "stiffness", "damping"),
    "initial": ("angular_velocity",),
    "solver": SOLVER_KEYS,
    "output": ("every", "plots", "animate", "snapshots", "frames"),
    "probes": ("name", "type", "at", "frame", "motor"),
}
