"""Section fields along every beam: axial strain, curvature, N and M for every stored sample.

At the Gauss points of each element (the manifest's field points, the 2-point rule), where a
cubic ANCF element's curvature and moment are most accurate; node values of a cubic element
jump between neighbours and miss the boundary values. Plus a smoothed nodal field for plots: per
beam, the continuous piecewise-linear field through the nodes that fits the Gauss values best
(least squares), with the natural boundary values the physics knows: M = 0 and curvature = 0
at a beam end that transmits no moment (free, pinned or revolute, no moment load there), and
N = 0 and strain = 0 at a free end (no joint, no load there).

The Gauss values come from the generated ``section_at`` kernel, one vectorized call per
element formulation and chunk of samples; the smoothing is one banded solve per beam and field
for all samples at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from .. import kernels
from .element_inputs import kernel_inputs
from .model import N_DOF, Model, Point
from .probes import sample_chunks
from .quantities import FIELD_ALIASES, FIELD_NAMES

if TYPE_CHECKING:
    from .system import System

MOMENT_FIELDS = ("curvature", "bending_moment")  # zero where a beam end transmits no moment
AXIAL_FIELDS = ("axial_strain", "normal_force")  # zero at a free end


@dataclass(frozen=True)
class Fields:
    """Section fields along every beam, for every stored sample.

    beams: the beam names in model order. At the Gauss points (P of them, element by element
    in model order): gauss_beam (P,) the beam index, gauss_arc_length (P,) the arc length (m)
    along the reference beam, gauss[name] (samples, P). Smoothed at the nodes (each beam's
    elements + 1 nodes, beam by beam): nodal_beam, nodal_arc_length (m) and nodal[name].
    Names (FIELD_NAMES): axial_strain (-), curvature (1/m), normal_force N (N),
    bending_moment M (N m); short names (FIELD_ALIASES): strain, curvature, N, M.
    """

    beams: tuple[str, ...]
    gauss_beam: np.ndarray
    gauss_arc_length: np.ndarray
    gauss: dict[str, np.ndarray]
    nodal_beam: np.ndarray
    nodal_arc_length: np.ndarray
    nodal: dict[str, np.ndarray]

    def arrays(self) -> dict[str, np.ndarray]:
        """The fields as result.npz stores them: gauss_<name>, nodal_<name> and their places."""
        out = {
            "gauss_beam": self.gauss_beam,
            "gauss_arc_length": self.gauss_arc_length,
            "nodal_beam": self.nodal_beam,
            "nodal_arc_length": self.nodal_arc_length,
        }
        out.update({f"gauss_{name}": values for name, values in self.gauss.items()})
        out.update({f"nodal_{name}": values for name, values in self.nodal.items()})
        return out

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], beams: tuple[str, ...]) -> Fields | None:
        """The fields stored in result arrays, or None when they are not there."""
        if "gauss_arc_length" not in arrays:
            return None

        def named(prefix: str) -> dict[str, np.ndarray]:
            places = ("beam", "arc_length")
            return {
                key.removeprefix(prefix): value
                for key, value in arrays.items()
                if key.startswith(prefix) and key.removeprefix(prefix) not in places
            }

        return cls(
            tuple(beams),
            np.asarray(arrays["gauss_beam"]),
            np.asarray(arrays["gauss_arc_length"]),
            named("gauss_"),
            np.asarray(arrays["nodal_beam"]),
            np.asarray(arrays["nodal_arc_length"]),
            named("nodal_"),
        )

    def along(
        self, beam: str, name: str, sample: int = -1, where: str = "gauss"
    ) -> tuple[np.ndarray, np.ndarray]:
        """(arc length in m, values) of one field along one beam at one sample.

        name: a field name or its short name (strain, curvature, N, M); where: "gauss" or "nodal".
        """
        name = field_name(name)
        index = self.beams.index(beam)
        if where == "gauss":
            mask = self.gauss_beam == index
            return self.gauss_arc_length[mask], self.gauss[name][sample, mask]
        mask = self.nodal_beam == index
        return self.nodal_arc_length[mask], self.nodal[name][sample, mask]


def field_name(name: str) -> str:
    """The field of a name or short name; ValueError naming the allowed ones."""
    name = FIELD_ALIASES.get(name, name)
    if name not in FIELD_NAMES:
        allowed = ", ".join([*FIELD_ALIASES, *FIELD_NAMES])
        raise ValueError(f"unknown field {name!r}; allowed: {allowed}")
    return name


def gauss_values(system: System, q: np.ndarray) -> np.ndarray:
    """[strain, curvature, N, M] at the field points of every element: (samples, elements, G, 4)."""
    points = np.asarray(kernels.field_points())
    samples, ne, g = len(q), system.n_elements, len(points)
    out = np.zeros((samples, ne, g, 4))
    for group in system.groups:
        k = group.elements
        kernel = group.module.section_at
        each = np.repeat(np.arange(len(k)), g)  # the group's rows, each at its g points
        for chunk in sample_chunks(samples, len(k) * g):
            m = chunk.stop - chunk.start
            rows = q[chunk][:, system.element_dofs[k]]  # (m, len(k), 8)
            rows = np.repeat(rows[:, :, None, :], g, axis=2).reshape(-1, N_DOF)
            n = len(rows)
            section = np.zeros((n, 4))
            kernel(
                np.ascontiguousarray(rows),
                np.tile(points, m * len(k)),
                *kernel_inputs(system, group, kernel, each, m),
                section,
            )
            out[chunk][:, k] = section.reshape(m, len(k), g, 4)
    return out


def _end_points(model: Model, beam_name: str) -> list[list[str]]:
    """What acts at each end of a beam (start, end): joint types and load types."""
    beam = model.beam(beam_name)
    tolerance = 1e-12 * beam.length
    ends: list[list[str]] = [[], []]

    def mark(point: Point | None, what: str) -> None:
        if point is None or point.beam != beam_name:
            return
        for end, s in enumerate((0.0, beam.length)):
            if abs(point.arc_length - s) <= tolerance:
                ends[end].append(what)

    for joint in model.joints:
        for point in (joint.at, joint.other):
            mark(point, "slope joint" if joint.holds_slope else "joint")
    for load in model.loads:
        mark(load.at, f"{load.type} load")
    return ends


def boundary_zeros(model: Model, beam_name: str) -> tuple[set[str], set[str]]:
    """The fields that vanish at the start and at the end of a beam (natural boundary values)."""
    zeros: list[set[str]] = []
    for acting in _end_points(model, beam_name):
        fields: set[str] = set()
        if "slope joint" not in acting and "moment load" not in acting:
            fields.update(MOMENT_FIELDS)
        if not acting:
            fields.update(AXIAL_FIELDS)
        zeros.append(fields)
    return zeros[0], zeros[1]


def smooth(values: np.ndarray, points: np.ndarray, zero_start: bool, zero_end: bool) -> np.ndarray:
    """The continuous piecewise-linear nodal field that fits values (samples, elements, G) at
    the points Y (G,) of equal elements best in least squares; (samples, elements + 1).

    zero_start / zero_end: the first / last node value is 0. One SPD tridiagonal matrix serves
    every sample: a single banded solve with one right-hand side per sample.
    """
    samples, ne, _ = values.shape
    left, right = 1.0 - points, points
    block = np.array([[left @ left, left @ right], [left @ right, right @ right]])
    diagonal = np.zeros(ne + 1)
    diagonal[:-1] += block[0, 0]
    diagonal[1:] += block[1, 1]
    upper = np.full(ne, block[0, 1])
    rhs = np.zeros((ne + 1, samples))
    rhs[:-1] += (values @ left).T
    rhs[1:] += (values @ right).T
    for fixed, node, coupling in ((zero_start, 0, 0), (zero_end, ne, ne - 1)):
        if fixed:
            diagonal[node], upper[coupling], rhs[node] = 1.0, 0.0, 0.0
    banded = np.zeros((2, ne + 1))
    banded[0, 1:], banded[1] = upper, diagonal
    return scipy.linalg.solveh_banded(banded, rhs).T


def compute_fields(system: System, q: np.ndarray) -> Fields:
    """The fields of every sample row of full coordinates q."""
    q = np.atleast_2d(np.asarray(q, float))
    points = np.asarray(kernels.field_points())
    values = gauss_values(system, q)  # (samples, elements, G, 4)
    model = system.model
    local = np.concatenate([np.arange(b.elements) for b in model.beams])
    gauss_arc = ((local[:, None] + points[None, :]) * system.length[:, None]).ravel()
    gauss_beam = np.repeat(system.element_beam, len(points))
    nodal: dict[str, list[np.ndarray]] = {name: [] for name in FIELD_NAMES}
    for b, beam in enumerate(model.beams):
        elements = system.element_beam == b
        zero_start, zero_end = boundary_zeros(model, beam.name)
        for i, name in enumerate(FIELD_NAMES):
            nodal[name].append(
                smooth(values[..., i][:, elements], points, name in zero_start, name in zero_end)
            )
    return Fields(
        tuple(b.name for b in model.beams),
        gauss_beam,
        gauss_arc,
        {name: values[..., i].reshape(len(q), -1) for i, name in enumerate(FIELD_NAMES)},
        np.concatenate([np.full(b.elements + 1, i) for i, b in enumerate(model.beams)]),
        np.concatenate([np.linspace(0.0, b.length, b.elements + 1) for b in model.beams]),
        {name: np.concatenate(parts, axis=1) for name, parts in nodal.items()},
    )
