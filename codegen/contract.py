"""What the generator and the runtime agree on, defined once; no SymPy.

The element options (names, file-name slugs, Gauss points), the module-name pattern, the
versions and the floating-frame mode limit. The runtime never imports this module: it reads
every one of these from ``generated/manifest.json`` (:mod:`.manifest`).
"""

from __future__ import annotations

from dataclasses import dataclass

GENERATOR_VERSION = "0.1.0"
#: Kernel ABI: the argument convention of every generated NumPy function and C symbol.
ABI_VERSION = 1

AXIAL_MODELS = ("green-lagrange", "engineering")
BENDING_MODELS = ("exact", "reissner", "average-strain", "linear")
QUADRATURES = ("full", "reduced")
#: The stress-free reference shape: straight (the kernels of today), or curved (any shape, given
#: per element by its reference coordinates e0; strain and curvature are measured from it).
REFERENCES = ("straight", "curved")
#: Bending models that a curved reference supports (their curvature is pointwise and signed).
CURVED_BENDING = ("exact", "reissner")
#: Bending models whose energy is integrated by Gauss quadrature; the others use the exact
#: element integrals of r'.r' and r''.r''.
POINTWISE_BENDING = ("exact", "reissner")

#: Short names in module file names; the manifest passes them to the runtime.
AXIAL_SLUG = {"green-lagrange": "gl", "engineering": "eng"}
BENDING_SLUG = {
    "exact": "exact",
    "reissner": "reissner",
    "average-strain": "avg",
    "linear": "linear",
}
MODULE_PATTERN = "elastic_{axial}_{bending}_{quadrature}"
#: Appended to the module name of a curved-reference variant, e.g. elastic_gl_exact_full_curved.
CURVED_SUFFIX = "_curved"
#: The Kelvin-Voigt damping kernels of a formulation: a module apart, loaded by damped models only.
DAMPING_PATTERN = "damping_{axial}_{bending}_{quadrature}"
COMMON_MODULE = "element_common"
#: The C engine's file of one variant module.
STEPPER_PATTERN = "stepper_{module}.c"

#: Gauss points per element: (axial, bending). Full integrates the Green-Lagrange axial energy
#: (degree 8 in Y) exactly; reduced uses 3 axial points, the fewest that leave no hourglass mode.
QUADRATURE_POINTS = {"full": (5, 3), "reduced": (3, 3)}
#: Gauss points per element where the runtime reports section fields (strain, curvature, N,
#: M): the 2-point rule, Y = (3 -+ sqrt 3)/6, where a cubic element's curvature, hence M, is
#: superconvergent (Barlow points); the manifest passes their abscissae to the runtime.
FIELD_POINTS = 2

#: Machines on the beams: follower and distributed loads, rigid bodies, servos.
MACHINES_MODULE = "element_machines"
FLOATING_FRAME_MODULE = "floating_frame"
FLOATING_FRAME_VARIANTS = ("linear", "stiffened")
#: Modal kernels of the floating-frame beam exist for 1..MAX_MODES modes.
MAX_MODES = 6


@dataclass(frozen=True, order=True)
class ModelVariant:
    """One element formulation: the key of a generated kernel module."""

    axial: str = "green-lagrange"
    bending: str = "exact"
    quadrature: str = "full"
    reference: str = "straight"

    def __post_init__(self) -> None:
        for value, allowed, key in (
            (self.axial, AXIAL_MODELS, "axial"),
            (self.bending, BENDING_MODELS, "bending"),
            (self.quadrature, QUADRATURES, "quadrature"),
            (self.reference, REFERENCES, "reference"),
        ):
            if value not in allowed:
                raise ValueError(f"unknown {key} model {value!r}; allowed: {', '.join(allowed)}")
        if self.curved and self.bending not in CURVED_BENDING:
            raise ValueError(
                f"a curved reference needs a pointwise bending model ({', '.join(CURVED_BENDING)}), "
                f"not {self.bending!r}"
            )

    @property
    def curved(self) -> bool:
        """True when strain and curvature are measured from a per-element reference shape."""
        return self.reference == "curved"

    @property
    def module_name(self) -> str:
        """File stem of the generated module, e.g. ``elastic_gl_exact_full``."""
        name = MODULE_PATTERN.format(
            axial=AXIAL_SLUG[self.axial],
            bending=BENDING_SLUG[self.bending],
            quadrature=self.quadrature,
        )
        return name + CURVED_SUFFIX if self.curved else name

    @property
    def damping_module_name(self) -> str:
        """File stem of the variant's damping module, e.g. ``damping_gl_exact_full``."""
        return DAMPING_PATTERN.format(
            axial=AXIAL_SLUG[self.axial],
            bending=BENDING_SLUG[self.bending],
            quadrature=self.quadrature,
        )

    @property
    def axial_points(self) -> int:
        """Gauss points of the axial energy."""
        return QUADRATURE_POINTS[self.quadrature][0]

    @property
    def bending_points(self) -> int:
        """Gauss points of a pointwise bending energy."""
        return QUADRATURE_POINTS[self.quadrature][1]

    @property
    def bending_is_pointwise(self) -> bool:
        """True when the bending energy is integrated by Gauss quadrature (exact, reissner)."""
        return self.bending in POINTWISE_BENDING

    def describe(self) -> str:
        """One line for file headers and docs, e.g. ``axial=... (5 axial Gauss points, ...)``."""
        bending_rule = (
            f"{self.bending_points} bending"
            if self.bending_is_pointwise
            else "exact bending integrals"
        )
        reference = " reference=curved" if self.curved else ""
        return (
            f"axial={self.axial} bending={self.bending} quadrature={self.quadrature}{reference} "
            f"({self.axial_points} axial Gauss points, {bending_rule})"
        )
