"""Joints as linear equations C qt = b in the absolute coordinates, and their elimination.

r(s) = S(Y) e is linear in the element coordinates e, so every joint of the model is a set of
linear rows. Sparse Gauss-Jordan elimination makes one coordinate dependent per row, giving
qt = D qbar + P b: the independent coordinates qbar are a subset of qt and D keeps the
sparsity of the chain.

A driven clamp (a clamp with a prescribed rotation theta(t)) sits at a node whose slope pair
is expressed in the rotating frame of the drive, r' = R(theta(t)) w ("rotated nodes", see
System.frames): the coordinates qt hold w, and q = T(t) qt. In qt the driven clamp is the
constant row of a plain clamp (n0 . w = 0, the root stretches) or, with `stretch = false`,
w = t0 (the whole slope prescribed). So D, P and b are constant; all the time dependence of
the joints is in T(t).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps

from .errors import ModelError
from .model import Model, Point

#: (element dofs, S(Y) 2x8, S'(Y) 2x8) of a beam point
PointRows = Callable[[Point], tuple[np.ndarray, np.ndarray, np.ndarray]]


def rotation_matrix(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass
class ConstraintRow:
    """One linear joint equation sum_k c_k qt_k = b."""

    coefficients: dict[int, float]
    value: float = 0.0  # constant right-hand side
    joint: int = -1
    slope_direction: np.ndarray | None = None  # rows on r': the row reads slope_direction . r'


def _reference_tangent(beam, slope_rows: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Unit tangent of the reference at a point: a straight beam's direction, or a curved beam's
    interpolated reference slope there (so that the reference satisfies the joint exactly)."""
    if not beam.curved:
        return beam.direction
    slope = slope_rows @ reference
    return slope / np.hypot(*slope)


def _add(target: dict[int, float], dofs: np.ndarray, values: np.ndarray, sign: float) -> None:
    for d, c in zip(dofs, values, strict=True):
        target[int(d)] = target.get(int(d), 0.0) + sign * c


def constraint_rows(
    model: Model, point_rows: PointRows, q_reference: np.ndarray
) -> list[ConstraintRow]:
    """The linear rows of every joint of the model, in joint order."""
    rows: list[ConstraintRow] = []
    for j, joint in enumerate(model.joints):
        dofs_a, s_a, sp_a = point_rows(joint.at)
        beam_a = model.beam(joint.at.beam)
        if joint.type == "slider":
            # n . (r - r0) = 0 with n the normal of the line: the point moves along it only.
            dx, dy = joint.direction
            normal = np.array([-dy, dx]) / math.hypot(dx, dy)
            target = float(normal @ (q_reference[dofs_a] @ s_a.T))
            rows.append(
                ConstraintRow(dict(zip(dofs_a, normal @ s_a, strict=True)), target, joint=j)
            )
            continue
        tangent_a = _reference_tangent(beam_a, sp_a, q_reference[dofs_a])
        if joint.grounded:
            target = q_reference[dofs_a] @ s_a.T  # reference position of the point
            for i in range(2):
                rows.append(
                    ConstraintRow(dict(zip(dofs_a, s_a[i], strict=True)), float(target[i]), joint=j)
                )
            if joint.type == "clamp" and (joint.rotation is None or joint.stretch):
                # Hold the direction of the slope only (n0 . r' = 0), so the root can stretch;
                # a driven clamp's row reads n0 . w = 0 in the rotating frame of its node.
                normal = np.array([-tangent_a[1], tangent_a[0]])
                coefficients = dict(zip(dofs_a, normal @ sp_a, strict=True))
                rows.append(ConstraintRow(coefficients, 0.0, joint=j, slope_direction=normal))
            elif joint.type == "clamp":
                # stretch = false: the whole slope w = t0, i.e. r' = R(theta(t)) t0, which also
                # holds the stretch at the root at 1.
                for i in range(2):
                    coefficients = dict(zip(dofs_a, sp_a[i], strict=True))
                    rows.append(
                        ConstraintRow(
                            coefficients,
                            float(tangent_a[i]),
                            joint=j,
                            slope_direction=np.eye(2)[i],
                        )
                    )
            continue
        dofs_b, s_b, sp_b = point_rows(joint.other)
        gap = np.hypot(*(q_reference[dofs_a] @ s_a.T - q_reference[dofs_b] @ s_b.T))
        scale = max(model.beam(joint.at.beam).length, model.beam(joint.other.beam).length)
        if gap > 1e-9 * scale:
            raise ModelError(
                f"{joint.describe()}: the two points are {gap:.6g} m apart in the reference shape; "
                "a joint must connect coincident points",
                ("joints", j),
            )
        for i in range(2):
            coefficients: dict[int, float] = {}
            _add(coefficients, dofs_a, s_a[i], 1.0)
            _add(coefficients, dofs_b, s_b[i], -1.0)
            rows.append(ConstraintRow(coefficients, joint=j))
        if joint.type == "weld":
            beam_b = model.beam(joint.other.beam)
            tangent_b = _reference_tangent(beam_b, sp_b, q_reference[dofs_b])
            angle_a = math.atan2(tangent_a[1], tangent_a[0]) if beam_a.curved else beam_a.angle
            angle_b = math.atan2(tangent_b[1], tangent_b[0]) if beam_b.curved else beam_b.angle
            turn = rotation_matrix(angle_b - angle_a) @ sp_a  # r'_b = R(phi0) r'_a
            for i in range(2):
                coefficients = {}
                _add(coefficients, dofs_b, sp_b[i], 1.0)
                _add(coefficients, dofs_a, turn[i], -1.0)
                rows.append(ConstraintRow(coefficients, joint=j))
    return rows


@dataclass(frozen=True)
class Elimination:
    """qt = D qbar + P b: the outcome of eliminating the joint rows."""

    D: sps.csr_matrix  # (n_full, n)
    P: sps.csr_matrix  # (n_full, rows)
    independent: np.ndarray  # full index of every independent coordinate
    reduced_index: np.ndarray  # reduced index of every full coordinate, -1 if dependent
    b_constant: np.ndarray  # the right-hand side of every row

    @property
    def n(self) -> int:
        return len(self.independent)

    @property
    def selection(self) -> bool:
        """True when the joints only fix or share coordinates (D is a 0/1 selection)."""
        return self.D.nnz == self.n


def eliminate(rows: list[ConstraintRow], n_full: int, model: Model) -> Elimination:
    """Sparse Gauss-Jordan: each row makes one coordinate dependent; raises ModelError."""
    dependent: dict[int, tuple[dict[int, float], dict[int, float]]] = {}
    for r, row in enumerate(rows):
        coefficients: dict[int, float] = {}
        rhs: dict[int, float] = {r: 1.0}
        for col, c in row.coefficients.items():
            if col in dependent:
                terms, b_terms = dependent[col]
                for k, v in terms.items():
                    coefficients[k] = coefficients.get(k, 0.0) + c * v
                for k, v in b_terms.items():
                    rhs[k] = rhs.get(k, 0.0) - c * v
            else:
                coefficients[col] = coefficients.get(col, 0.0) + c
        scale = max((abs(v) for v in coefficients.values()), default=0.0)
        coefficients = {k: v for k, v in coefficients.items() if abs(v) > 1e-13 * scale}
        if not coefficients:
            joint = model.joints[row.joint]
            raise ModelError(
                f"joint {row.joint} ({joint.describe()}) repeats a constraint that other joints "
                "already impose; remove the redundant joint",
                ("joints", row.joint),
            )
        pivot = max(coefficients, key=lambda k: (abs(coefficients[k]), k))
        a = coefficients.pop(pivot)
        terms = {k: -v / a for k, v in coefficients.items()}
        b_terms = {k: v / a for k, v in rhs.items()}
        for col, (t, bt) in dependent.items():  # substitute the new pivot everywhere
            if pivot in t:
                c = t.pop(pivot)
                for k, v in terms.items():
                    t[k] = t.get(k, 0.0) + c * v
                for k, v in b_terms.items():
                    bt[k] = bt.get(k, 0.0) + c * v
                dependent[col] = (t, bt)
        dependent[pivot] = (terms, b_terms)
    independent = np.array([k for k in range(n_full) if k not in dependent], dtype=np.intp)
    n = len(independent)
    if n == 0:
        raise ModelError("the joints fix every coordinate: nothing is left to move", ("joints",))
    reduced_index = np.full(n_full, -1, dtype=np.intp)
    reduced_index[independent] = np.arange(n)
    d_rows, d_cols, d_vals = list(independent), list(range(n)), [1.0] * n
    p_rows, p_cols, p_vals = [], [], []
    for col in sorted(dependent):
        terms, b_terms = dependent[col]
        for k, v in sorted(terms.items()):
            d_rows.append(col)
            d_cols.append(int(reduced_index[k]))
            d_vals.append(v)
        for k, v in sorted(b_terms.items()):
            p_rows.append(col)
            p_cols.append(k)
            p_vals.append(v)
    return Elimination(
        sps.csr_matrix((d_vals, (d_rows, d_cols)), shape=(n_full, n)),
        sps.csr_matrix((p_vals, (p_rows, p_cols)), shape=(n_full, len(rows))),
        independent,
        reduced_index,
        np.array([row.value for row in rows]),
    )
