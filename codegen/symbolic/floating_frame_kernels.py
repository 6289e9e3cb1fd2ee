"""Kernels of the floating-frame beam, from the model of :mod:`.floating_frame`.

The element invariant matrices of one Hermite element, the map of a node to absolute nodal
coordinates (results, probes and plots reuse the ANCF machinery), and the modal layer: the
runtime reduces the assembled FE beam to n clamped-free mass-normalized modes, and Lagrange's
equations of the invariant form in x = [theta, q_1..q_n] are derived here, the mass matrix
[[J(q), c^T], [c, I]] inverted in closed form (Schur complement of the identity).

The kernels never see theta itself, only the frame direction [cos theta, sin theta]; derivatives
in theta use d/dtheta = -sin d/dcos + cos d/dsin.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

from ..contract import MAX_MODES
from ..program import Argument, Assignment, KernelSpec, build_kernel, output_argument
from .floating_frame import (
    ELEMENT_DOFS,
    ELEMENT_INPUTS,
    ROTATE_90,
    VARIANTS,
    Invariants,
    axial_displacement_rate,
    check_element_invariants,
    element_invariants,
    invariant_energies,
    quadratic_form,
)


def _upper(matrix: sp.Matrix) -> dict[tuple[int, int], sp.Expr]:
    n = matrix.shape[0]
    return {(i, j): matrix[i, j] for i in range(n) for j in range(i, n)}


def _vector(vector: sp.Matrix) -> dict[tuple[int], sp.Expr]:
    return {(i,): vector[i] for i in range(vector.shape[0])}


def element_kernel(variant: str) -> KernelSpec:
    """Invariant matrices of one Hermite element of the `variant` model."""
    check_element_invariants(variant)
    inv = element_invariants(variant)
    d = ELEMENT_DOFS
    square = (d, d)
    arguments = (
        *ELEMENT_INPUTS,
        output_argument("mass", square, "transverse mass int rho A N N^T dx (symmetric)"),
        output_argument("stiffness", square, "bending stiffness int EI N'' N''^T dx (symmetric)"),
        output_argument("spin", square, "spin stiffness: theta'^2 spin adds to the stiffness"),
        output_argument(
            "gravity_stiffness", square, "gamma_1 gravity_stiffness adds to the stiffness"
        ),
        output_argument("foreshortening", square, "u(end) - u(start) = -1/2 a^T foreshortening a"),
        output_argument("coupling", (d,), "rotation coupling int rho A x N dx"),
        output_argument("gravity_modes", (d,), "transverse gravity load int rho A N dx"),
        output_argument(
            "rigid", (3,), "[mass, first moment int rho A x dx, polar moment int rho A x^2 dx]"
        ),
    )
    outputs = {
        "mass": _upper(inv.mass),
        "stiffness": _upper(inv.stiffness),
        "spin": _upper(inv.spin),
        "gravity_stiffness": _upper(inv.gravity_stiffness),
        "foreshortening": _upper(inv.foreshortening),
        "coupling": _vector(inv.coupling),
        "gravity_modes": _vector(inv.gravity_modes),
        "rigid": {(0,): inv.mass_total, (1,): inv.first_moment, (2,): inv.polar},
    }
    return build_kernel(
        f"element_{variant}",
        f"Element invariants of the {variant} floating-frame beam (Hermite cubic w, exact integrals).",
        arguments,
        outputs,
        symmetric=("mass", "stiffness", "spin", "gravity_stiffness", "foreshortening"),
    )


# ---------------------------------------------------------------------------------------------
# Map to absolute nodal coordinates (results, probes, plots reuse the ANCF machinery).
FRAME = Argument("frame", "input", (5,), "f", "[cos theta, sin theta, theta', X0, Y0]")
NODE = Argument("node", "input", (4,), "nd", "[s, u, w, w'] of a node in the frame")
NODE_RATE = Argument("node_rate", "input", (3,), "nr", "[du/dt, dw/dt, dw'/dt]")


def absolute_node_kernel(variant: str) -> KernelSpec:
    """ANCF nodal coordinates [r, r'] and their rates of a node of the floating-frame beam."""
    cos, sin, omega, x0, y0 = FRAME.symbols()
    s, u, w, slope = NODE.symbols()
    u_rate, w_rate, slope_rate = NODE_RATE.symbols()
    rotation = sp.Matrix([[cos, -sin], [sin, cos]])
    axial_rate = axial_displacement_rate(variant, slope)
    if variant == "linear":
        u, u_rate = sp.Integer(0), sp.Integer(0)
    rho = sp.Matrix([s + u, w])
    tangent = sp.Matrix([1 + axial_rate, slope])
    rho_rate = sp.Matrix([u_rate, w_rate])
    tangent_rate = sp.Matrix([sp.diff(axial_rate, slope) * slope_rate, slope_rate])
    r = sp.Matrix([x0, y0]) + rotation * rho
    r_rate = rotation * (omega * ROTATE_90 * rho + rho_rate)
    t_rate = rotation * (omega * ROTATE_90 * tangent + tangent_rate)
    t = rotation * tangent
    arguments = (
        FRAME,
        NODE,
        NODE_RATE,
        output_argument("coordinates", (4,), "ANCF nodal coordinates [x, y, dx/ds, dy/ds]"),
        output_argument("rates", (4,), "their time derivatives"),
    )
    return build_kernel(
        f"absolute_node_{variant}",
        f"Absolute nodal coordinates of a node of the {variant} floating-frame beam.",
        arguments,
        {
            "coordinates": {(0,): r[0], (1,): r[1], (2,): t[0], (3,): t[1]},
            "rates": {(0,): r_rate[0], (1,): r_rate[1], (2,): t_rate[0], (3,): t_rate[1]},
        },
    )


# ---------------------------------------------------------------------------------------------
# Modal layer: Lagrange's equations in x = [theta, q_1..q_n].
@dataclass(frozen=True)
class ModalArguments:
    """Kernel arguments of the n-mode model (each one row per sample)."""

    n: int

    @property
    def m(self) -> int:
        """Coordinates: theta and the n modes."""
        return self.n + 1

    def inputs(self) -> tuple[Argument, ...]:
        """The kernel's inputs, in order."""
        n, m = self.n, self.m
        return (
            Argument(
                "state", "input", (m,), "x", "[theta, q_1..q_n] (theta unused: see direction)"
            ),
            Argument("rate", "input", (m,), "v", "[theta', q_1'..q_n']"),
            Argument("direction", "input", (2,), "dir", "[cos theta, sin theta] of the frame"),
            Argument("root", "input", (2,), "R", "root position R0 (m)"),
            Argument("loads", "input", (4,), "load", "[g_x, g_y, F_x, F_y]: gravity, tip force"),
            Argument("beam_length", "input", (), "L", "beam length (m)"),
            Argument("rigid", "input", (3,), "rig", "[mass, first moment, polar moment]"),
            Argument(
                "frequencies_squared", "input", (n,), "w2_", "omega_i^2 (mass-normalized modes)"
            ),
            Argument("coupling", "input", (n,), "c", "modal rotation coupling"),
            Argument("gravity_modes", "input", (n,), "G", "modal transverse gravity load"),
            Argument("tip_modes", "input", (n,), "phi", "mode values at the tip"),
            # Matrices are flat rows (n*n, row-major): the NumPy backend binds 1-D rows only.
            Argument("spin", "input", (n * n,), "Ks", "modal spin stiffness (symmetric)"),
            Argument("gravity_stiffness", "input", (n * n,), "Kg", "modal gravity stiffness"),
            Argument("foreshortening", "input", (n * n,), "Kf", "modal tip foreshortening"),
        )

    def outputs(self) -> tuple[Argument, ...]:
        """The kernel's outputs, in order."""
        m = self.m
        return (
            output_argument("mass", (m, m), "mass matrix M(q) = [[J(q), c^T], [c, I]] (symmetric)"),
            output_argument("rhs", (m,), "M x'' = rhs: generalized forces minus velocity terms"),
            output_argument("acceleration", (m,), "x'' = M^-1 rhs (theta free)"),
            output_argument("momentum_rate", (m,), "dp/dt = dL/dx + Q, p = M x'"),
            output_argument("energy", (3,), "[kinetic T, elastic U, gravity U_g] (J)"),
            output_argument(
                "tip", (4,), "[x, y, u1, u2]: tip position and deflection in the frame"
            ),
            output_argument(
                "jacobian", (2, m, 2 * m), "[d acceleration, d rhs] / d[x, x']", optional=True
            ),
        )


def _symmetric(symbols: tuple[sp.Symbol, ...], n: int) -> sp.Matrix:
    """Symmetric matrix from row-major symbols, upper triangle only."""
    return sp.Matrix(n, n, lambda i, j: symbols[n * min(i, j) + max(i, j)])


def _theta_derivative(expr: sp.Expr, cos: sp.Symbol, sin: sp.Symbol) -> sp.Expr:
    return -sin * sp.diff(expr, cos) + cos * sp.diff(expr, sin)


@dataclass(frozen=True)
class ModalEquations:
    """Lagrange's equations of the n-mode model in x = [theta, q], z = [x, x']."""

    spec: ModalArguments
    kinetic: sp.Expr
    elastic: sp.Expr
    gravity: sp.Expr
    tip: sp.Matrix  # [x, y] of the tip
    u_tip: sp.Expr
    w_tip: sp.Expr
    force: sp.Matrix  # the tip force [F_x, F_y]
    momentum: tuple[sp.Expr, ...]  # p = dL/dx'
    momentum_rate: tuple[sp.Expr, ...]  # dp/dt = dL/dx + Q
    mass: sp.Matrix
    rates: tuple[sp.Symbol, ...]
    d_dx: Callable[[sp.Expr, int], sp.Expr]  # d/dx_k, theta through [cos, sin]

    def d_dz(self, expr: sp.Expr, col: int) -> sp.Expr:
        """Derivative in z = [x, x'] (column col)."""
        m = self.spec.m
        return self.d_dx(expr, col) if col < m else sp.diff(expr, self.rates[col - m])


def modal_equations(n: int) -> ModalEquations:
    """The invariant form of :mod:`.floating_frame` in n mass-normalized modes."""
    spec = ModalArguments(n)
    args = {a.name: a for a in spec.inputs()}
    theta, *q = args["state"].symbols()
    omega, *q_rate = args["rate"].symbols()
    cos, sin = args["direction"].symbols()
    x0, y0 = args["root"].symbols()
    gx, gy, fx, fy = args["loads"].symbols()
    length = args["beam_length"].symbol
    mass_total, first_moment, polar = args["rigid"].symbols()
    q, q_rate = sp.Matrix(q), sp.Matrix(q_rate)
    inv = Invariants(
        mass=sp.eye(n),
        stiffness=sp.diag(*args["frequencies_squared"].symbols()),
        spin=_symmetric(args["spin"].symbols(), n),
        gravity_stiffness=_symmetric(args["gravity_stiffness"].symbols(), n),
        foreshortening=_symmetric(args["foreshortening"].symbols(), n),
        coupling=sp.Matrix(args["coupling"].symbols()),
        gravity_modes=sp.Matrix(args["gravity_modes"].symbols()),
        mass_total=mass_total,
        first_moment=first_moment,
        polar=polar,
    )
    rotation = sp.Matrix([[cos, -sin], [sin, cos]])
    gamma = rotation.T * sp.Matrix([gx, gy])
    kinetic, elastic, gravity = invariant_energies(
        inv, q, q_rate, omega, gx * x0 + gy * y0, (gamma[0], gamma[1])
    )
    lagrangian = kinetic - elastic - gravity
    u_tip = -quadratic_form(q, inv.foreshortening) / 2
    w_tip = (sp.Matrix(args["tip_modes"].symbols()).T * q)[0, 0]
    tip = sp.Matrix([x0, y0]) + rotation * sp.Matrix([length + u_tip, w_tip])

    coordinates = [theta, *q]
    rates = (omega, *q_rate)

    def d_dx(expr: sp.Expr, k: int) -> sp.Expr:
        return _theta_derivative(expr, cos, sin) if k == 0 else sp.diff(expr, coordinates[k])

    force = sp.Matrix([fx, fy])
    m = spec.m
    momentum = [sp.diff(lagrangian, v) for v in rates]
    mass = sp.Matrix(m, m, lambda i, j: sp.expand(sp.diff(momentum[i], rates[j])))
    if mass[1:, 1:] != sp.eye(n):
        raise AssertionError("the modal mass block must be the identity (mass-normalized modes)")
    generalized = [(force.T * sp.Matrix([d_dx(tip[c], k) for c in (0, 1)]))[0, 0] for k in range(m)]
    momentum_rate = [d_dx(lagrangian, k) + generalized[k] for k in range(m)]
    return ModalEquations(
        spec,
        kinetic,
        elastic,
        gravity,
        tip,
        u_tip,
        w_tip,
        force,
        tuple(momentum),
        tuple(momentum_rate),
        mass,
        rates,
        d_dx,
    )


def modal_kernel(n: int) -> KernelSpec:
    """State-dependent terms of the n-mode floating-frame beam (both variants)."""
    eq = modal_equations(n)
    spec, m, rates, mass = eq.spec, eq.spec.m, eq.rates, eq.mass
    momentum, momentum_rate, d_dx, d_dz = eq.momentum, eq.momentum_rate, eq.d_dx, eq.d_dz
    rhs = [
        momentum_rate[i] - sum((d_dx(momentum[i], j) * rates[j] for j in range(m)), sp.Integer(0))
        for i in range(m)
    ]

    # Staged: rhs_i and the Schur complement J - c.c are named once, and the acceleration and
    # its Jacobian are written in them (M = [[J, c^T], [c, I]] with c constant):
    #   theta'' = (rhs_0 - c.rhs_q) / D, q'' = rhs_q - c theta''.
    c = mass[1:, 0]
    rhs_symbols = [sp.Symbol(f"rhs{i}", real=True) for i in range(m)]
    schur = sp.Symbol("schur", real=True)
    angular = sp.Symbol("angular", real=True)
    definitions = [
        *(Assignment(sym, value) for sym, value in zip(rhs_symbols, rhs, strict=True)),
        Assignment(schur, mass[0, 0] - (c.T * c)[0, 0]),
    ]
    rhs_q = sp.Matrix(rhs_symbols[1:])
    definitions.append(Assignment(angular, (rhs_symbols[0] - (c.T * rhs_q)[0, 0]) / schur))
    acceleration = [angular, *(rhs_q - c * angular)]
    schur_value = definitions[m].expr
    jacobian = {}
    for col in range(2 * m):
        d_rhs = [sp.Symbol(f"drhs{i}_{col}", real=True) for i in range(m)]
        definitions += [
            Assignment(sym, d_dz(value, col)) for sym, value in zip(d_rhs, rhs, strict=True)
        ]
        d_angular = sp.Symbol(f"dangular_{col}", real=True)
        definitions.append(
            Assignment(
                d_angular,
                (d_rhs[0] - (c.T * sp.Matrix(d_rhs[1:]))[0, 0] - angular * d_dz(schur_value, col))
                / schur,
            )
        )
        for i in range(m):
            jacobian[(1, i, col)] = d_rhs[i]
            jacobian[(0, i, col)] = d_angular if i == 0 else d_rhs[i] - c[i - 1] * d_angular

    energy = {(0,): eq.kinetic, (1,): eq.elastic, (2,): eq.gravity}
    outputs = {
        "mass": _upper(mass),
        "rhs": {(i,): v for i, v in enumerate(rhs_symbols)},
        "acceleration": {(i,): v for i, v in enumerate(acceleration)},
        "momentum_rate": {(i,): v for i, v in enumerate(momentum_rate)},
        "energy": energy,
        "tip": {(0,): eq.tip[0], (1,): eq.tip[1], (2,): eq.u_tip, (3,): eq.w_tip},
        "jacobian": jacobian,
    }
    return build_kernel(
        f"modal_{n}",
        f"Lagrange's equations of the floating-frame beam with {n} mass-normalized modes.",
        (*spec.inputs(), *spec.outputs()),
        outputs,
        definitions=definitions,
        symmetric=("mass",),
    )


def hamiltonian_kernel(n: int) -> KernelSpec:
    """What the energy-conserving scheme of the n-mode beam needs: the total energy
    E = T + U + U_g - F.r_tip (conserved for a constant tip force), the momentum p = M x' and
    the momentum rate dp/dt = dL/dx + Q, and their exact derivatives in z = [x, x']."""
    eq = modal_equations(n)
    spec, m = eq.spec, eq.spec.m
    total = eq.kinetic + eq.elastic + eq.gravity - (eq.force.T * eq.tip)[0, 0]
    outputs = {
        "total_energy": {(0,): total},
        "momentum": {(i,): p for i, p in enumerate(eq.momentum)},
        "momentum_rate": {(i,): r for i, r in enumerate(eq.momentum_rate)},
        "energy_gradient": {(col,): eq.d_dz(total, col) for col in range(2 * m)},
        "momentum_jacobian": {
            (i, col): eq.d_dz(p, col) for i, p in enumerate(eq.momentum) for col in range(2 * m)
        },
        "rate_jacobian": {
            (i, col): eq.d_dz(r, col)
            for i, r in enumerate(eq.momentum_rate)
            for col in range(2 * m)
        },
    }
    arguments = (
        *spec.inputs(),
        output_argument("total_energy", (1,), "E = T + U + U_g - F . r_tip (J)"),
        output_argument("momentum", (m,), "p = M x' = dL/dx'"),
        output_argument("momentum_rate", (m,), "dp/dt = dL/dx + Q"),
        output_argument("energy_gradient", (2 * m,), "dE / d[x, x']", optional=True),
        output_argument("momentum_jacobian", (m, 2 * m), "dp / d[x, x']", optional=True),
        output_argument("rate_jacobian", (m, 2 * m), "d(dp/dt) / d[x, x']", optional=True),
    )
    return build_kernel(
        f"hamiltonian_{n}",
        f"Energy, momentum and their derivatives of the floating-frame beam with {n} modes.",
        arguments,
        outputs,
    )


def kernels() -> tuple[KernelSpec, ...]:
    """Every kernel of the floating-frame module, in file order."""
    return (
        *(element_kernel(v) for v in VARIANTS),
        *(absolute_node_kernel(v) for v in VARIANTS),
        *(modal_kernel(n) for n in range(1, MAX_MODES + 1)),
        *(hamiltonian_kernel(n) for n in range(1, MAX_MODES + 1)),
    )
