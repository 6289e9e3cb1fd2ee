"""Kelvin-Voigt material damping of one formulation: the damping force and its Jacobians.

The stresses get a term proportional to the rates of the strain measures, N = EA (eps +
tau_a eps') and M = EI (kappa + tau_b kappa'). The damping force is the derivative of the
dissipation function in the element velocities,

    D = int EA tau_a eps'^2 / 2 + EI tau_b kappa'^2 / 2 dx,    Q_d = dD/de',

integrated with the formulation's own Gauss rules: the axial strain of the formulation at its
axial points, and the pointwise curvature kappa = (r' x r'')/|r'|^3 at its bending points
(`reissner`: /|r'|^2). The element-level bending models (`average-strain`, `linear`) have no
pointwise curvature of their own; they damp the exact curvature at their bending points,
whose rate vanishes under a rigid rotation (objective), as theirs does not. Linearized about a
straight beam every variant gives the damping matrix tau_b K_bending + tau_a K_axial, so a
bending mode of angular frequency omega has the damping ratio tau_b omega / 2.
"""

from __future__ import annotations

import sympy as sp

from ..contract import ModelVariant
from ..program import Argument, KernelSpec, build_kernel, output_argument
from . import element, models, staging
from .element import N_DOF
from .kernels import COORDINATES, ELASTIC_PARAMETERS, VELOCITIES

AXIAL_TIME = Argument("axial_time", "input", (), "tau_a", "axial retardation time (s)")
BENDING_TIME = Argument("bending_time", "input", (), "tau_b", "bending retardation time (s)")


def _curvature(variant: ModelVariant, p: sp.Matrix, q: sp.Matrix) -> sp.Expr:
    bending = variant.bending if variant.bending_is_pointwise else "exact"
    return models.pointwise_curvature(bending, p, q)


def damping_force_kernel(variant: ModelVariant) -> KernelSpec:
    """Damping force dD/de' with the optional Jacobians dQ/de' (symmetric) and dQ/de."""
    l, E, A, Izz = (a.symbol for a in ELASTIC_PARAMETERS)
    definitions, measures = [], []
    points: dict[str, list[staging.LinearMeasure]] = {}

    def kinematics_at(y: sp.Float) -> list[staging.LinearMeasure]:
        key = str(y)
        if key not in points:
            _, slopes = staging.shape_rows(l, y)
            rows = slopes + staging.curvature_rows(l, y)
            defs, m = staging.measures(
                f"k{len(points)}_", rows, COORDINATES.symbols(), VELOCITIES.symbols()
            )
            definitions.extend(defs)
            measures.extend(m)
            points[key] = m
        return points[key]

    dissipation_coefficients: dict[sp.Symbol, sp.Expr] = {}

    def add(point: list[staging.LinearMeasure], strain: sp.Expr, modulus: sp.Expr) -> None:
        """modulus strain' d strain/dm_j for the measures of one point."""
        rate = staging.rate_of(strain, point)
        for mj in point:
            term = modulus * rate * sp.diff(strain, mj.value)
            if term != 0:
                dissipation_coefficients[mj.value] = (
                    dissipation_coefficients.get(mj.value, sp.Integer(0)) + term
                )

    rule = element.gauss_rule(variant.axial_points)
    for y, w in zip(rule.points, rule.weights, strict=True):
        m = kinematics_at(y)
        p = sp.Matrix([m[0].value, m[1].value])
        add(m, models.axial_strain(variant.axial, p), l * w * E * A * AXIAL_TIME.symbol)
    rule = element.gauss_rule(variant.bending_points)
    for y, w in zip(rule.points, rule.weights, strict=True):
        m = kinematics_at(y)
        p, q = sp.Matrix([m[0].value, m[1].value]), sp.Matrix([m[2].value, m[3].value])
        add(m, _curvature(variant, p, q), l * w * E * Izz * BENDING_TIME.symbol)
    coefficients = [dissipation_coefficients.get(m.value, sp.Integer(0)) for m in measures]
    arguments = (
        COORDINATES,
        VELOCITIES,
        *ELASTIC_PARAMETERS,
        AXIAL_TIME,
        BENDING_TIME,
        output_argument("force", (N_DOF,), "damping force dD/ded (N, N m)"),
        output_argument(
            "velocity_jacobian", (N_DOF, N_DOF), "d force / d ed (symmetric)", optional=True
        ),
        output_argument("jacobian", (N_DOF, N_DOF), "d force / d e", optional=True),
    )
    return build_kernel(
        "damping_force",
        f"Kelvin-Voigt damping force and optional Jacobians; {variant.describe()}.",
        arguments,
        {
            "force": staging.generalized_force(coefficients, measures),
            "velocity_jacobian": staging.jacobian(coefficients, measures, "rate", symmetric=True),
            "jacobian": staging.jacobian(coefficients, measures, "value"),
        },
        definitions=definitions,
        symmetric=("velocity_jacobian",),
    )
