"""``manifest.json``: the only way the contract (:mod:`.contract`) reaches the runtime.

The runtime reads from it the model options in documented order with their slugs, the
module-name pattern, the common module, the stepper file pattern, the points of an element where
section fields are reported, the floating-frame module with its variants and mode limit, the
versions and what every shipped module holds.
"""

from __future__ import annotations

import json

import sympy as sp

from .contract import (
    ABI_VERSION,
    AXIAL_SLUG,
    BENDING_SLUG,
    COMMON_MODULE,
    CURVED_BENDING,
    CURVED_SUFFIX,
    DAMPING_PATTERN,
    FIELD_POINTS,
    FLOATING_FRAME_MODULE,
    FLOATING_FRAME_VARIANTS,
    GENERATOR_VERSION,
    MACHINES_MODULE,
    MAX_MODES,
    MODULE_PATTERN,
    QUADRATURES,
    STEPPER_PATTERN,
)
from .program import ModuleSpec
from .symbolic.element import gauss_rule

FILE_NAME = "manifest.json"


def render_manifest(modules: list[ModuleSpec]) -> str:
    """JSON text of the manifest of these modules (sorted keys, so byte-stable)."""
    data = {
        "generator_version": GENERATOR_VERSION,
        "abi_version": ABI_VERSION,
        "sympy_version": sp.__version__,
        "module_pattern": MODULE_PATTERN,
        "curved_suffix": CURVED_SUFFIX,
        "curved_bending": list(CURVED_BENDING),
        "damping_pattern": DAMPING_PATTERN,
        "common_module": COMMON_MODULE,
        "machines_module": MACHINES_MODULE,
        "stepper_pattern": STEPPER_PATTERN,
        # Y = x/l of the points where the runtime reports section fields (contract.FIELD_POINTS)
        "field_points": [float(y) for y in gauss_rule(FIELD_POINTS).points],
        "floating_frame": {
            "module": FLOATING_FRAME_MODULE,
            "variants": list(FLOATING_FRAME_VARIANTS),
            "max_modes": MAX_MODES,
        },
        # [name, slug] pairs: lists keep the documented order through sort_keys.
        "options": {
            "axial": [[name, slug] for name, slug in AXIAL_SLUG.items()],
            "bending": [[name, slug] for name, slug in BENDING_SLUG.items()],
            "quadrature": [[q, q] for q in QUADRATURES],
        },
        "modules": {
            m.name: {
                "variant": None
                if m.variant is None
                else {
                    "axial": m.variant.axial,
                    "bending": m.variant.bending,
                    "quadrature": m.variant.quadrature,
                    **({"reference": m.variant.reference} if m.variant.curved else {}),
                },
                "kernels": {k.name: dict(k.operation_counts) for k in m.kernels},
            }
            for m in modules
        },
    }
    return json.dumps(data, indent=2, sort_keys=True) + "\n"
