"""Derivation of every element kernel, lowered to :class:`~.program.KernelSpec`.

The elastic force is derived by a staged chain rule. The energy U is written in a few
*measures* of the scaled coordinates ehat (ehat_k = e_k, or l e_k for slopes, so that
r = sum_a N_a(Y) ehat_a with the l-free Hermite basis N): dr/dY and d2r/dY2 at the Gauss
points, or the exact element integrals of r'.r' and r''.r''. Then

    Q_k = s_k sum_j dU/dm_j  dm_j/dehat_k
    J_kl = s_k s_l [ sum_jm d2U/dm_j dm_m  dm_j/dehat_k dm_m/dehat_l + sum_j dU/dm_j d2m_j/dehat_k dehat_l ]

with s_k = 1 or l. Every piece comes from SymPy differentiation; the tests compare the result
with the unstaged formulas of :mod:`.reference`.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..contract import ModelVariant
from ..program import Argument, Assignment, KernelSpec, build_kernel, output_argument
from . import element, models
from .element import N_DOF, Y

# ---------------------------------------------------------------------------------------------
# Arguments shared by the kernels. Each input is an array with one row per element.
COORDINATES = Argument(
    "e", "input", (N_DOF,), "e", "element coordinates [r(0), r'(0), r(l), r'(l)]"
)
VELOCITIES = Argument("ed", "input", (N_DOF,), "ed", "element coordinate velocities")
LENGTH = Argument("length", "input", (), "l", "reference element length (m)")
YOUNGS_MODULUS = Argument("youngs_modulus", "input", (), "E", "Young's modulus (Pa)")
AREA = Argument("area", "input", (), "A", "cross-section area (m^2)")
SECOND_MOMENT = Argument("second_moment", "input", (), "Izz", "second moment of area (m^4)")
DENSITY = Argument("density", "input", (), "rho", "mass density (kg/m^3)")
GRAVITY_X = Argument("gravity_x", "input", (), "g_x", "gravity, x component (m/s^2)")
GRAVITY_Y = Argument("gravity_y", "input", (), "g_y", "gravity, y component (m/s^2)")
POSITION = Argument("position", "input", (), "Y", "point on the element as Y = x/l in [0, 1]")
FORCE_X = Argument("force_x", "input", (), "F_x", "point force, x component (N)")
FORCE_Y = Argument("force_y", "input", (), "F_y", "point force, y component (N)")
MOMENT = Argument("moment", "input", (), "M_z", "concentrated moment, counter-clockwise (N m)")
#: The per-element input of curved-reference variants, after the standard elastic inputs.
REFERENCE = Argument(
    "reference", "input", (N_DOF,), "er", "stress-free reference coordinates e0 of the element"
)

ELASTIC_PARAMETERS = (LENGTH, YOUNGS_MODULUS, AREA, SECOND_MOMENT)
MASS_PARAMETERS = (LENGTH, DENSITY, AREA)


SECTION_QUANTITIES = ("axial_strain", "curvature", "normal_force", "bending_moment")


# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Measure:
    """A scalar of the scaled coordinates, with its gradient and (if not linear) Hessian."""

    symbol: sp.Symbol
    gradient: tuple[sp.Expr, ...]
    hessian: tuple[tuple[sp.Expr, ...], ...] | None = None


def _scaled_coordinates(
    e: tuple[sp.Symbol, ...], length: sp.Symbol, prefix: str = "eh"
) -> tuple[list[Assignment], list]:
    """ehat_k = s_k e_k as definitions (identity for position coordinates)."""
    definitions, ehat = [], []
    for k, ek in enumerate(e):
        scale = element.dof_scale(k, length)
        if scale == 1:
            ehat.append(ek)
        else:
            target = sp.Symbol(f"{prefix}{k}", real=True)
            definitions.append(Assignment(target, scale * ek))
            ehat.append(target)
    return definitions, ehat


def _basis_row(derivative: int, at: sp.Expr) -> list[sp.Expr]:
    """d^n N_a / dY^n at Y = at, for the 4 node functions."""
    return [sp.diff(n, Y, derivative).subs(Y, at) for n in element.hermite_basis()]


def _linear_measure(
    name: str, coefficients: list[sp.Expr], component: int, ehat: list
) -> tuple[Assignment, Measure]:
    """m = sum_a c_a ehat_{2a + component}: a Cartesian component of sum_a c_a r_a."""
    gradient = [sp.Integer(0)] * N_DOF
    for a, c in enumerate(coefficients):
        gradient[2 * a + component] = c
    symbol = sp.Symbol(name, real=True)
    value = sum((g * x for g, x in zip(gradient, ehat, strict=True)), sp.Integer(0))
    return Assignment(symbol, value), Measure(symbol, tuple(gradient))


def _quadratic_measure(
    name: str, matrix: sp.Matrix, ehat: list
) -> tuple[list[Assignment], Measure]:
    """m = ehat^T P ehat with P symmetric numeric; gradient 2 P ehat, Hessian 2 P."""
    definitions, product = [], []
    for k in range(N_DOF):
        target = sp.Symbol(f"{name}_row{k}", real=True)
        definitions.append(Assignment(target, sum(matrix[k, j] * ehat[j] for j in range(N_DOF))))
        product.append(target)
    symbol = sp.Symbol(name, real=True)
    definitions.append(Assignment(symbol, sum(x * p for x, p in zip(ehat, product, strict=True))))
    gradient = tuple(2 * p for p in product)
    hessian = tuple(tuple(2 * matrix[k, j] for j in range(N_DOF)) for k in range(N_DOF))
    return definitions, Measure(symbol, gradient, hessian)


def _basis_integral_matrix(derivative: int) -> sp.Matrix:
    """kron(int_0^1 N^(n) N^(n)T dY, I2): exact Gram matrix of the n-th derivative."""
    basis = [sp.diff(n, Y, derivative) for n in element.hermite_basis()]
    gram = sp.Matrix(4, 4, lambda a, b: sp.integrate(sp.expand(basis[a] * basis[b]), (Y, 0, 1)))
    return sp.Matrix(N_DOF, N_DOF, lambda k, j: gram[k // 2, j // 2] if k % 2 == j % 2 else 0)


@dataclass(frozen=True)
class ElasticEnergy:
    """Element energies written in measures, with the definitions that compute the measures."""

    definitions: tuple[Assignment, ...]
    measures: tuple[Measure, ...]
    groups: tuple[tuple[int, ...], ...]  # measures that share a term (Hessian is block diagonal)
    axial: sp.Expr
    bending: sp.Expr


class _ReferenceAt:
    """The reference's stretch^2 r0'.r0' and curvature at Gauss points, as definitions from the
    REFERENCE input (constants of the element: they take no part in the chain rule)."""

    def __init__(self, variant: ModelVariant, length: sp.Symbol, definitions: list) -> None:
        scaled, self._ehat = _scaled_coordinates(REFERENCE.symbols(), length, prefix="erh")
        definitions.extend(scaled)
        self._variant, self._length, self._definitions = variant, length, definitions
        self._stretch: dict[str, sp.Symbol] = {}
        self._curvature: dict[str, sp.Symbol] = {}

    def _tangents(self, y: sp.Float) -> tuple[sp.Matrix, sp.Matrix]:
        def at(derivative: int) -> sp.Matrix:
            row = _basis_row(derivative, y)
            return sp.Matrix(
                [sum(c * self._ehat[2 * a + i] for a, c in enumerate(row)) for i in range(2)]
            )

        return at(1) / self._length, at(2) / self._length**2

    def stretch_squared(self, y: sp.Float) -> sp.Symbol:
        key = str(y)
        if key not in self._stretch:
            p0, _ = self._tangents(y)
            self._stretch[key] = sp.Symbol(f"g0_{len(self._stretch)}", real=True)
            self._definitions.append(Assignment(self._stretch[key], p0.dot(p0)))
        return self._stretch[key]

    def curvature(self, y: sp.Float) -> sp.Symbol:
        key = str(y)
        if key not in self._curvature:
            p0, q0 = self._tangents(y)
            self._curvature[key] = sp.Symbol(f"k0_{len(self._curvature)}", real=True)
            value = models.pointwise_curvature(self._variant.bending, p0, q0)
            self._definitions.append(Assignment(self._curvature[key], value))
        return self._curvature[key]


def _elastic_inputs(variant: ModelVariant) -> tuple[Argument, ...]:
    """The standard elastic inputs, then the reference of a curved variant."""
    return (*ELASTIC_PARAMETERS, REFERENCE) if variant.curved else ELASTIC_PARAMETERS


def elastic_energy(variant: ModelVariant) -> ElasticEnergy:
    """Axial and bending energy of one element, in the measures of its quadrature."""
    e = COORDINATES.symbols()
    l, E, A, Izz = (a.symbol for a in ELASTIC_PARAMETERS)
    definitions, ehat = _scaled_coordinates(e, l)
    measures: list[Measure] = []
    groups: list[tuple[int, ...]] = []
    points: dict[str, tuple[sp.Matrix, sp.Matrix]] = {}

    def kinematics_at(y: sp.Float) -> tuple[sp.Matrix, sp.Matrix]:
        """r' and r'' at a Gauss point, from measures dr/dY and d2r/dY2 there."""
        key = str(y)
        if key not in points:
            g = len(points)
            first = len(measures)
            for derivative, stem in ((1, "dr"), (2, "ddr")):
                row = _basis_row(derivative, y)
                for component, axis in enumerate("xy"):
                    definition, measure = _linear_measure(f"{stem}{g}{axis}", row, component, ehat)
                    definitions.append(definition)
                    measures.append(measure)
            groups.append(tuple(range(first, len(measures))))
            m = [ms.symbol for ms in measures[first:]]
            points[key] = (sp.Matrix([m[0], m[1]]) / l, sp.Matrix([m[2], m[3]]) / l**2)
        return points[key]

    rule = element.gauss_rule(variant.axial_points)
    axial = sp.Integer(0)
    reference = _ReferenceAt(variant, l, definitions) if variant.curved else None
    for y, w in zip(rule.points, rule.weights, strict=True):
        p, _ = kinematics_at(y)
        if reference is None:
            axial += l * w * models.axial_energy_density(variant.axial, p, E, A)
        else:
            strain = models.relative_axial_strain(variant.axial, p, reference.stretch_squared(y))
            axial += l * w * E * A / 2 * strain**2

    if variant.bending_is_pointwise:
        rule = element.gauss_rule(variant.bending_points)
        bending = sp.Integer(0)
        for y, w in zip(rule.points, rule.weights, strict=True):
            p, q = kinematics_at(y)
            if reference is None:
                density = models.pointwise_bending_energy_density(variant.bending, p, q, E, Izz)
            else:
                density = models.relative_bending_energy_density(
                    variant.bending, p, q, reference.curvature(y), E, Izz
                )
            bending += l * w * density
    else:
        first = len(measures)
        curvature_defs, curvature = _quadratic_measure("ddr_gram", _basis_integral_matrix(2), ehat)
        definitions += curvature_defs
        measures.append(curvature)
        mean_stretch = None
        if variant.bending == "average-strain":
            stretch_defs, stretch = _quadratic_measure("dr_gram", _basis_integral_matrix(1), ehat)
            definitions += stretch_defs
            measures.append(stretch)
            mean_stretch = stretch.symbol / l**2
        groups.append(tuple(range(first, len(measures))))
        bending = models.element_bending_energy(
            variant.bending, mean_stretch, curvature.symbol / l**4, l, E, Izz
        )
    return ElasticEnergy(tuple(definitions), tuple(measures), tuple(groups), axial, bending)


def _chain_rule(
    energy: sp.Expr,
    measures: tuple[Measure, ...],
    groups: tuple[tuple[int, ...], ...],
    length: sp.Symbol,
) -> tuple[list[Assignment], dict, dict]:
    """Force and upper-triangle Jacobian of `energy` in the element coordinates."""
    definitions: list[Assignment] = []
    first: dict[int, sp.Symbol] = {}
    second: dict[tuple[int, int], sp.Symbol] = {}
    for j, m in enumerate(measures):
        derivative = sp.diff(energy, m.symbol)
        if derivative != 0:
            first[j] = sp.Symbol(f"dU_{m.symbol.name}", real=True)
            definitions.append(Assignment(first[j], derivative))
    for group in groups:
        for a in group:
            for b in group:
                if b < a or a not in first:
                    continue
                derivative = sp.diff(energy, measures[a].symbol, measures[b].symbol)
                if derivative != 0:
                    second[(a, b)] = sp.Symbol(
                        f"d2U_{measures[a].symbol.name}_{measures[b].symbol.name}", real=True
                    )
                    definitions.append(Assignment(second[(a, b)], derivative))
    scale = [element.dof_scale(k, length) for k in range(N_DOF)]
    force = {}
    for k in range(N_DOF):
        total = sum((first[j] * measures[j].gradient[k] for j in first), sp.Integer(0))
        force[(k,)] = scale[k] * total
    jacobian = {}
    for k in range(N_DOF):
        for c in range(k, N_DOF):
            total = sp.Integer(0)
            for (a, b), h in second.items():
                ga, gb = measures[a].gradient, measures[b].gradient
                term = ga[k] * gb[c] if a == b else ga[k] * gb[c] + gb[k] * ga[c]
                total += h * term
            for j, d in first.items():
                if measures[j].hessian is not None:
                    total += d * measures[j].hessian[k][c]
            jacobian[(k, c)] = scale[k] * scale[c] * total
    return definitions, force, jacobian


def force_kernel(
    energy: ElasticEnergy, inputs: tuple[Argument, ...], description: str
) -> KernelSpec:
    """Elastic force Q = dU/de and, optionally, its Jacobian dQ/de of an energy in measures;
    inputs: the kernel's inputs, coordinates first (a formulation may add its own)."""
    chain, force, jacobian = _chain_rule(
        energy.axial + energy.bending, energy.measures, energy.groups, LENGTH.symbol
    )
    arguments = (
        *inputs,
        output_argument("force", (N_DOF,), "elastic force dU/de (N, N m)"),
        output_argument("jacobian", (N_DOF, N_DOF), "stiffness dQ/de (symmetric)", optional=True),
    )
    return build_kernel(
        "elastic_force",
        f"Elastic force and optional Jacobian; {description}.",
        arguments,
        {"force": force, "jacobian": jacobian},
        definitions=[*energy.definitions, *chain],
        symmetric=("jacobian",),
    )


def energy_kernel(
    energy: ElasticEnergy, inputs: tuple[Argument, ...], description: str
) -> KernelSpec:
    """Per-element axial and bending strain energies of an energy in measures."""
    arguments = (*inputs, output_argument("energy", (2,), "[axial, bending] strain energy (J)"))
    return build_kernel(
        "elastic_energy",
        f"Axial and bending strain energy; {description}.",
        arguments,
        {"energy": {(0,): energy.axial, (1,): energy.bending}},
        definitions=energy.definitions,
    )


def elastic_force_kernel(variant: ModelVariant) -> KernelSpec:
    """Elastic force Q = dU/de and, optionally, its Jacobian dQ/de."""
    inputs = (COORDINATES, *_elastic_inputs(variant))
    return force_kernel(elastic_energy(variant), inputs, variant.describe())


def elastic_energy_kernel(variant: ModelVariant) -> KernelSpec:
    """Per-element axial and bending strain energies, with the force kernel's quadrature."""
    inputs = (COORDINATES, *_elastic_inputs(variant))
    return energy_kernel(elastic_energy(variant), inputs, variant.describe())


def _point_kinematics(
    e: tuple[sp.Symbol, ...], length: sp.Symbol
) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """r, r' and r'' at the symbolic point Y, straight from S(Y)."""
    s = element.shape_matrix(length)
    ev = sp.Matrix(e)
    return s * ev, s.diff(Y) * ev / length, s.diff(Y, 2) * ev / length**2


def section_kernel(variant: ModelVariant) -> KernelSpec:
    """Axial strain, curvature and the section forces N and M at a point of the element."""
    e = COORDINATES.symbols()
    l, E, A, Izz = (a.symbol for a in ELASTIC_PARAMETERS)
    _, p, q = _point_kinematics(e, l)
    strain = models.axial_strain(variant.axial, p)
    moment_curvature = None
    if variant.curved:  # strain and moment from the reference; curvature is the current one
        _, p0, q0 = _point_kinematics(REFERENCE.symbols(), l)
        strain = models.relative_axial_strain(variant.axial, p, p0.dot(p0))
        curvature = models.pointwise_curvature(variant.bending, p, q)
        moment_curvature = curvature - models.pointwise_curvature(variant.bending, p0, q0)
    elif variant.bending_is_pointwise:
        curvature = models.pointwise_curvature(variant.bending, p, q)
    else:
        stretch = (
            sp.Matrix(e).T * element.shape_matrix(l).diff(Y).T * element.shape_matrix(l).diff(Y)
        )
        stretch = stretch * sp.Matrix(e) / l**2
        mean_stretch = sp.integrate(sp.expand(stretch[0, 0]), (Y, 0, 1))
        curvature = models.element_curvature(variant.bending, p, q, mean_stretch)
    bent = curvature if moment_curvature is None else moment_curvature
    values = (strain, curvature, E * A * strain, E * Izz * bent)
    arguments = (
        COORDINATES,
        POSITION,
        *_elastic_inputs(variant),
        output_argument(
            "section",
            (4,),
            "[axial strain, curvature (1/m), normal force N (N), bending moment M (N m)]",
        ),
    )
    moment = "M = EI (kappa - kappa0)" if variant.curved else "M = EI kappa"
    return build_kernel(
        "section_at",
        f"Section quantities at a point; {variant.describe()}. N = EA eps, {moment}.",
        arguments,
        {"section": {(i,): v for i, v in enumerate(values)}},
    )


def variant_kernels(variant: ModelVariant) -> tuple[KernelSpec, ...]:
    """The kernels of one formulation module: elastic force, energy, section quantities."""
    return (elastic_force_kernel(variant), elastic_energy_kernel(variant), section_kernel(variant))


# ---------------------------------------------------------------------------------------------
# Kernels shared by every formulation.
def mass_matrix_kernel() -> KernelSpec:
    """The exact constant mass matrix of the element."""
    l, rho, A = (a.symbol for a in MASS_PARAMETERS)
    mass = element.mass_matrix_exact(l, rho, A)
    return build_kernel(
        "mass_matrix",
        "Constant element mass matrix rho A l int_0^1 S^T S dY, integrated exactly.",
        (
            *MASS_PARAMETERS,
            output_argument("mass", (N_DOF, N_DOF), "element mass matrix (kg, kg m, kg m^2)"),
        ),
        {"mass": {(k, j): mass[k, j] for k in range(N_DOF) for j in range(k, N_DOF)}},
        symmetric=("mass",),
    )


def _gravity_arguments() -> tuple[Argument, ...]:
    return (*MASS_PARAMETERS, GRAVITY_X, GRAVITY_Y)


def gravity_force_kernel() -> KernelSpec:
    """The generalized gravity force (exact integral)."""
    l, rho, A = (a.symbol for a in MASS_PARAMETERS)
    g = sp.Matrix([GRAVITY_X.symbol, GRAVITY_Y.symbol])
    integral = element.shape_matrix(l).applyfunc(lambda f: sp.integrate(f, (Y, 0, 1)))
    force = rho * A * l * integral.T * g
    return build_kernel(
        "gravity_force",
        "Generalized gravity force rho A l int_0^1 S^T g dY.",
        (*_gravity_arguments(), output_argument("force", (N_DOF,), "generalized gravity force")),
        {"force": {(k,): force[k] for k in range(N_DOF)}},
    )


def gravity_energy_kernel() -> KernelSpec:
    """The potential energy of gravity."""
    l, rho, A = (a.symbol for a in MASS_PARAMETERS)
    g = sp.Matrix([GRAVITY_X.symbol, GRAVITY_Y.symbol])
    integral = element.shape_matrix(l).applyfunc(lambda f: sp.integrate(f, (Y, 0, 1)))
    energy = -rho * A * l * (g.T * integral * sp.Matrix(COORDINATES.symbols()))[0, 0]
    return build_kernel(
        "gravity_energy",
        "Gravity potential U_g = -int rho A g.r dx, zero at the height of the origin.",
        (
            COORDINATES,
            *_gravity_arguments(),
            output_argument("energy", (), "gravity potential (J)"),
        ),
        {"energy": {(): energy}},
    )


def kinetic_energy_kernel() -> KernelSpec:
    """The kinetic energy from the element velocities."""
    l, rho, A = (a.symbol for a in MASS_PARAMETERS)
    mass = element.mass_matrix_exact(l, rho, A)
    ed = sp.Matrix(VELOCITIES.symbols())
    energy = sp.expand((ed.T * mass * ed)[0, 0] / 2)
    return build_kernel(
        "kinetic_energy",
        "Kinetic energy 1/2 ed^T M ed.",
        (VELOCITIES, *MASS_PARAMETERS, output_argument("energy", (), "kinetic energy (J)")),
        {"energy": {(): energy}},
    )


def point_state_kernel() -> KernelSpec:
    """Position and slope r' at a point Y of the element (their rates from the velocities)."""
    l = LENGTH.symbol
    r, p, _ = _point_kinematics(COORDINATES.symbols(), l)
    return build_kernel(
        "point_state",
        "Position r = S(Y) e and slope r' at a point (pass velocities for their rates).",
        (COORDINATES, POSITION, LENGTH, output_argument("state", (4,), "[x, y, dx/ds, dy/ds]")),
        {"state": {(0,): r[0], (1,): r[1], (2,): p[0], (3,): p[1]}},
    )


def point_force_kernel() -> KernelSpec:
    """The generalized force of a point force."""
    l = LENGTH.symbol
    force = element.shape_matrix(l).T * sp.Matrix([FORCE_X.symbol, FORCE_Y.symbol])
    return build_kernel(
        "point_force",
        "Generalized force S(Y)^T F of a point force at Y.",
        (
            POSITION,
            LENGTH,
            FORCE_X,
            FORCE_Y,
            output_argument("force", (N_DOF,), "generalized force"),
        ),
        {"force": {(k,): force[k] for k in range(N_DOF)}},
    )


def point_moment_kernel() -> KernelSpec:
    """Moment M at Y: Q = M dtheta/de with dtheta = (r' x dr')/|r'|^2, and dQ/de."""
    e = COORDINATES.symbols()
    l, M = LENGTH.symbol, MOMENT.symbol
    definitions, ehat = _scaled_coordinates(e, l)
    measures = []
    for component, axis in enumerate("xy"):
        definition, measure = _linear_measure(f"dr{axis}", _basis_row(1, Y), component, ehat)
        definitions.append(definition)
        measures.append(measure)
    potential = M * sp.atan2(measures[1].symbol, measures[0].symbol)
    chain, force, jacobian = _chain_rule(potential, tuple(measures), ((0, 1),), l)
    arguments = (
        COORDINATES,
        POSITION,
        LENGTH,
        MOMENT,
        output_argument("force", (N_DOF,), "generalized force of the moment"),
        output_argument("jacobian", (N_DOF, N_DOF), "d force / d e (symmetric)", optional=True),
    )
    return build_kernel(
        "point_moment",
        "Generalized force of a concentrated moment, M d(theta)/de, and its Jacobian.",
        arguments,
        {"force": force, "jacobian": jacobian},
        definitions=[*definitions, *chain],
        symmetric=("jacobian",),
    )


def common_kernels() -> tuple[KernelSpec, ...]:
    """The kernels of the formulation-independent module, in file order."""
    return (
        mass_matrix_kernel(),
        gravity_force_kernel(),
        gravity_energy_kernel(),
        kinetic_energy_kernel(),
        point_state_kernel(),
        point_force_kernel(),
        point_moment_kernel(),
    )


# ---------------------------------------------------------------------------------------------
# The staged chain rule's building blocks, for the derivations of other modules
# (symbolic/user.py: a user formulation's energies in the same measures).
scaled_coordinates = _scaled_coordinates
basis_row = _basis_row
linear_measure = _linear_measure
quadratic_measure = _quadratic_measure
basis_integral_matrix = _basis_integral_matrix
point_kinematics = _point_kinematics
