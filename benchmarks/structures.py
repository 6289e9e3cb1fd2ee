"""Models and closed forms of the structures studies: stability, buckling, path following, arcs.

Shared by the tests (tests/test_stability.py, test_buckling.py, test_continuation.py,
test_curved.py) and the report (benchmarks/verification/structures.py), so that both check the
same models against the same references.

References, none computed by a simulation here:
- Euler's loads of the fixed-free and pinned-pinned columns;
- the post-buckled fixed-free elastica (Timoshenko & Gere, Theory of Elastic Stability, 1961,
  section 2.7): L sqrt(P/EI) = K(k), k = sin(alpha/2), tip sway 2k/K(k) L and tip height
  (2 E(k)/K(k) - 1) L;
- the two-bar (von Mises) truss of Green-Lagrange bars, P(w) = EA (2 h w - w^2)(h - w) / l0^3;
- the in-plane flexural modes of a free inextensible ring (Hoppe 1871),
  omega_n^2 = EI n^2 (n^2 - 1)^2 / (rho A R^4 (n^2 + 1));
- the limit load of the clamped-hinged deep circular arch (R = 100, 215 degrees) under a crown
  load, P R^2 / EI = 8.97 (DaDeppo & Schmidt 1975, inextensible).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from ancf_runtime import Arc, Beam, Joint, Load, Model, System

from .cases import Material

# ============================================================================ references
#: DaDeppo, D. A. & Schmidt, R. (1975), "Instability of clamped-hinged circular arches subjected
#: to a point load", J. Appl. Mech. 42, 894-896: P R^2 / EI at the limit point.
DADEPPO_SCHMIDT_LIMIT = 8.97
#: Euler loads in units of the first one: fixed-free (2k - 1)^2, pinned-pinned k^2
EULER_RATIOS = {
    "fixed-free": np.array([1.0, 9.0, 25.0]),
    "pinned-pinned": np.array([1.0, 4.0, 9.0]),
}


def euler_load(support: str, bending_stiffness: float, length: float) -> float:
    """The first Euler load (N) of a fixed-free or pinned-pinned column."""
    factor = 0.25 if support == "fixed-free" else 1.0
    return factor * math.pi**2 * bending_stiffness / length**2


def post_buckled_column(ratio: float) -> tuple[float, float]:
    """(sway, height) / L of the tip of the fixed-free elastica under ratio x its Euler load."""
    target = math.pi / 2 * math.sqrt(ratio)
    k = brentq(lambda k: ellipk(k * k) - target, 1e-9, 1 - 1e-12, xtol=1e-15)
    return 2 * k / target, 2 * ellipe(k * k) / target - 1


def truss_force(w: np.ndarray, axial_stiffness: float, rise: float, bar: float) -> np.ndarray:
    """Apex load P(w) (N, down) of the two-bar truss at apex deflection w (m)."""
    return axial_stiffness * (2 * rise * w - w**2) * (rise - w) / bar**3


def truss_limit(axial_stiffness: float, rise: float, bar: float) -> float:
    """P_max = 2 EA h^3 / (3 sqrt 3 l0^3), at w = h (1 - 1/sqrt 3)."""
    return 2 * axial_stiffness * rise**3 / (3 * math.sqrt(3) * bar**3)


def ring_omega_squared(n: np.ndarray, bending_stiffness: float, mass: float, radius: float):
    """omega_n^2 (rad^2/s^2) of the n-th in-plane flexural mode pair of a free ring."""
    n = np.asarray(n, float)
    return bending_stiffness * n**2 * (n**2 - 1) ** 2 / (mass * radius**4 * (n**2 + 1))


# ================================================================================ models
#: The slender column (L = 1 m, a 1 cm square section, L/h = 100), tests/conftest's beam.
SLENDER = Material(density=1000.0, youngs_modulus=1.0e9, area=1e-4, second_moment=1e-8 / 12)
#: An axially stiff column (L/h = 1000): buckles at Euler's loads up to the discretization.
STIFF = Material(density=1000.0, youngs_modulus=1e9, area=1e-3, second_moment=1e-9 / 12)


def column(
    elements: int,
    ratio: float,
    imperfection: float = 0.0,
    material: Material = SLENDER,
    support: str = "fixed-free",
) -> tuple[System, Beam]:
    """A column along x (L = 1 m) pushed at its end by ratio x its first Euler load, with a side
    force imperfection x P; fixed-free (clamp) or pinned-pinned (pin, and a roller at the end)."""
    model = Model()
    beam = model.add_beam(material.beam("column", (0.0, 0.0), (1.0, 0.0), elements))
    model.add_joint(Joint("clamp" if support == "fixed-free" else "pin", beam.start_point))
    if support == "pinned-pinned":
        with_roller(model, beam.end_point)
    p = ratio * euler_load(support, material.bending_stiffness, 1.0)
    model.add_load(Load("force", beam.end_point, (-p, -imperfection * p)))
    return System(model), beam


def with_roller(model: Model, point, length: float = 10.0) -> None:
    """Hold `point` (at x = 1 m, y = 0) in y and let it move along x: a long, light, stiff link
    pinned below it, exactly a roller to first order about the reference (all that linear
    buckling and modes about small preloads use)."""
    link = model.add_beam(Beam("link", (1.0, 0.0), (1.0, -length), 2, 1.0, 1e13, 1e-2, 1e-4))
    model.add_joint(Joint("pin", link.end_point))
    model.add_joint(Joint("revolute", point, link.start_point))


# The two-bar truss: half span a = 1 m, rise h = 0.1 m, EA = 1e6 N, stocky bars (radius of
# gyration l0 / 10) that never buckle, pinned to the ground and to each other at the apex.
TRUSS_SPAN, TRUSS_RISE = 1.0, 0.1
TRUSS_BAR = math.hypot(TRUSS_SPAN, TRUSS_RISE)
TRUSS = Material(density=1000.0, youngs_modulus=1e9, area=1e-3, second_moment=1e-5 * TRUSS_BAR**2)


def truss(load: float, elements: int = 2) -> System:
    """The truss under `load` x P_max at the apex (node 2 of the left bar: q[9] is its y)."""
    model = Model()
    left = model.add_beam(TRUSS.beam("left", (-TRUSS_SPAN, 0), (0, TRUSS_RISE), elements))
    right = model.add_beam(TRUSS.beam("right", (0, TRUSS_RISE), (TRUSS_SPAN, 0), elements))
    model.add_joint(Joint("pin", left.start_point))
    model.add_joint(Joint("pin", right.end_point))
    model.add_joint(Joint("revolute", left.end_point, right.start_point))
    limit = truss_limit(TRUSS.axial_stiffness, TRUSS_RISE, TRUSS_BAR)
    model.add_load(Load("force", left.end_point, (0.0, -load * limit)))
    return System(model)


# The ring: radius 1 m, EA R^2 / EI = 1e4.
RING_RADIUS = 1.0
RING = Material(density=1000.0, youngs_modulus=1e9, area=1e-4, second_moment=1e-8)


def welded_ring(elements: int, material: Material = RING) -> tuple[System, Beam, Beam]:
    """A full circle of two half circles, each of `elements` elements, welded at both ends and
    free in the plane."""
    r = RING_RADIUS
    model = Model()
    top = model.add_beam(
        Beam("top", (r, 0), (-r, 0), elements, **material.params(), arc=Arc(radius=r))
    )
    bottom = model.add_beam(
        Beam("bottom", (-r, 0), (r, 0), elements, **material.params(), arc=Arc(radius=r))
    )
    model.add_joint(Joint("weld", top.end_point, bottom.start_point))
    model.add_joint(Joint("weld", bottom.end_point, top.start_point))
    return System(model), top, bottom


def parabola_peak(x: np.ndarray, y: np.ndarray) -> float:
    """The maximum of the parabola through the largest sample of y and its two neighbours."""
    i = int(np.clip(np.argmax(y), 1, len(y) - 2))
    a, b, c = np.polyfit(x[i - 1 : i + 2], y[i - 1 : i + 2], 2)
    return float(np.polyval([a, b, c], -b / (2 * a)))


def first_limit(load_factor: np.ndarray, path_length: np.ndarray) -> float:
    """The first limit point's load factor: the parabola's peak where the path first falls."""
    first = int(np.argmax(np.diff(load_factor) < 0))
    window = slice(0, first + 2)
    return parabola_peak(path_length[window], load_factor[window])
