"""Analytic and published references that no simulation here computed: pure functions.

- Mattiasson (1981): the cantilever elastica under a tip force, tabulated (and our shooting
  solution of the same equation, which reproduces the table to its rounding);
- the roll-up of a cantilever under an end moment M = 2 pi EI / L: the exact circle; with the
  hardening and cubic bending laws of scenes/materials/hardening.py, its curvature and stretch;
- Euler-Bernoulli closed forms: bending and axial frequencies, the tip deflection under a small
  load;
- the rigid compound pendulum released from horizontal: its period (an elliptic integral), its
  angular velocity at the bottom and its largest pin force;
- the rigid rotating bar: its stretch and its tension at the hub;
- the chord error of implicit one-step methods on a turning beam (our derivation, in
  docs/report.md section 3.1).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import ellipk

# Mattiasson, K. (1981), "Numerical results from large deflection beam and frame problems
# analysed by means of elliptic integrals", Int. J. Numer. Meth. Engng 17, 145-153, table 1:
# a cantilever under a tip force P, the tip shortening u/L and deflection v/L by P L^2 / EI.
MATTIASSON = {
    1: (0.05643, 0.30172),
    2: (0.16064, 0.49346),
    3: (0.25442, 0.60325),
    4: (0.32894, 0.66996),
    5: (0.38763, 0.71379),
    6: (0.43459, 0.74457),
    7: (0.47293, 0.76737),
    8: (0.50483, 0.78498),
    9: (0.53182, 0.79906),
    10: (0.55500, 0.81061),
}


# ============================================================================ statics
def elastica_tip(load: float) -> tuple[float, float, float]:
    """Inextensible cantilever elastica under a tip force, by shooting (Mattiasson's problem).

    theta'' = -(P L^2 / EI) cos(theta), theta(0) = 0, theta'(1) = 0 (s in units of L). Returns
    the tip shortening u/L, deflection v/L and rotation theta(1) (rad).
    """

    def rates(_s: float, y: np.ndarray) -> list[float]:
        return [y[1], -load * math.cos(y[0]), math.cos(y[0]), math.sin(y[0])]

    def tip(curvature0: float) -> np.ndarray:
        ode = solve_ivp(rates, (0.0, 1.0), [0.0, curvature0, 0.0, 0.0], rtol=1e-12, atol=1e-14)
        return ode.y[:, -1]

    curvature0 = brentq(lambda k: tip(k)[1], 0.0, load, xtol=1e-14)
    theta, _, x, y = tip(curvature0)
    return 1.0 - x, y, theta


def small_load_tip_deflection(force: float, length: float, bending_stiffness: float) -> float:
    """Euler-Bernoulli tip deflection of a cantilever under a small tip force: P L^3 / 3EI."""
    return force * length**3 / (3 * bending_stiffness)


def rollup_stretch(moment: float, axial_ratio: float) -> float:
    """Axial strain eps ~ EI kappa^2 / EA of a beam rolled up by an end moment M L / EI = moment
    with the exact curvature (r' x r'')/|r'|^3, whose bending energy falls as it stretches;
    axial_ratio = EA L^2 / EI. (The circle itself is exact: radius L / moment, here 2 pi.)"""
    return moment**2 / axial_ratio


def rollup_over_rotation(stretch: float) -> float:
    """How far the tip of the stretched roll-up turns past 2 pi: 2 pi ((1 + eps)^2 - 1)."""
    return 2 * math.pi * ((1 + stretch) ** 2 - 1)


def hanging_stretch(
    mass_per_length: float, gravity: float, length: float, axial_stiffness: float
) -> float:
    """Elongation of a bar hanging from its top under its own weight: rho A g L^2 / (2 EA)."""
    return mass_per_length * gravity * length**2 / (2 * axial_stiffness)


# ============================================================================ vibrations
def euler_bernoulli_roots(support: str, count: int = 5) -> np.ndarray:
    """beta_k L of the first `count` bending modes: clamped-free (cos cosh = -1) or pinned-free
    (tan = tanh, the rigid rotation excluded); e.g. Blevins, Formulas for Natural Frequency and
    Mode Shape (1979), table 8-1."""
    equations = {
        "clamp": lambda x: np.cos(x) + 1.0 / np.cosh(x),
        "pin": lambda x: np.sin(x) - np.cos(x) * np.tanh(x),
    }
    equation = equations[support]
    grid = np.linspace(0.5, 4.0 * (count + 1), 40000)
    values = equation(grid)
    brackets = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))[:count]
    return np.array([brentq(equation, grid[i], grid[i + 1], xtol=1e-14) for i in brackets])


def bending_frequency(
    root: float, bending_stiffness: float, mass_per_length: float, length: float
) -> float:
    """omega_k = (beta_k L)^2 sqrt(EI / (rho A L^4)) (rad/s) of the root beta_k L."""
    return root**2 * math.sqrt(bending_stiffness / (mass_per_length * length**4))


def first_axial_frequency(axial_stiffness: float, mass_per_length: float, length: float) -> float:
    """The first axial mode of a clamped-free bar: pi/2 sqrt(EA / rho A) / L (rad/s)."""
    return math.pi / 2 * math.sqrt(axial_stiffness / mass_per_length) / length


# ======================================================================= rigid motions
def rigid_pendulum_period(length: float, gravity: float) -> float:
    """Rigid compound pendulum released from horizontal: T = 4 sqrt(2L / 3g) K(k^2 = 1/2)."""
    return 4.0 * math.sqrt(2.0 * length / (3.0 * gravity)) * float(ellipk(0.5))


def rigid_bottom_angular_velocity(length: float, gravity: float) -> float:
    """Angular velocity sqrt(3g / L) of a rigid rod released from horizontal, at the bottom."""
    return math.sqrt(3 * gravity / length)


def rigid_pendulum_max_pin_force(mass: float, gravity: float) -> float:
    """The largest pin force of a rigid rod released from horizontal: 5/2 m g (at the bottom)."""
    return 2.5 * mass * gravity


def rigid_swing_energy(mass: float, gravity: float, length: float) -> float:
    """m g L/2: the kinetic energy of a rigid rod released from horizontal, at the bottom."""
    return mass * gravity * length / 2


def rotating_bar_stretch(
    mass_per_length: float, angular_velocity: float, length: float, axial_stiffness: float
) -> float:
    """Tip elongation of a bar turning at w about its end: rho A w^2 L^3 / (3 EA)."""
    return mass_per_length * angular_velocity**2 * length**3 / (3 * axial_stiffness)


def rotating_bar_tension(mass_per_length: float, angular_velocity: float, length: float) -> float:
    """Tension at the hub of a rigid bar turning at w about its end: rho A w^2 L^2 / 2."""
    return mass_per_length * angular_velocity**2 * length**2 / 2


# ======================================================================== integrators
def chord_strain(alpha_f: float, angular_velocity: float, time_step: float) -> float:
    """Spurious axial strain alpha_f (1 - alpha_f) (w h)^2 / 2 of a beam turning at w: an
    implicit one-step method evaluates the force at (1 - alpha_f) q_n+1 + alpha_f q_n, and that
    mean of two points on a circle lies inside the chord."""
    return alpha_f * (1.0 - alpha_f) * (angular_velocity * time_step) ** 2 / 2.0


def _hardening_root(linear: float, cubic: float, value: float) -> float:
    """x >= 0 with linear x + cubic x^3 = value >= 0 (linear > 0, cubic >= 0)."""
    return brentq(lambda x: linear * x + cubic * x**3 - value, 0.0, value / linear, xtol=1e-300)


def cubic_rollup(
    moment: float, ei: float, c: float, ea: float = math.inf, k: float = 0.0
) -> tuple[float, float]:
    """(kappa, eps) of the circle a cantilever rolls into under an end moment M > 0 with the
    laws M_b = EI kappa + c kappa^3 and N = EA eps + k eps^3 (c, k >= 0;
    scenes/materials/hardening.py). The moment's work M theta, theta = (1 + eps) kappa L,
    couples them: EI kappa + c kappa^3 = M (1 + eps) and EA eps + k eps^3 = M kappa, solved by
    alternating the two (the coupling is weak); ea = inf gives M = EI kappa + c kappa^3."""
    kappa = _hardening_root(ei, c, moment)
    if math.isinf(ea):
        return kappa, 0.0
    eps = 0.0
    for _ in range(100):
        eps = _hardening_root(ea, k, moment * kappa)
        previous, kappa = kappa, _hardening_root(ei, c, moment * (1 + eps))
        if kappa == previous:
            break
    return kappa, eps
