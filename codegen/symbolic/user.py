"""A user formulation's energies in the generator's measures, lowered to KernelSpecs.

A user's file (loaded and checked by :mod:`codegen.formulation`, documented in
docs/formulations.md) gives the axial and bending energy densities per unit reference length
as SymPy expressions of the measures in :data:`MEASURES` (r' and r'' at a point, the stretch,
the curvatures, the element's mean stretch, the section constants) and of named parameters.
Each density is written once in generic symbols of one point, then substituted at every Gauss
point of its rule; the element force and Jacobian follow from the same staged chain rule, in
the same measures, as the shipped variants (:mod:`.kernels`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import sympy as sp

from ..contract import QUADRATURE_POINTS, QUADRATURES
from ..program import Argument, KernelSpec, ModuleSpec, build_kernel, output_argument
from . import element, kernels, models
from .element import Y

# Generic symbols of one point (r' and r''), of the element (f^2 = int_0^1 r'.r' dY) and of
# the reference shape; the section constants are the kernels' own symbols.
SLOPE = sp.Matrix(sp.symbols("R1x R1y", real=True))
SECOND_DERIVATIVE = sp.Matrix(sp.symbols("R2x R2y", real=True))
MEAN_STRETCH_SQUARED = sp.Symbol("F2", positive=True)
REFERENCE_CURVATURE = Argument(
    "reference_curvature",
    "input",
    (),
    "kappa0",
    "curvature of the stress-free reference shape (1/m)",
)
_LENGTH, _E, _A, _IZZ = (a.symbol for a in kernels.ELASTIC_PARAMETERS)
_G = SLOPE.dot(SLOPE)
_CROSS = models.cross(SLOPE, SECOND_DERIVATIVE)

#: What a formulation may use: m.<name> -> (value, description). Vectors are 2x1 matrices.
MEASURES: dict[str, tuple[Any, str]] = {
    "dr": (SLOPE, "r' = dr/dx at the point, a 2x1 matrix (m.dr[0], m.dr[1])"),
    "ddr": (SECOND_DERIVATIVE, "r'' = d2r/dx2 at the point (1/m), a 2x1 matrix"),
    "stretch_squared": (_G, "r'.r'"),
    "stretch": (sp.sqrt(_G), "|r'|"),
    "green_lagrange": ((_G - 1) / 2, "Green-Lagrange axial strain (r'.r' - 1)/2"),
    "engineering_strain": (sp.sqrt(_G) - 1, "engineering axial strain |r'| - 1"),
    "cross": (_CROSS, "r' x r'' (1/m)"),
    "curvature": (_CROSS / _G ** sp.Rational(3, 2), "exact curvature (r' x r'')/|r'|^3 (1/m)"),
    "curvature_reissner": (_CROSS / _G, "Reissner's curvature (r' x r'')/|r'|^2 (1/m)"),
    "ddr_squared": (SECOND_DERIVATIVE.dot(SECOND_DERIVATIVE), "r''.r'' (1/m^2)"),
    "mean_stretch_squared": (
        MEAN_STRETCH_SQUARED,
        "the element's f^2 = int_0^1 r'.r' dY (exact element integral)",
    ),
    "mean_stretch": (sp.sqrt(MEAN_STRETCH_SQUARED), "the element-average stretch f"),
    "reference_curvature": (
        REFERENCE_CURVATURE.symbol,
        "curvature of the stress-free reference shape (1/m); 0 for the straight elements",
    ),
    "EA": (_E * _A, "axial stiffness (N), from youngs_modulus and area"),
    "EI": (_E * _IZZ, "bending stiffness (N m^2), from youngs_modulus and second_moment"),
    "youngs_modulus": (_E, "Young's modulus (Pa)"),
    "area": (_A, "cross-section area (m^2)"),
    "second_moment": (_IZZ, "second moment of area (m^4)"),
    "length": (_LENGTH, "reference length of the element (m)"),
}


def parameter_symbol(name: str) -> sp.Symbol:
    """The symbol of a user parameter in the generated code."""
    return sp.Symbol(f"p_{name}", real=True)


class Namespace:
    """Read-only attributes for the user's functions: m (the measures) or p (the parameters)."""

    def __init__(self, what: str, values: dict[str, Any], known: str) -> None:
        self.__dict__["_what"] = what
        self.__dict__["_values"] = dict(values)
        self.__dict__["_known"] = known

    def __getattr__(self, name: str) -> Any:
        values = self.__dict__["_values"]
        if name in values:
            return values[name]
        if name.startswith("__"):
            raise AttributeError(name)
        raise AttributeError(
            f"{self.__dict__['_what']} has no {name!r}; {self.__dict__['_known']}: "
            + (", ".join(values) or "none")
        )

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{self.__dict__['_what']} is read-only")

    def __dir__(self) -> list[str]:
        return list(self.__dict__["_values"])


def measures_namespace() -> Namespace:
    """The `m` of a formulation's functions."""
    return Namespace("m", {k: v for k, (v, _) in MEASURES.items()}, "the measures are")


def parameters_namespace(parameters: tuple[str, ...]) -> Namespace:
    """The `p` of a formulation's functions: a symbol per declared parameter."""
    return Namespace("p", {n: parameter_symbol(n) for n in parameters}, "PARAMETERS declares")


def allowed_symbols(parameters: tuple[str, ...]) -> set[sp.Symbol]:
    """The symbols an energy density may contain."""
    symbols: set[sp.Symbol] = {*SLOPE, *SECOND_DERIVATIVE, MEAN_STRETCH_SQUARED}
    symbols |= {REFERENCE_CURVATURE.symbol, _LENGTH, _E, _A, _IZZ}
    return symbols | {parameter_symbol(n) for n in parameters}


@dataclass(frozen=True)
class Densities:
    """A formulation's two energy densities per unit reference length, in the generic symbols
    of one point, with its parameters as (name, unit) in declared order."""

    axial: sp.Expr
    bending: sp.Expr
    parameters: tuple[tuple[str, str], ...]

    @property
    def extra_inputs(self) -> tuple[Argument, ...]:
        """The kernels' extra per-element inputs: the parameters, then the reference curvature
        if a density uses it."""
        extras = [
            Argument(name, "input", (), parameter_symbol(name).name, f"parameter {name} ({unit})")
            for name, unit in self.parameters
        ]
        used = self.axial.free_symbols | self.bending.free_symbols
        if REFERENCE_CURVATURE.symbol in used:
            extras.append(REFERENCE_CURVATURE)
        return tuple(extras)


@dataclass(frozen=True)
class FormulationVariant:
    """What the emitters read of a user formulation's module: its name, header and rules."""

    file_name: str
    digest: str  # sha256 of the file's text
    quadrature: str = "full"

    def __post_init__(self) -> None:
        if self.quadrature not in QUADRATURES:
            allowed = ", ".join(QUADRATURES)
            raise ValueError(f"unknown quadrature {self.quadrature!r}; allowed: {allowed}")

    @property
    def axial(self) -> str:
        return f"user:{self.file_name}"

    @property
    def bending(self) -> str:
        return f"user:{self.file_name}"

    @property
    def curved(self) -> bool:
        """User formulations measure from a straight reference (no curved variant)."""
        return False

    @property
    def module_name(self) -> str:
        """e.g. ``elastic_user_hardening_1a2b3c4d_full``: unique per content and quadrature."""
        stem = self.file_name.rsplit(".", 1)[0].lower()
        slug = re.sub(r"[^a-z0-9]+", "_", stem).strip("_")[:32] or "formulation"
        return f"elastic_user_{slug}_{self.digest[:8]}_{self.quadrature}"

    @property
    def gauss_points(self) -> tuple[int, int]:
        """Gauss points of the axial and of the bending energy."""
        return QUADRATURE_POINTS[self.quadrature]

    def describe(self) -> str:
        axial, bending = self.gauss_points
        return (
            f"user formulation {self.file_name} (sha256 {self.digest[:12]}) "
            f"quadrature={self.quadrature} ({axial} axial Gauss points, {bending} bending)"
        )


# ---------------------------------------------------------------------------------------------
def _components(terms: list[set[int]]) -> tuple[tuple[int, ...], ...]:
    """Connected components of the measures that share a term (the Hessian's blocks)."""
    parent: dict[int, int] = {}

    def root(a: int) -> int:
        while parent.setdefault(a, a) != a:
            a = parent[a]
        return a

    for term in terms:
        first, *rest = sorted(term)
        for b in rest:
            parent[root(b)] = root(first)
    blocks: dict[int, list[int]] = {}
    for a in sorted(parent):
        blocks.setdefault(root(a), []).append(a)
    return tuple(sorted(tuple(b) for b in blocks.values()))


def elastic_energy(densities: Densities, variant: FormulationVariant) -> kernels.ElasticEnergy:
    """The element's axial and bending energy: each density at the Gauss points of its rule."""
    e = kernels.COORDINATES.symbols()
    l = _LENGTH
    definitions, ehat = kernels.scaled_coordinates(e, l)
    measures: list[kernels.Measure] = []
    points: dict[str, tuple[sp.Matrix, sp.Matrix, tuple[int, ...]]] = {}
    mean: list[int] = []  # index of the f^2 measure, once made
    terms: list[set[int]] = []

    def kinematics_at(y: sp.Float) -> tuple[sp.Matrix, sp.Matrix, tuple[int, ...]]:
        key = str(y)
        if key not in points:
            g, first = len(points), len(measures)
            for derivative, stem in ((1, "dr"), (2, "ddr")):
                row = kernels.basis_row(derivative, y)
                for component, axis in enumerate("xy"):
                    definition, measure = kernels.linear_measure(
                        f"{stem}{g}{axis}", row, component, ehat
                    )
                    definitions.append(definition)
                    measures.append(measure)
            m = [ms.symbol for ms in measures[first:]]
            points[key] = (
                sp.Matrix([m[0], m[1]]) / l,
                sp.Matrix([m[2], m[3]]) / l**2,
                tuple(range(first, len(measures))),
            )
        return points[key]

    def mean_stretch_squared() -> sp.Expr:
        if not mean:
            gram, measure = kernels.quadratic_measure(
                "dr_gram", kernels.basis_integral_matrix(1), ehat
            )
            definitions.extend(gram)
            mean.append(len(measures))
            measures.append(measure)
        return measures[mean[0]].symbol / l**2

    def integrated(density: sp.Expr, points_count: int) -> sp.Expr:
        if density == 0:
            return sp.Integer(0)
        rule = element.gauss_rule(points_count)
        total = sp.Integer(0)
        for y, w in zip(rule.points, rule.weights, strict=True):
            p, q, used = kinematics_at(y)
            substitution = dict(zip([*SLOPE, *SECOND_DERIVATIVE], [*p, *q], strict=True))
            term = set(used)
            if MEAN_STRETCH_SQUARED in density.free_symbols:
                substitution[MEAN_STRETCH_SQUARED] = mean_stretch_squared()
                term.add(mean[0])
            terms.append(term)
            total += l * w * density.xreplace(substitution)
        return total

    axial_points, bending_points = variant.gauss_points
    axial = integrated(densities.axial, axial_points)
    bending = integrated(densities.bending, bending_points)
    return kernels.ElasticEnergy(
        tuple(definitions), tuple(measures), _components(terms), axial, bending
    )


def _state_arguments(densities: Densities) -> tuple[Argument, ...]:
    return (kernels.COORDINATES, *kernels.ELASTIC_PARAMETERS, *densities.extra_inputs)


def elastic_force_kernel(densities: Densities, variant: FormulationVariant) -> KernelSpec:
    """Elastic force Q = dU/de and, optionally, its Jacobian dQ/de."""
    energy = elastic_energy(densities, variant)
    return kernels.force_kernel(energy, _state_arguments(densities), variant.describe())


def elastic_energy_kernel(densities: Densities, variant: FormulationVariant) -> KernelSpec:
    """Per-element axial and bending strain energies, with the force kernel's quadrature."""
    energy = elastic_energy(densities, variant)
    return kernels.energy_kernel(energy, _state_arguments(densities), variant.describe())


def section_forces(densities: Densities) -> tuple[sp.Expr, sp.Expr]:
    """(N, M) in the generic symbols: N = dW_axial/d|r'| along r', the force conjugate to the
    stretch, and M = dW_bending/dkappa at fixed r', the moment conjugate to the exact curvature
    (dkappa/dr'' = r'_perp/|r'|^3, so M = |r'| dW/dr''.r'_perp)."""
    stretch = sp.sqrt(_G)
    normal = sum((sp.diff(densities.axial, s) * s for s in SLOPE), sp.Integer(0)) / stretch
    perpendicular = (-SLOPE[1], SLOPE[0])
    moment = stretch * sum(
        (
            sp.diff(densities.bending, s) * c
            for s, c in zip(SECOND_DERIVATIVE, perpendicular, strict=True)
        ),
        sp.Integer(0),
    )
    return normal, moment


def section_kernel(densities: Densities, variant: FormulationVariant) -> KernelSpec:
    """Engineering axial strain, exact curvature, N and M (:func:`section_forces`) at a point."""
    e = kernels.COORDINATES.symbols()
    _, p, q = kernels.point_kinematics(e, _LENGTH)
    substitution = dict(zip([*SLOPE, *SECOND_DERIVATIVE], [*p, *q], strict=True))
    normal, moment = section_forces(densities)
    if MEAN_STRETCH_SQUARED in normal.free_symbols | moment.free_symbols:
        slope = element.shape_matrix(_LENGTH).diff(Y) * sp.Matrix(e) / _LENGTH
        substitution[MEAN_STRETCH_SQUARED] = sp.integrate(sp.expand(slope.dot(slope)), (Y, 0, 1))
    g = p.dot(p)
    values = (
        sp.sqrt(g) - 1,
        models.cross(p, q) / g ** sp.Rational(3, 2),
        normal.xreplace(substitution),
        moment.xreplace(substitution),
    )
    arguments = (
        kernels.COORDINATES,
        kernels.POSITION,
        *kernels.ELASTIC_PARAMETERS,
        *densities.extra_inputs,
        output_argument(
            "section",
            (4,),
            "[engineering strain |r'| - 1, curvature (1/m), N = dW/d|r'| (N), M = dW/dkappa (N m)]",
        ),
    )
    return build_kernel(
        "section_at",
        f"Section quantities at a point; {variant.describe()}. "
        "N and M are the derivatives of the energy densities in the stretch and the exact curvature.",
        arguments,
        {"section": {(i,): v for i, v in enumerate(values)}},
    )


def name_clashes(module: ModuleSpec) -> list[str]:
    """Argument names that are also names of the generated code's locals (a parameter called
    t0, say), including the C engine's packed extra inputs extra0, extra1, ..."""
    standard = {"e", "position", *(a.name for a in kernels.ELASTIC_PARAMETERS)}
    clashes = []
    for kernel in module.kernels:
        extras = sum(a.size for a in kernel.inputs if a.name not in standard)
        locals_ = {f"extra{j}" for j in range(extras)}
        for section in kernel.sections:
            for a in section.assignments:
                locals_ |= {a.target.name} | {s.name for s in a.expr.free_symbols}
        clashes += [a.name for a in kernel.arguments if a.name in locals_]
    return sorted(set(clashes))


def formulation_module(densities: Densities, variant: FormulationVariant) -> ModuleSpec:
    """The elastic kernels of a user formulation, in the order of the shipped variants."""
    return ModuleSpec(
        variant.module_name,
        f"Elastic kernels of the planar ANCF beam element: {variant.describe()}.",
        variant,  # type: ignore[arg-type]  # read like a ModelVariant by the emitters
        (
            elastic_force_kernel(densities, variant),
            elastic_energy_kernel(densities, variant),
            section_kernel(densities, variant),
        ),
    )
