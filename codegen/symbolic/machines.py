"""Kernels of machines on ANCF beams: follower and distributed loads, rigid bodies, servos.

Each is a generalized force in the linear measures r(Y) and r'(Y) of its element (see
:mod:`.staging`), with every Jacobian a kernel of the generated module needs:

- follower_force: F = F_t t + F_n n at Y, t = r'/|r'|, n its normal; Q = S^T F, dQ/de.
- distributed_force: a uniform line load [q_x, q_y] per reference length, Q = l int S^T dY q.
- distributed_local_force: [q_t, q_n] along the tangent and normal per deformed length,
  f dx = (q_t r' + q_n r'_perp) dx, so Q = K e with the constant K = int S^T (q_t S' + q_n J S') dY.
- body_inertia, body_gravity, body_energy: a rigid body at Y whose centre of mass is
  x_c = r + o_t t + o_n n and whose angle is the slope's; T = m/2 |x_c'|^2 + J/2 theta'^2.
  Q_inertia = m G^T (x_c'' + alpha x_c') + J g_theta (theta'' + alpha theta') (alpha: mass
  damping), with G = dx_c/de, g_theta = dtheta/de: the Lagrange equations of T.
- servo, servo_ground: the spring and damper k psi + c psi' on the error angle psi between
  R(angle) r'_a and r'_b (or R(angle) [1, 0] and r'_b), psi' = dpsi/dt - rate.
"""

from __future__ import annotations

import sympy as sp

from ..program import Argument, KernelSpec, build_kernel, output_argument
from . import element, staging
from .element import N_DOF, Y
from .kernels import (
    COORDINATES,
    GRAVITY_X,
    GRAVITY_Y,
    LENGTH,
    POSITION,
    VELOCITIES,
)

FORCE_T = Argument("force_t", "input", (), "F_t", "force along the unit tangent of the slope (N)")
FORCE_N = Argument("force_n", "input", (), "F_n", "force along the unit normal of the slope (N)")
LOAD_X = Argument("load_x", "input", (), "q_x", "line load, x component (N/m)")
LOAD_Y = Argument("load_y", "input", (), "q_y", "line load, y component (N/m)")
LOAD_T = Argument("load_t", "input", (), "q_t", "line load along the tangent (N/m)")
LOAD_N = Argument("load_n", "input", (), "q_n", "line load along the normal (N/m)")
ACCELERATIONS = Argument("edd", "input", (N_DOF,), "edd", "element coordinate accelerations")
MASS = Argument("mass", "input", (), "m", "body mass (kg)")
INERTIA = Argument(
    "inertia", "input", (), "J", "moment of inertia about the centre of mass (kg m^2)"
)
OFFSET_T = Argument(
    "offset_t", "input", (), "o_t", "centre of mass from the point, along the tangent (m)"
)
OFFSET_N = Argument(
    "offset_n", "input", (), "o_n", "centre of mass from the point, along the normal (m)"
)
MASS_DAMPING = Argument("mass_damping", "input", (), "alpha", "mass-proportional damping (1/s)")
STIFFNESS = Argument("stiffness", "input", (), "k_s", "servo stiffness (N m/rad)")
DAMPING = Argument("damping", "input", (), "c_s", "servo damping (N m s/rad)")
ANGLE = Argument("angle", "input", (), "phi", "reference angle of b from a (rad)")
RATE = Argument("rate", "input", (), "phidot", "rate of the reference angle (rad/s)")


def _point(name: str, with_rates: bool = True, with_accelerations: bool = False):
    """Measures r (2) and r' (2) at the symbolic point Y of the kernel's element."""
    rows, slopes = staging.shape_rows(LENGTH.symbol, POSITION.symbol)
    return staging.measures(
        name,
        rows + slopes,
        COORDINATES.symbols(),
        VELOCITIES.symbols() if with_rates else None,
        ACCELERATIONS.symbols() if with_accelerations else None,
    )


def follower_force_kernel() -> KernelSpec:
    definitions, m = _point("m", with_rates=False)
    p = sp.Matrix([m[2].value, m[3].value])
    tangent, normal = staging.unit_frame(p)
    force = FORCE_T.symbol * tangent + FORCE_N.symbol * normal
    coefficients = [force[0], force[1], sp.Integer(0), sp.Integer(0)]
    arguments = (
        COORDINATES,
        POSITION,
        LENGTH,
        FORCE_T,
        FORCE_N,
        output_argument("force", (N_DOF,), "generalized force S^T F (N, N m)"),
        output_argument("jacobian", (N_DOF, N_DOF), "d force / d e (not symmetric)", optional=True),
    )
    return build_kernel(
        "follower_force",
        "Generalized force of a follower force F_t t + F_n n at Y (t, n: the unit frame of the slope), and its Jacobian.",
        arguments,
        {
            "force": staging.generalized_force(coefficients, m),
            "jacobian": staging.jacobian(coefficients, m, "value"),
        },
        definitions=definitions,
    )


def _integral(matrix: sp.Matrix) -> sp.Matrix:
    return matrix.applyfunc(lambda f: sp.integrate(sp.expand(f), (Y, 0, 1)))


def distributed_force_kernel() -> KernelSpec:
    l = LENGTH.symbol
    force = l * _integral(element.shape_matrix(l)).T * sp.Matrix([LOAD_X.symbol, LOAD_Y.symbol])
    return build_kernel(
        "distributed_force",
        "Generalized force of a uniform line load [q_x, q_y] per reference length, l int_0^1 S^T q dY.",
        (LENGTH, LOAD_X, LOAD_Y, output_argument("force", (N_DOF,), "generalized force")),
        {"force": {(k,): force[k] for k in range(N_DOF)}},
    )


def distributed_local_kernel() -> KernelSpec:
    l = LENGTH.symbol
    s = element.shape_matrix(l)
    slope = s.diff(Y)  # l r' = S_Y e
    turn = sp.Matrix([[0, -1], [1, 0]])
    stiffness = _integral(s.T * (LOAD_T.symbol * slope + LOAD_N.symbol * turn * slope))
    e = sp.Matrix(COORDINATES.symbols())
    force = stiffness * e
    arguments = (
        COORDINATES,
        LENGTH,
        LOAD_T,
        LOAD_N,
        output_argument("force", (N_DOF,), "generalized force K e"),
        output_argument("jacobian", (N_DOF, N_DOF), "d force / d e = K (constant)", optional=True),
    )
    return build_kernel(
        "distributed_local_force",
        "Generalized force of a line load q_t r' + q_n r'_perp per reference length (a load along "
        "the tangent and normal per deformed length, like a pressure) and its constant Jacobian.",
        arguments,
        {
            "force": {(k,): force[k] for k in range(N_DOF)},
            "jacobian": {(k, c): stiffness[k, c] for k in range(N_DOF) for c in range(N_DOF)},
        },
    )


def _body_kinematics(m: list[staging.LinearMeasure]) -> tuple[sp.Matrix, sp.Expr]:
    """Centre of mass x_c and angle theta of the body, in the measures r, r'."""
    r = sp.Matrix([m[0].value, m[1].value])
    p = sp.Matrix([m[2].value, m[3].value])
    tangent, normal = staging.unit_frame(p)
    centre = r + OFFSET_T.symbol * tangent + OFFSET_N.symbol * normal
    return centre, sp.atan2(p[1], p[0])


BODY_PARAMETERS = (MASS, INERTIA, OFFSET_T, OFFSET_N)


def body_inertia_kernel() -> KernelSpec:
    definitions, m = _point("m", with_rates=True, with_accelerations=True)
    centre, angle = _body_kinematics(m)
    alpha = MASS_DAMPING.symbol
    centre_a = sp.Matrix([staging.acceleration_of(c, m) for c in centre])
    centre_v = sp.Matrix([staging.rate_of(c, m) for c in centre])
    angle_a, angle_v = staging.acceleration_of(angle, m), staging.rate_of(angle, m)
    coefficients = [
        MASS.symbol
        * sp.Matrix([sp.diff(c, mj.value) for c in centre]).dot(centre_a + alpha * centre_v)
        + INERTIA.symbol * sp.diff(angle, mj.value) * (angle_a + alpha * angle_v)
        for mj in m
    ]
    arguments = (
        COORDINATES,
        VELOCITIES,
        ACCELERATIONS,
        POSITION,
        LENGTH,
        *BODY_PARAMETERS,
        MASS_DAMPING,
        output_argument("force", (N_DOF,), "inertia (and mass-damping) force of the body"),
        output_argument(
            "mass_matrix", (N_DOF, N_DOF), "d force / d edd: the body's mass matrix", optional=True
        ),
        output_argument("velocity_jacobian", (N_DOF, N_DOF), "d force / d ed", optional=True),
        output_argument("jacobian", (N_DOF, N_DOF), "d force / d e", optional=True),
    )
    return build_kernel(
        "body_inertia",
        "Inertia force m G^T (x_c'' + alpha x_c') + J g_theta (theta'' + alpha theta') of a rigid "
        "body at Y (centre of mass offset along the slope's unit frame), with its mass matrix and Jacobians.",
        arguments,
        {
            "force": staging.generalized_force(coefficients, m),
            "mass_matrix": staging.jacobian(coefficients, m, "acceleration", symmetric=True),
            "velocity_jacobian": staging.jacobian(coefficients, m, "rate"),
            "jacobian": staging.jacobian(coefficients, m, "value"),
        },
        definitions=definitions,
        symmetric=("mass_matrix",),
    )


def body_gravity_kernel() -> KernelSpec:
    definitions, m = _point("m", with_rates=False)
    centre, _ = _body_kinematics(m)
    g = sp.Matrix([GRAVITY_X.symbol, GRAVITY_Y.symbol])
    coefficients = [
        MASS.symbol * g.dot(sp.Matrix([sp.diff(c, mj.value) for c in centre])) for mj in m
    ]
    arguments = (
        COORDINATES,
        POSITION,
        LENGTH,
        MASS,
        OFFSET_T,
        OFFSET_N,
        GRAVITY_X,
        GRAVITY_Y,
        output_argument("force", (N_DOF,), "generalized gravity force m G^T g"),
        output_argument("jacobian", (N_DOF, N_DOF), "d force / d e (symmetric)", optional=True),
    )
    return build_kernel(
        "body_gravity",
        "Generalized gravity force m G^T g of a rigid body at Y, and its Jacobian.",
        arguments,
        {
            "force": staging.generalized_force(coefficients, m),
            "jacobian": staging.jacobian(coefficients, m, "value", symmetric=True),
        },
        definitions=definitions,
        symmetric=("jacobian",),
    )


def body_energy_kernel() -> KernelSpec:
    definitions, m = _point("m", with_rates=True)
    centre, angle = _body_kinematics(m)
    velocity = sp.Matrix([staging.rate_of(c, m) for c in centre])
    rate = staging.rate_of(angle, m)
    g = sp.Matrix([GRAVITY_X.symbol, GRAVITY_Y.symbol])
    kinetic = MASS.symbol * velocity.dot(velocity) / 2 + INERTIA.symbol * rate**2 / 2
    arguments = (
        COORDINATES,
        VELOCITIES,
        POSITION,
        LENGTH,
        *BODY_PARAMETERS,
        GRAVITY_X,
        GRAVITY_Y,
        output_argument(
            "energy",
            (5,),
            "[kinetic (J), gravity potential -m g.x_c (J), x_c (m), y_c (m), angle (rad)]",
        ),
    )
    return build_kernel(
        "body_energy",
        "Kinetic and gravity energy of a rigid body at Y, and its centre of mass and angle.",
        arguments,
        {
            "energy": {
                (0,): kinetic,
                (1,): -MASS.symbol * g.dot(centre),
                (2,): centre[0],
                (3,): centre[1],
                (4,): angle,
            }
        },
        definitions=definitions,
    )


def _servo_kernel(grounded: bool) -> KernelSpec:
    """The servo between the slopes at two points (a, b), or between the ground and b."""
    size = N_DOF if grounded else 2 * N_DOF
    names = ("b",) if grounded else ("a", "b")
    slopes, definitions, measures = {}, [], []
    for i, name in enumerate(names):
        e = Argument(f"e_{name}", "input", (N_DOF,), f"e{name}_", f"coordinates of element {name}")
        ed = Argument(
            f"ed_{name}", "input", (N_DOF,), f"ed{name}_", f"velocities of element {name}"
        )
        y = Argument(f"position_{name}", "input", (), f"Y{name}", f"Y of point {name}")
        length = Argument(
            f"length_{name}", "input", (), f"l{name}", f"length of element {name} (m)"
        )
        _, rows = staging.shape_rows(length.symbol, y.symbol)
        defs, m = staging.measures(
            f"p{name}", rows, e.symbols(), ed.symbols(), None, N_DOF * i, size
        )
        definitions += defs
        measures += m
        slopes[name] = ((e, ed, y, length), sp.Matrix([m[0].value, m[1].value]))
    phi = ANGLE.symbol
    turn = sp.Matrix([[sp.cos(phi), -sp.sin(phi)], [sp.sin(phi), sp.cos(phi)]])
    base = sp.Matrix([1, 0]) if grounded else slopes["a"][1]
    c, b = turn * base, slopes["b"][1]
    error = sp.atan2(c[0] * b[1] - c[1] * b[0], c.dot(b))
    error_rate = staging.rate_of(error, measures) - RATE.symbol
    torque = -(STIFFNESS.symbol * error + DAMPING.symbol * error_rate)
    coefficients = [-torque * sp.diff(error, mj.value) for mj in measures]
    arguments = (
        *(a for name in names for a in slopes[name][0]),
        STIFFNESS,
        DAMPING,
        ANGLE,
        RATE,
        output_argument("force", (size,), "generalized force (k psi + c psi') dpsi/de"),
        output_argument("state", (2,), "[error angle psi (rad), torque on b (N m)]"),
        output_argument("velocity_jacobian", (size, size), "d force / d ed", optional=True),
        output_argument("jacobian", (size, size), "d force / d e", optional=True),
    )
    between = "the ground direction R(angle) [1, 0]" if grounded else "R(angle) r'_a"
    return build_kernel(
        "servo_ground" if grounded else "servo",
        f"Servo spring and damper on the angle psi from {between} to r'_b: torque "
        "-(k psi + c (psi' - rate)) on b, its generalized force and Jacobians.",
        arguments,
        {
            "force": staging.generalized_force(coefficients, measures),
            "state": {(0,): error, (1,): torque},
            "velocity_jacobian": staging.jacobian(coefficients, measures, "rate"),
            "jacobian": staging.jacobian(coefficients, measures, "value"),
        },
        definitions=definitions,
    )


def kernels() -> tuple[KernelSpec, ...]:
    """The kernels of the machines module, in file order."""
    return (
        follower_force_kernel(),
        distributed_force_kernel(),
        distributed_local_kernel(),
        body_inertia_kernel(),
        body_gravity_kernel(),
        body_energy_kernel(),
        _servo_kernel(grounded=False),
        _servo_kernel(grounded=True),
    )
