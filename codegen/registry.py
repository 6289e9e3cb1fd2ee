"""The one registry of kernel modules: it feeds the generator, the tests and the docs."""

from __future__ import annotations

from .contract import (
    AXIAL_MODELS,
    BENDING_MODELS,
    COMMON_MODULE,
    FLOATING_FRAME_MODULE,
    MACHINES_MODULE,
    MAX_MODES,
    QUADRATURES,
    ModelVariant,
)
from .program import ModuleSpec
from .symbolic import damping, floating_frame_kernels, kernels, machines

#: Variants shipped in generated/. The others are generated on demand into the kernel cache.
STANDARD_VARIANTS: tuple[ModelVariant, ...] = (
    ModelVariant("green-lagrange", "exact", "full"),  # the default (Chrono's)
    ModelVariant("green-lagrange", "exact", "reduced"),
    ModelVariant("green-lagrange", "average-strain", "full"),  # the paper's
    ModelVariant("green-lagrange", "average-strain", "reduced"),
    ModelVariant("engineering", "reissner", "full"),  # Exudyn's
    ModelVariant("engineering", "reissner", "reduced"),
    ModelVariant("green-lagrange", "linear", "full"),  # Berzeri & Shabana's simplest
)
#: Curved-reference variants shipped in generated/ (the default formulation, full and reduced):
#: beams with an arc reference shape use them; straight beams never do.
CURVED_VARIANTS: tuple[ModelVariant, ...] = (
    ModelVariant("green-lagrange", "exact", "full", "curved"),
    ModelVariant("green-lagrange", "exact", "reduced", "curved"),
)


def all_variants() -> tuple[ModelVariant, ...]:
    """Every combination of the element options."""
    return tuple(
        ModelVariant(a, b, q) for a in AXIAL_MODELS for b in BENDING_MODELS for q in QUADRATURES
    )


def common_module() -> ModuleSpec:
    """The formulation-independent kernels of the ANCF element."""
    return ModuleSpec(
        COMMON_MODULE,
        "Formulation-independent kernels of the planar ANCF beam element: mass, gravity, loads, kinematics.",
        None,
        kernels.common_kernels(),
    )


def variant_module(variant: ModelVariant) -> ModuleSpec:
    """The elastic kernels of one formulation."""
    return ModuleSpec(
        variant.module_name,
        f"Elastic kernels of the planar ANCF beam element: {variant.describe()}.",
        variant,
        kernels.variant_kernels(variant),
    )


def damping_module(variant: ModelVariant) -> ModuleSpec:
    """The Kelvin-Voigt damping force of one formulation (loaded by damped models only)."""
    return ModuleSpec(
        variant.damping_module_name,
        f"Kelvin-Voigt damping of the planar ANCF beam element: {variant.describe()}.",
        None,
        (damping.damping_force_kernel(variant),),
    )


def machines_module() -> ModuleSpec:
    """Follower and distributed loads, rigid bodies and servos on the beams."""
    return ModuleSpec(
        MACHINES_MODULE,
        "Machines on planar ANCF beams: follower and distributed loads, rigid bodies at a beam "
        "point, servos on slope angles; forces with their Jacobians.",
        None,
        machines.kernels(),
    )


def floating_frame_module() -> ModuleSpec:
    """The floating-frame beam (both variants, 1..MAX_MODES modes)."""
    return ModuleSpec(
        FLOATING_FRAME_MODULE,
        "Floating-frame (hybrid coordinate) planar beam: element invariants of the linear and "
        f"stiffened models, their map to ANCF coordinates, and modal equations for 1..{MAX_MODES} modes.",
        None,
        floating_frame_kernels.kernels(),
    )


def standard_modules() -> list[ModuleSpec]:
    """The committed set of generated/, in file order."""
    return [
        common_module(),
        *(variant_module(v) for v in STANDARD_VARIANTS),
        *(variant_module(v) for v in CURVED_VARIANTS),
        floating_frame_module(),
        *(damping_module(v) for v in STANDARD_VARIANTS),
        machines_module(),
    ]
