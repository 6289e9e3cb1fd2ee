"""The deformed beams as lines: centre lines refined inside each element, magnified deformation,
and the smoothed fields on those lines. Shared by the plots, the animation and the VTK files.

Magnification (scale) enlarges the deformation and keeps the rigid motion: each beam has a
frame, the position and slope of one of its points (a pin or clamp on it, else the joint that
hangs it from a beam placed before it, else its start), and a point r(s) is drawn at
r_rigid(s) + scale (r(s) - r_rigid(s)), with r_rigid the beam carried rigidly by its frame. A
beam hung from another one moves with the magnified point it hangs from, so joints stay
closed. scale = 1 draws the computed shape; for a clamped beam, scale magnifies its
displacement as a warp by vector would.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .model import Model, Point
from .probes import point_states

if TYPE_CHECKING:
    from .fields import Fields
    from .result_data import ResultData
    from .system import System

POINTS_PER_ELEMENT = 8  # line segments drawn inside each element


def refined_arc(
    system: System, beam_name: str, per_element: int = POINTS_PER_ELEMENT
) -> np.ndarray:
    """Arc lengths (m) of the drawn points of a beam: per_element segments in each element."""
    beam = system.model.beam(beam_name)
    return np.linspace(0.0, beam.length, beam.elements * per_element + 1)


def positions(system: System, q: np.ndarray, beam_name: str, arc: np.ndarray) -> np.ndarray:
    """r(s) of the arc lengths of one beam for every sample row of q: (samples, points, 2),
    in one point_state kernel call."""
    q = np.atleast_2d(q)
    elements, y = system.locate_arc(beam_name, arc)
    rows = q[:, system.element_dofs[elements]].reshape(-1, system.element_dofs.shape[1])
    out = np.zeros((len(rows), 4))
    system.common.point_state(
        np.ascontiguousarray(rows),
        np.tile(y, len(q)),
        np.ascontiguousarray(np.tile(system.length[elements], len(q))),
        out,
    )
    return out[:, :2].reshape(len(q), len(arc), 2)


def centre_lines(
    system: System, q: np.ndarray, per_element: int = POINTS_PER_ELEMENT
) -> list[np.ndarray]:
    """Each beam's centre line for every sample row of q: (samples, points, 2) per beam."""
    return [
        positions(system, q, b.name, refined_arc(system, b.name, per_element))
        for b in system.model.beams
    ]


@dataclass(frozen=True)
class Placement:
    """Where a beam's frame is (frame) and the point of a beam placed before it that it hangs
    from (parent, None for a beam held by the ground or by nothing)."""

    frame: Point
    parent: Point | None = None


def _placement(model: Model, beam_name: str, placed: set[str]) -> Placement:
    for joint in model.joints:
        if joint.grounded and joint.at.beam == beam_name:
            return Placement(joint.at)
    for joint in model.joints:
        pairs = ((joint.at, joint.other), (joint.other, joint.at)) if joint.other else ()
        for own, other in pairs:
            if own.beam == beam_name and other.beam in placed:
                return Placement(own, other)
    return Placement(Point(beam_name, 0.0))


def placements(model: Model) -> list[Placement]:
    """The frame of every beam in model order (see the module docstring)."""
    placed: set[str] = set()
    out = []
    for beam in model.beams:
        out.append(_placement(model, beam.name, placed))
        placed.add(beam.name)
    return out


class Magnified:
    """Drawn positions of beam points with the deformation magnified by `scale`, for every
    sample row of q (see the module docstring)."""

    def __init__(self, system: System, q: np.ndarray, scale: float = 1.0) -> None:
        self.system, self.q, self.scale = system, np.atleast_2d(q), float(scale)
        self.frames: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}  # origin, tangent, s
        self.offsets: dict[str, np.ndarray] = {}
        for beam, placement in zip(system.model.beams, placements(system.model), strict=True):
            state = point_states(system, self.q, placement.frame)
            tangent = state[:, 2:] / np.linalg.norm(state[:, 2:], axis=1, keepdims=True)
            self.frames[beam.name] = (state[:, :2], tangent, placement.frame.arc_length)
            offset = np.zeros((len(self.q), 2))
            if placement.parent is not None and self.scale != 1.0:
                offset = (
                    self.point(placement.parent)
                    - point_states(system, self.q, placement.parent)[:, :2]
                )
            self.offsets[beam.name] = offset

    def place(self, beam_name: str, arc: np.ndarray, actual: np.ndarray) -> np.ndarray:
        """Drawn positions (samples, points, 2) of the actual positions of arc lengths."""
        if self.scale == 1.0:
            return actual
        origin, tangent, s_frame = self.frames[beam_name]
        along = (np.asarray(arc) - s_frame)[None, :, None]
        rigid = origin[:, None, :] + along * tangent[:, None, :]
        return self.offsets[beam_name][:, None, :] + rigid + self.scale * (actual - rigid)

    def line(self, beam_name: str, arc: np.ndarray) -> np.ndarray:
        """The drawn line of one beam at arc lengths: (samples, points, 2)."""
        return self.place(beam_name, arc, positions(self.system, self.q, beam_name, arc))

    def lines(self, per_element: int = POINTS_PER_ELEMENT) -> list[np.ndarray]:
        """Every beam's drawn centre line (samples, points, 2), in model order."""
        return [
            self.line(b.name, refined_arc(self.system, b.name, per_element))
            for b in self.system.model.beams
        ]

    def point(self, point: Point) -> np.ndarray:
        """The drawn position (samples, 2) of one beam point."""
        arc = np.array([point.arc_length])
        return self.line(point.beam, arc)[:, 0]


def nodal_on_arc(fields: Fields, name: str, beam_index: int, arc: np.ndarray) -> np.ndarray:
    """A smoothed nodal field linearly interpolated to arc lengths of one beam: (samples, points)."""
    mask = fields.nodal_beam == beam_index
    nodes = fields.nodal_arc_length[mask]
    values = fields.nodal[name][:, mask]
    k = np.clip(np.searchsorted(nodes, arc, side="right") - 1, 0, len(nodes) - 2)
    weight = (np.asarray(arc) - nodes[k]) / (nodes[k + 1] - nodes[k])
    return values[:, k] * (1.0 - weight) + values[:, k + 1] * weight


def mode_keys(result: ResultData) -> tuple[str, str]:
    """(shapes, values) keys of a result's modes: natural modes, or buckling modes."""
    if result.analysis == "buckling":
        return "buckling_modes", "buckling_factors"
    return "mode_shapes", "frequencies_hz"


def mode_vectors(result: ResultData) -> np.ndarray:
    """Mode shapes (natural or buckling) as full-coordinate rows (modes, n_full), whatever
    layout the solver used."""
    system = result.system
    shapes_key, values_key = mode_keys(result)
    shapes = np.asarray(result.extra.get(shapes_key, np.zeros((0, system.n_full))), float)
    count = len(np.ravel(result.extra.get(values_key, [])))
    if shapes.ndim != 2:
        return np.zeros((0, system.n_full))
    if shapes.shape[0] != count and shapes.shape[1] == count:
        shapes = shapes.T
    if shapes.shape[1] == system.n and system.n != system.n_full:
        shapes = (system.D @ shapes.T).T
    return shapes


MODE_DRAWING_SPAN = 0.15  # a mode is drawn with its largest displacement this share of the span


def mode_amplitude(result: ResultData, vector: np.ndarray) -> float:
    """The factor that draws a mode shape with its largest displacement MODE_DRAWING_SPAN of
    the model's span (mode shapes are mass-normalized, their size has no meaning of its own)."""
    reference = result.q[0]
    base = centre_lines(result.system, reference)
    moved = centre_lines(result.system, reference + vector)
    span = max(max(float(np.ptp(line[0], axis=0).max()) for line in base), 1e-9)
    largest = max(float(np.abs(m - b).max()) for m, b in zip(moved, base, strict=True))
    return MODE_DRAWING_SPAN * span / max(largest, 1e-300)


def limits(
    lines: list[np.ndarray], margin: float = 0.08
) -> tuple[tuple[float, float], tuple[float, float]]:
    """x and y limits that hold every point of the lines, with a margin of the span."""
    points = np.concatenate([line.reshape(-1, 2) for line in lines])
    points = points[np.all(np.isfinite(points), axis=1)]
    if not len(points):
        return (-1.0, 1.0), (-1.0, 1.0)
    low, high = points.min(axis=0), points.max(axis=0)
    pad = margin * max(float(np.max(high - low)), 1e-9)
    return (low[0] - pad, high[0] + pad), (low[1] - pad, high[1] + pad)
