"""The generated manifest: the one carrier of what the generator decided and the runtime shares.

Element options (axial, bending, quadrature) with their module slugs, the kernel ABI, the
generator version, the shipped modules and the points where section fields are reported come from ``generated/manifest.json``; the runtime
reads them here and nowhere else.
"""

from __future__ import annotations

import json
from functools import cache
from typing import Any

from .paths import generated_dir

ABI_VERSION = 1  # the kernel calling convention this runtime speaks (checked per module)
BACKENDS = ("auto", "c", "numpy")


@cache
def manifest() -> dict[str, Any]:
    """The generated manifest: shipped modules, model options and their naming."""
    return json.loads((generated_dir() / "manifest.json").read_text())


def model_options() -> dict[str, dict[str, str]]:
    """Allowed model choices in documented order: {"axial": {name: slug}, "bending": ..., "quadrature": ...}."""
    return {key: dict(pairs) for key, pairs in manifest()["options"].items()}


def variant_module_name(
    axial: str, bending: str, quadrature: str, reference: str = "straight"
) -> str:
    """Generated module of a formulation, e.g. ``elastic_gl_exact_full`` (with the curved suffix
    for a curved reference, ``elastic_gl_exact_full_curved``); ValueError if unknown."""
    options = model_options()
    for key, value in (("axial", axial), ("bending", bending), ("quadrature", quadrature)):
        if value not in options[key]:
            raise ValueError(f"unknown {key} model {value!r}; allowed: {', '.join(options[key])}")
    name = manifest()["module_pattern"].format(
        axial=options["axial"][axial],
        bending=options["bending"][bending],
        quadrature=options["quadrature"][quadrature],
    )
    if reference == "straight":
        return name
    if reference != "curved":
        raise ValueError(f"unknown reference {reference!r}; allowed: straight, curved")
    if bending not in curved_bending():
        raise ValueError(
            f"a curved reference needs a pointwise bending model ({', '.join(curved_bending())}), "
            f"not {bending!r}"
        )
    return name + manifest()["curved_suffix"]


def curved_bending() -> tuple[str, ...]:
    """Bending models that have curved-reference kernels (their curvature is pointwise)."""
    return tuple(manifest()["curved_bending"])


def damping_module_name(axial: str, bending: str, quadrature: str) -> str:
    """The damping module of a formulation, e.g. ``damping_gl_exact_full``."""
    variant_module_name(axial, bending, quadrature)  # checks the options
    options = model_options()
    return manifest()["damping_pattern"].format(
        axial=options["axial"][axial],
        bending=options["bending"][bending],
        quadrature=options["quadrature"][quadrature],
    )


def common_module() -> str:
    """The formulation-independent kernel module (mass, gravity, loads, kinematics)."""
    return manifest()["common_module"]


def machines_module() -> str:
    """The module of follower and distributed loads, rigid bodies and servos."""
    return manifest()["machines_module"]


def field_points() -> tuple[float, ...]:
    """Y = x/l of the points of every element where section fields are reported: the 2-point
    Gauss rule, where a cubic element's curvature and bending moment are most accurate."""
    return tuple(manifest()["field_points"])


def stepper_file(module_name: str) -> str:
    """The generated C stepper file of a kernel module."""
    return manifest()["stepper_pattern"].format(module=module_name)
