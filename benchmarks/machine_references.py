"""References for the machines (damping, bodies, loads, sliders) that no simulation here computed.

- Blevins (1979), Formulas for Natural Frequency and Mode Shape, table 8-8: the cantilever with
  a tip mass M, 1 + cos L cosh L + (M / m) L (cos L sinh L - sin L cosh L) = 0 for the root
  L = lambda, omega = lambda^2 sqrt(EI / (m L^3)), m the beam's mass;
- the inextensible elastica of a cantilever under a uniform dead load q and under a tip force
  that stays normal to the tip (a follower force), solved as boundary value problems with
  scipy's collocation (solve_bvp), an independent method; their small-load limits are
  q L^4 / 8 EI and F L^3 / 3 EI;
- the rigid slider-crank: the slider's position a cos theta + sqrt(b^2 - a^2 sin^2 theta);
- the logarithmic decrement of a decaying oscillation.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_bvp
from scipy.optimize import brentq


def tip_mass_root(mass_ratio: float, mode: int = 1) -> float:
    """lambda of the mode-th root of Blevins' frequency equation with M / m = mass_ratio."""

    def equation(x: float) -> float:
        return (
            1
            + math.cos(x) * math.cosh(x)
            + mass_ratio * x * (math.cos(x) * math.sinh(x) - math.sin(x) * math.cosh(x))
        )

    roots, x = [], 1e-3
    while len(roots) < mode:
        step = 1e-3
        while equation(x) * equation(x + step) > 0:
            x += step
        roots.append(brentq(equation, x, x + step, xtol=1e-14))
        x += step
    return roots[-1]


def tip_body_root(
    mass_ratio: float, inertia_ratio: float, mode: int = 1, offset_ratio: float = 0.0
) -> float:
    """lambda = beta L of a cantilever with a rigid tip body: mass ratio M / m, rotary inertia
    J / (m L^2) about its centre, which sits offset_ratio L beyond the tip along the beam.
    With w_c = w + d w' the centre's deflection, the tip conditions are
    EI w''' = -M omega^2 w_c and EI w'' = J omega^2 w' + M d omega^2 w_c; for
    w = A (cosh - cos) + B (sinh - sin) their determinant vanishes. J = d = 0: Blevins' equation."""

    def determinant(x: float) -> float:
        ch, sh, c, s = math.cosh(x), math.sinh(x), math.cos(x), math.sin(x)
        w0 = np.array([ch - c, sh - s])
        w1 = x * np.array([sh + s, ch - c])
        w2 = x**2 * np.array([ch + c, sh + s])
        w3 = x**3 * np.array([sh - s, ch + c])
        centre = w0 + offset_ratio * w1
        moment = w2 - inertia_ratio * x**4 * w1 - mass_ratio * offset_ratio * x**4 * centre
        shear = w3 + mass_ratio * x**4 * centre
        return float((moment[0] * shear[1] - moment[1] * shear[0]) / (1 + x**6))

    roots, x = [], 1e-3
    while len(roots) < mode:
        step = 1e-3
        while determinant(x) * determinant(x + step) > 0:
            x += step
        roots.append(brentq(determinant, x, x + step, xtol=1e-14))
        x += step
    return roots[-1]


def tip_mass_frequency(
    mass_ratio: float, bending_stiffness: float, beam_mass: float, length: float, mode: int = 1
) -> float:
    """omega (rad/s) of a cantilever with a tip point mass (Blevins)."""
    lam = tip_mass_root(mass_ratio, mode)
    return lam * lam * math.sqrt(bending_stiffness / (beam_mass * length**3))


def uniform_load_elastica(load: float) -> tuple[float, float]:
    """Tip (x/L, y/L) of a horizontal cantilever under a downward dead load q per unit length,
    load = q L^3 / EI (inextensible: EI theta'' = q (L - s) cos theta, theta(0) = theta'(L) = 0)."""
    s = np.linspace(0.0, 1.0, 201)

    def ode(s, y):
        theta, curvature = y
        return np.vstack([curvature, load * (1.0 - s) * np.cos(theta)])

    def boundary(a, b):
        return np.array([a[0], b[1]])

    guess = np.vstack([-load * (s - s**2 + s**3 / 3) / 2, -load * (1 - s) ** 2 / 2])
    solution = solve_bvp(ode, boundary, s, guess, tol=1e-10, max_nodes=100000)
    if not solution.success:
        raise RuntimeError(f"the uniform-load elastica did not converge: {solution.message}")
    fine = np.linspace(0.0, 1.0, 4001)
    theta = solution.sol(fine)[0]
    return float(np.trapezoid(np.cos(theta), fine)), float(np.trapezoid(np.sin(theta), fine))


def follower_elastica(load: float) -> tuple[float, float, float]:
    """Tip (x/L, y/L, angle) of a cantilever along x under a tip force F that stays normal to
    the tip (downward at first), load = F L^2 / EI. EI theta' = (r_L - r) x F, F = -F n_L."""
    s = np.linspace(0.0, 1.0, 201)

    def ode(s, y, p):
        theta, x, z = y
        tip_x, tip_z, tip_angle = p
        fx, fz = load * math.sin(tip_angle), -load * math.cos(tip_angle)
        moment = (tip_x - x) * fz - (tip_z - z) * fx
        return np.vstack([moment, np.cos(theta), np.sin(theta)])

    def boundary(a, b, p):
        return np.array([a[0], a[1], a[2], b[0] - p[2], b[1] - p[0], b[2] - p[1]])

    small = load * (s**2 / 2 - s**3 / 6)  # the small-load shape, deflection F s^2 (3L - s) / 6EI
    guess = np.vstack([-load * (s - s**2 / 2), s, -small])
    p0 = np.array([1.0, -load / 3, -load / 2])
    solution = solve_bvp(ode, boundary, s, guess, p0, tol=1e-10, max_nodes=100000)
    if not solution.success:
        raise RuntimeError(f"the follower elastica did not converge: {solution.message}")
    tip_x, tip_z, tip_angle = solution.p
    return float(tip_x), float(tip_z), float(tip_angle)


def slider_position(crank_angle: np.ndarray, crank: float, rod: float) -> np.ndarray:
    """x of the slider of a rigid slider-crank on the x axis (crank pivot at the origin)."""
    return crank * np.cos(crank_angle) + np.sqrt(rod**2 - (crank * np.sin(crank_angle)) ** 2)


def peaks(
    times: np.ndarray, values: np.ndarray, after: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of the local maxima of a sampled signal after a time."""
    i = np.flatnonzero((values[1:-1] > values[:-2]) & (values[1:-1] >= values[2:])) + 1
    i = i[times[i] > after]
    return times[i], values[i]


def damping_ratio_from_peaks(values: np.ndarray) -> float:
    """zeta from the logarithmic decrement of successive peaks (a least-squares slope)."""
    decrement = -np.polyfit(np.arange(len(values)), np.log(values), 1)[0]
    return float(decrement / math.sqrt(4 * math.pi**2 + decrement**2))
