"""Curved stress-free reference shapes: the circular arc of a beam between its start and end.

An arc is given by its signed radius (positive: it turns left, counter-clockwise, from start
to end; the arc of at most 180 degrees) or by a third point it passes through (any arc short of
a full circle). Resolved against the beam's start and end it is an :class:`ArcGeometry`: centre,
radius, the angle of the start seen from the centre and the signed sweep. The beam's arc
length parameter s runs from the start; position, unit tangent and curvature follow in closed
form, and the element nodes of the beam sit on the arc with tangent slopes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Pair = tuple[float, float]


@dataclass(frozen=True)
class Arc:
    """A circular reference shape: exactly one of `radius` (m, signed) and `through` ([x, y])."""

    radius: float | None = None
    through: Pair | None = None

    def __post_init__(self) -> None:
        if (self.radius is None) == (self.through is None):
            raise ValueError("an arc takes exactly one of radius and through")
        if self.radius is not None:
            radius = float(self.radius)
            if not math.isfinite(radius) or radius == 0.0:
                raise ValueError(f"the arc radius must be a finite non-zero number, got {radius}")
            object.__setattr__(self, "radius", radius)
        else:
            try:
                x, y = (float(v) for v in self.through)
            except (TypeError, ValueError):
                raise ValueError(f"through must be a point [x, y], got {self.through!r}") from None
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError(f"through must be a finite point, got {self.through!r}")
            object.__setattr__(self, "through", (x, y))

    def resolve(self, start: Pair, end: Pair) -> ArcGeometry:
        """The arc from start to end; ValueError when the points admit none, or none that double
        precision represents (an arc so flat that its centre is lost to round-off)."""
        a, b = np.asarray(start, float), np.asarray(end, float)
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                if self.radius is not None:
                    geometry = _from_radius(a, b, self.radius)
                else:
                    geometry = _through(a, b, np.asarray(self.through, float))
                ends = geometry.position_at(np.array([0.0, geometry.length]))
        except (OverflowError, FloatingPointError):
            raise ValueError("the arc's numbers overflow: give a smaller radius or point") from None
        chord = float(np.hypot(*(b - a)))
        miss = max(float(np.hypot(*(ends[0] - a))), float(np.hypot(*(ends[1] - b))))
        if not (geometry.length > 0 and miss <= 1e-9 * chord):
            raise ValueError(
                f"the arc (radius {geometry.radius:.6g} m) is too flat for its chord of {chord:g} m "
                "to be represented: use a straight beam"
            )
        return geometry


@dataclass(frozen=True)
class ArcGeometry:
    """centre (m), radius (m, > 0), start_angle (rad, of the start seen from the centre) and
    sweep (rad, signed: positive counter-clockwise)."""

    centre: tuple[float, float]
    radius: float
    start_angle: float
    sweep: float

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep)

    @property
    def curvature(self) -> float:
        """Signed curvature of the reference (1/m): positive when it turns counter-clockwise."""
        return math.copysign(1.0 / self.radius, self.sweep)

    def angle_at(self, s: np.ndarray | float) -> np.ndarray:
        return self.start_angle + np.asarray(s, float) * self.curvature

    def position_at(self, s: np.ndarray | float) -> np.ndarray:
        """Points of the arc at arc lengths s, shaped (..., 2)."""
        phi = self.angle_at(s)
        return np.stack(
            [
                self.centre[0] + self.radius * np.cos(phi),
                self.centre[1] + self.radius * np.sin(phi),
            ],
            axis=-1,
        )

    def tangent_at(self, s: np.ndarray | float) -> np.ndarray:
        """Unit tangents (direction of increasing s) at arc lengths s, shaped (..., 2)."""
        phi = self.angle_at(s)
        turn = math.copysign(1.0, self.sweep)
        return np.stack([-turn * np.sin(phi), turn * np.cos(phi)], axis=-1)


def _from_radius(start: np.ndarray, end: np.ndarray, radius: float) -> ArcGeometry:
    chord = end - start
    c = float(np.hypot(*chord))
    if c == 0.0:
        raise ValueError("an arc by radius needs distinct start and end")
    r = abs(radius)
    if r < c / 2 * (1 - 1e-12):
        raise ValueError(
            f"the arc radius {r:g} m is shorter than half the chord ({c / 2:g} m): no such arc"
        )
    half = math.asin(min(c / (2 * r), 1.0))
    turn = math.copysign(1.0, radius)
    normal = np.array([-chord[1], chord[0]]) / c  # left of the chord
    offset = math.sqrt(max(r * r - c * c / 4, 0.0))
    centre = (start + end) / 2 + turn * offset * normal
    start_angle = math.atan2(start[1] - centre[1], start[0] - centre[0])
    return ArcGeometry((float(centre[0]), float(centre[1])), r, start_angle, turn * 2 * half)


def _through(start: np.ndarray, end: np.ndarray, middle: np.ndarray) -> ArcGeometry:
    """The circle through three points, swept from start to end through `middle`."""
    (ax, ay), (bx, by), (cx, cy) = start, middle, end
    d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    scale = max(float(np.hypot(*(middle - start))), float(np.hypot(*(end - middle))), 1e-300)
    if abs(d) <= 1e-12 * scale**2:
        raise ValueError("the through point lies on the line from start to end: no arc")
    ux = (
        (ax * ax + ay * ay) * (by - cy)
        + (bx * bx + by * by) * (cy - ay)
        + (cx * cx + cy * cy) * (ay - by)
    ) / d
    uy = (
        (ax * ax + ay * ay) * (cx - bx)
        + (bx * bx + by * by) * (ax - cx)
        + (cx * cx + cy * cy) * (bx - ax)
    ) / d
    centre = np.array([ux, uy])
    r = float(np.hypot(*(start - centre)))
    if float(np.hypot(*(end - start))) <= 1e-12 * r:
        raise ValueError("an arc through a point needs distinct start and end")

    def angle(p: np.ndarray) -> float:
        return math.atan2(p[1] - centre[1], p[0] - centre[0])

    a0 = angle(start)
    counter = (angle(end) - a0) % (2 * math.pi)  # sweep going counter-clockwise
    via = (angle(middle) - a0) % (2 * math.pi)
    sweep = counter if via < counter else counter - 2 * math.pi
    return ArcGeometry((float(ux), float(uy)), r, a0, sweep)
