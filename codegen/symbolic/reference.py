"""Un-staged reference formulas, built straight from S(Y) in the element coordinates e.

The generated kernels use a staged chain rule in scaled coordinates; the tests compare them
with these plain expressions (lambdified without simplification) and with their SymPy
derivatives.
"""

from __future__ import annotations

import sympy as sp

from ..contract import ModelVariant
from . import element, models
from .element import Y

COORDINATES = sp.symbols("e0:8", real=True)
LENGTH, YOUNGS_MODULUS, AREA, SECOND_MOMENT = sp.symbols("l E A Izz", positive=True)
PARAMETERS = (LENGTH, YOUNGS_MODULUS, AREA, SECOND_MOMENT)
#: the stress-free reference coordinates e0 of a curved variant's element
REFERENCE_COORDINATES = sp.symbols("r0:8", real=True)


def _tangents(at: sp.Expr, coordinates=COORDINATES) -> tuple[sp.Matrix, sp.Matrix]:
    s = element.shape_matrix(LENGTH)
    e = sp.Matrix(coordinates)
    return (s.diff(Y) * e / LENGTH).subs(Y, at), (s.diff(Y, 2) * e / LENGTH**2).subs(Y, at)


def _axial_density(variant: ModelVariant, at: sp.Expr) -> sp.Expr:
    _, E, A, _ = PARAMETERS
    p = _tangents(at)[0]
    if not variant.curved:
        return models.axial_energy_density(variant.axial, p, E, A)
    p0 = _tangents(at, REFERENCE_COORDINATES)[0]
    return E * A / 2 * models.relative_axial_strain(variant.axial, p, p0.dot(p0)) ** 2


def _bending_density(variant: ModelVariant, at: sp.Expr) -> sp.Expr:
    _, E, _, Izz = PARAMETERS
    if not variant.curved:
        return models.pointwise_bending_energy_density(variant.bending, *_tangents(at), E, Izz)
    kappa0 = models.pointwise_curvature(variant.bending, *_tangents(at, REFERENCE_COORDINATES))
    return models.relative_bending_energy_density(variant.bending, *_tangents(at), kappa0, E, Izz)


def strain_energies(variant: ModelVariant) -> tuple[sp.Expr, sp.Expr]:
    """(axial, bending) element energy as plain expressions of e and the parameters (and of
    the reference coordinates REFERENCE_COORDINATES of a curved variant)."""
    l, E, _, Izz = PARAMETERS
    rule = element.gauss_rule(variant.axial_points)
    axial = sum(
        l * w * _axial_density(variant, y) for y, w in zip(rule.points, rule.weights, strict=True)
    )
    if variant.bending_is_pointwise:
        rule = element.gauss_rule(variant.bending_points)
        bending = sum(
            l * w * _bending_density(variant, y)
            for y, w in zip(rule.points, rule.weights, strict=True)
        )
    else:
        p, q = _tangents(Y)
        mean_stretch = sp.integrate(sp.expand(p.dot(p)), (Y, 0, 1))
        curvature_integral = sp.integrate(sp.expand(q.dot(q)), (Y, 0, 1))
        bending = models.element_bending_energy(
            variant.bending, mean_stretch, curvature_integral, l, E, Izz
        )
    return axial, bending


def elastic_force_and_jacobian(variant: ModelVariant) -> tuple[sp.Matrix, sp.Matrix]:
    """Q = dU/de and dQ/de by plain SymPy differentiation of the energy."""
    axial, bending = strain_energies(variant)
    energy = axial + bending
    force = sp.Matrix([sp.diff(energy, ek) for ek in COORDINATES])
    jacobian = force.jacobian(COORDINATES)
    return force, jacobian


def section_quantities(variant: ModelVariant) -> tuple[sp.Expr, ...]:
    """(axial strain, curvature, N, M) at the symbolic point Y, straight from S(Y)."""
    _, E, A, Izz = PARAMETERS
    p, q = _tangents(Y)
    strain = models.axial_strain(variant.axial, p)
    if variant.curved:
        p0, q0 = _tangents(Y, REFERENCE_COORDINATES)
        strain = models.relative_axial_strain(variant.axial, p, p0.dot(p0))
        curvature = models.pointwise_curvature(variant.bending, p, q)
        kappa0 = models.pointwise_curvature(variant.bending, p0, q0)
        return strain, curvature, E * A * strain, E * Izz * (curvature - kappa0)
    if variant.bending_is_pointwise:
        curvature = models.pointwise_curvature(variant.bending, p, q)
    else:
        mean_stretch = sp.integrate(sp.expand(p.dot(p)), (Y, 0, 1))
        curvature = models.element_curvature(variant.bending, p, q, mean_stretch)
    return strain, curvature, E * A * strain, E * Izz * curvature


def moment_potential() -> sp.Expr:
    """M theta(Y) with theta the angle of r'(Y); its gradient is the moment's generalized force."""
    p, _ = _tangents(Y)
    return sp.Symbol("M_z", real=True) * sp.atan2(p[1], p[0])
