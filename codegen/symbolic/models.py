"""The math of the model choices: axial strain measures and bending models.

Each choice is a pointwise energy density in the local kinematics p = r' and q = r''
(per unit reference length), except the element-level bending models `average-strain` and
`linear`, which are written in the exact element integrals of r'.r' and r''.r''. The
options themselves (names, slugs, Gauss points, ModelVariant) are in :mod:`codegen.contract`.
"""

from __future__ import annotations

import sympy as sp


def cross(p: sp.Matrix, q: sp.Matrix) -> sp.Expr:
    """Scalar planar cross product p x q."""
    return p[0] * q[1] - p[1] * q[0]


def axial_strain(axial: str, p: sp.Matrix) -> sp.Expr:
    """Axial strain of the centre line from the tangent p = r'."""
    stretch_squared = p.dot(p)
    if axial == "green-lagrange":
        return (stretch_squared - 1) / 2
    if axial == "engineering":
        return sp.sqrt(stretch_squared) - 1
    raise ValueError(axial)


def axial_energy_density(
    axial: str, p: sp.Matrix, youngs_modulus: sp.Expr, area: sp.Expr
) -> sp.Expr:
    """EA/2 eps^2 per unit reference length."""
    return youngs_modulus * area / 2 * axial_strain(axial, p) ** 2


def pointwise_curvature(bending: str, p: sp.Matrix, q: sp.Matrix) -> sp.Expr:
    """Signed curvature from the local kinematics, for the pointwise bending models."""
    if bending == "exact":
        return cross(p, q) / p.dot(p) ** sp.Rational(3, 2)
    if bending == "reissner":
        return cross(p, q) / p.dot(p)
    raise ValueError(f"{bending} is not a pointwise bending model")


def pointwise_bending_energy_density(
    bending: str, p: sp.Matrix, q: sp.Matrix, youngs_modulus: sp.Expr, second_moment: sp.Expr
) -> sp.Expr:
    """EI/2 kappa^2 per unit reference length; kappa^2 is written without a square root."""
    c = cross(p, q)
    g = p.dot(p)
    if bending == "exact":
        kappa_squared = c**2 / g**3
    elif bending == "reissner":
        kappa_squared = c**2 / g**2
    else:
        raise ValueError(f"{bending} is not a pointwise bending model")
    return youngs_modulus * second_moment / 2 * kappa_squared


def element_bending_energy(
    bending: str,
    mean_stretch_squared: sp.Expr,
    curvature_integral: sp.Expr,
    length: sp.Expr,
    youngs_modulus: sp.Expr,
    second_moment: sp.Expr,
) -> sp.Expr:
    """Element bending energy of the element-level models.

    mean_stretch_squared is f^2 = int_0^1 r'.r' dY and curvature_integral is int_0^1 r''.r'' dY.
    `average-strain` is the paper's eq. (3) with 1/f^2 (ERRATA): U = EI l/2 int r''.r'' dY / f^4.
    `linear` is U = EI l/2 int r''.r'' dY, the constant bending stiffness.
    """
    if bending == "average-strain":
        return (
            youngs_modulus
            * second_moment
            * length
            / 2
            * curvature_integral
            / mean_stretch_squared**2
        )
    if bending == "linear":
        return youngs_modulus * second_moment * length / 2 * curvature_integral
    raise ValueError(f"{bending} is not an element-level bending model")


def element_curvature(
    bending: str, p: sp.Matrix, q: sp.Matrix, mean_stretch_squared: sp.Expr
) -> sp.Expr:
    """Signed curvature at a point, consistent with the element-level energies (kappa^2 as used)."""
    magnitude = sp.sqrt(q.dot(q))
    if bending == "average-strain":
        magnitude = magnitude / mean_stretch_squared
    elif bending != "linear":
        raise ValueError(bending)
    return sp.sign(cross(p, q)) * magnitude


# ---------------------------------------------------------------------------------------------
# A curved (or any pre-deformed) stress-free reference: strain and curvature are measured from
# the reference's own, at the same point of the element.
def relative_axial_strain(axial: str, p: sp.Matrix, reference_stretch_squared: sp.Expr) -> sp.Expr:
    """Axial strain of the tangent p = r' from a reference tangent with r0'.r0' = g0 (1 when the
    reference is parametrized by its arc length): (g - g0)/(2 g0) or sqrt(g/g0) - 1."""
    g0 = reference_stretch_squared
    stretch_squared = p.dot(p)
    if axial == "green-lagrange":
        return (stretch_squared - g0) / (2 * g0)
    if axial == "engineering":
        return sp.sqrt(stretch_squared / g0) - 1
    raise ValueError(axial)


def relative_bending_energy_density(
    bending: str,
    p: sp.Matrix,
    q: sp.Matrix,
    reference_curvature: sp.Expr,
    youngs_modulus: sp.Expr,
    second_moment: sp.Expr,
) -> sp.Expr:
    """EI/2 (kappa - kappa0)^2 per unit reference length, kappa0 the reference's curvature."""
    kappa = pointwise_curvature(bending, p, q)
    return youngs_modulus * second_moment / 2 * (kappa - reference_curvature) ** 2
