"""Staged generalized forces: a force written in a few linear measures of the coordinates.

The machine kernels (damping, bodies, follower and distributed loads, servos) are generalized
forces Q = sum_j P_j g_j, where each measure m_j = g_j . x is linear in the coordinates x (a
Cartesian component of r or r' at a point: g_j is a row of S(Y) or S'(Y)/l), and P_j is a
function of the measures, of their rates mdot_j = g_j . xdot and accelerations mddot_j =
g_j . xddot. The chain rule then gives every Jacobian from the small Jacobians of P in the
measures:

    dQ/dx = sum_ij dP_j/dm_i g_j g_i^T,   dQ/dxdot = sum_ij dP_j/dmdot_i g_j g_i^T,   ...

so SymPy differentiates P in a handful of scalars and the assembly into 8 x 8 (or 16 x 16)
blocks is exact. Every piece comes from SymPy; nothing is written by hand.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from ..program import Assignment
from . import element
from .element import N_DOF, Y


@dataclass(frozen=True)
class LinearMeasure:
    """m = g . x for the coordinates, with its rate and acceleration symbols."""

    value: sp.Symbol
    rate: sp.Symbol
    acceleration: sp.Symbol
    gradient: tuple[sp.Expr, ...]  # g over the kernel's coordinates


def shape_rows(length: sp.Expr, at: sp.Expr) -> tuple[list[list[sp.Expr]], list[list[sp.Expr]]]:
    """Rows of S(Y) and S'(Y)/l (r and r' = dr/dx) at Y = at, over the 8 element coordinates."""
    s = element.shape_matrix(length)
    slope = s.diff(Y) / length
    rows = [[sp.expand(s[i, k].subs(Y, at)) for k in range(N_DOF)] for i in range(2)]
    slopes = [[sp.expand(slope[i, k].subs(Y, at)) for k in range(N_DOF)] for i in range(2)]
    return rows, slopes


def curvature_rows(length: sp.Expr, at: sp.Expr) -> list[list[sp.Expr]]:
    """Rows of S''(Y)/l^2 (r'' = d2r/dx2) at Y = at."""
    s = element.shape_matrix(length).diff(Y, 2) / length**2
    return [[sp.expand(s[i, k].subs(Y, at)) for k in range(N_DOF)] for i in range(2)]


def measures(
    name: str,
    rows: Sequence[Sequence[sp.Expr]],
    coordinates: Sequence[sp.Symbol],
    rates: Sequence[sp.Symbol] | None = None,
    accelerations: Sequence[sp.Symbol] | None = None,
    offset: int = 0,
    size: int = N_DOF,
) -> tuple[list[Assignment], list[LinearMeasure]]:
    """Measures m_i = rows[i] . x (x: the `coordinates`, placed at `offset` of `size` kernel
    coordinates), with the definitions of their values, rates and accelerations."""
    definitions, out = [], []
    for i, row in enumerate(rows):
        gradient = [sp.Integer(0)] * size
        for k, c in enumerate(row):
            gradient[offset + k] = c
        symbols = [sp.Symbol(f"{name}{i}{suffix}", real=True) for suffix in ("", "d", "dd")]
        for symbol, source in zip(symbols, (coordinates, rates, accelerations), strict=True):
            if source is not None:
                definitions.append(
                    Assignment(
                        symbol,
                        sum((c * x for c, x in zip(row, source, strict=True)), sp.Integer(0)),
                    )
                )
        out.append(LinearMeasure(*symbols, tuple(gradient)))
    return definitions, out


def rate_of(expression: sp.Expr, measures_: Sequence[LinearMeasure]) -> sp.Expr:
    """d/dt of a function of the measures: sum_j d expression/dm_j mdot_j."""
    return sum((sp.diff(expression, m.value) * m.rate for m in measures_), sp.Integer(0))


def acceleration_of(expression: sp.Expr, measures_: Sequence[LinearMeasure]) -> sp.Expr:
    """d2/dt2 of a function of the measures (linear measures: no second derivative of g)."""
    first = rate_of(expression, measures_)
    return sum(
        (
            sp.diff(first, m.value) * m.rate + sp.diff(expression, m.value) * m.acceleration
            for m in measures_
        ),
        sp.Integer(0),
    )


def generalized_force(
    coefficients: Sequence[sp.Expr], measures_: Sequence[LinearMeasure]
) -> dict[tuple[int, ...], sp.Expr]:
    """Q_k = sum_j P_j g_j[k] (the output entries of a force)."""
    size = len(measures_[0].gradient)
    return {
        (k,): sum(
            (p * m.gradient[k] for p, m in zip(coefficients, measures_, strict=True)), sp.Integer(0)
        )
        for k in range(size)
    }


def jacobian(
    coefficients: Sequence[sp.Expr],
    measures_: Sequence[LinearMeasure],
    variable: str,
    symmetric: bool = False,
) -> dict[tuple[int, int], sp.Expr]:
    """dQ/dx (variable "value"), dQ/dxdot ("rate") or dQ/dxddot ("acceleration"):
    sum_ij dP_j/dv_i g_j g_i^T; only the upper triangle when symmetric."""
    size = len(measures_[0].gradient)
    small = [
        [sp.diff(p, getattr(mi, variable)) for mi in measures_] for p in coefficients
    ]  # small[j][i] = dP_j / dv_i
    out = {}
    for k in range(size):
        for c in range(k if symmetric else 0, size):
            total = sp.Integer(0)
            for j, mj in enumerate(measures_):
                if mj.gradient[k] == 0:
                    continue
                for i, mi in enumerate(measures_):
                    if small[j][i] != 0 and mi.gradient[c] != 0:
                        total += small[j][i] * mj.gradient[k] * mi.gradient[c]
            out[(k, c)] = total
    return out


def unit_frame(p: sp.Matrix) -> tuple[sp.Matrix, sp.Matrix]:
    """Unit tangent t = p/|p| and normal n = (-t_y, t_x) of a slope p."""
    norm = sp.sqrt(p.dot(p))
    tangent = p / norm
    return tangent, sp.Matrix([-tangent[1], tangent[0]])
