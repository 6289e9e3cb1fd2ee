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
    ),
    "model": ("axial", "bending", "quadrature", "gravity"),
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
        "arc",
    ),
    "beams.arc": ("radius", "through"),
    "joints": ("type", "at", "between", "rotation"),
    "joints.rotation": ("profile", "angular_velocity", "ramp_time"),
    "loads": ("type", "at", "value", "ramp_time"),
    "initial": ("angular_velocity", "from", "at", "static", "release"),
    "solver": SOLVER_KEYS,
    "output": ("every", "plots", "animate", "snapshots", "frames"),
    "probes": ("name", "type", "at", "frame"),
}
