"""ParaView time series of a Result: a .pvd collection plus one VTK XML .vtu file per frame.

Each frame is an unstructured grid: the points are the centre lines refined inside each element
(POINTS_PER_ELEMENT segments), each beam a polyline of line cells (VTK_LINE, which every VTK
reader, meshio included, reads). Point data: arc_length (m), beam (index in model order),
displacement (m) and velocity (m/s) as 3-vectors, and every smoothed nodal field of the
result (nodal_<name>: axial_strain, curvature, normal_force, bending_moment, and any field a
new feature adds) interpolated linearly along the beam. Cell data: beam, element. Field data:
TimeValue. Arrays are base64-encoded little-endian binary (VTK's "binary" format, UInt64
headers); only numpy is needed.
"""

from __future__ import annotations

import base64
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

import numpy as np

from .geometry import POINTS_PER_ELEMENT, nodal_on_arc, positions, refined_arc

if TYPE_CHECKING:
    from .result_data import ResultData

VTK_LINE = 3
FRAMES_PER_BATCH = 64  # samples whose points and data are computed in one go
TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.int64): "Int64", np.dtype(np.uint8): "UInt8"}


def _encode(values: np.ndarray) -> str:
    data = np.ascontiguousarray(values).astype(values.dtype.newbyteorder("<"), copy=False)
    raw = data.tobytes()
    return base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")


def _data_array(name: str, values: np.ndarray) -> str:
    values = np.asarray(values)
    if values.dtype.kind == "f":
        values = values.astype(np.float64)
    elif values.dtype.kind in "iu" and values.dtype != np.uint8:
        values = values.astype(np.int64)
    components = 1 if values.ndim == 1 else values.shape[1]
    return (
        f'<DataArray type="{TYPES[values.dtype]}" Name={quoteattr(name)} '
        f'NumberOfComponents="{components}" format="binary">{_encode(values)}</DataArray>'
    )


def _vec3(xy: np.ndarray) -> np.ndarray:
    return np.c_[xy, np.zeros(len(xy))]


class Grid:
    """The refined points and line cells of a result's beams, and their per-frame data."""

    def __init__(self, result: ResultData, per_element: int = POINTS_PER_ELEMENT) -> None:
        self.result = result
        system = result.system
        self.arcs = [refined_arc(system, b.name, per_element) for b in system.model.beams]
        sizes = [len(a) for a in self.arcs]
        starts = np.cumsum([0, *sizes[:-1]])
        self.connectivity = np.concatenate(
            [
                np.c_[s + np.arange(n - 1), s + np.arange(1, n)].ravel()
                for s, n in zip(starts, sizes, strict=True)
            ]
        ).astype(np.int64)
        count = sum(n - 1 for n in sizes)
        self.cell_beam = np.concatenate([np.full(n - 1, b) for b, n in enumerate(sizes)]).astype(
            np.int64
        )
        first = np.cumsum([0, *[b.elements for b in system.model.beams][:-1]])
        self.cell_element = np.concatenate(
            [
                f + np.repeat(np.arange(b.elements), per_element)
                for f, b in zip(first, system.model.beams, strict=True)
            ]
        ).astype(np.int64)
        self.offsets = 2 * np.arange(1, count + 1, dtype=np.int64)
        self.point_beam = np.concatenate([np.full(n, b) for b, n in enumerate(sizes)]).astype(
            np.int64
        )
        self.point_arc = np.concatenate(self.arcs)
        reference = result.system.q_reference[None, :]
        self.reference = np.concatenate(
            [
                positions(system, reference, b.name, a)[0]
                for b, a in zip(system.model.beams, self.arcs, strict=True)
            ]
        )

    def point_data(self, samples: np.ndarray) -> tuple[np.ndarray, list[dict[str, np.ndarray]]]:
        """Points (samples, points, 2) and point data of several samples: one kernel call per
        beam and array for all of them."""
        result, system = self.result, self.result.system
        pairs = list(zip(system.model.beams, self.arcs, strict=True))
        xy = np.concatenate(
            [positions(system, result.q[samples], b.name, a) for b, a in pairs], axis=1
        )
        shared = {"arc_length": self.point_arc, "beam": self.point_beam}
        per_sample = {"displacement": xy - self.reference[None]}
        if result.qd is not None:
            per_sample["velocity"] = np.concatenate(
                [positions(system, result.qd[samples], b.name, a) for b, a in pairs], axis=1
            )
        fields = result.fields
        for name in fields.nodal:
            per_sample[name] = np.concatenate(
                [nodal_on_arc(fields, name, b, a)[samples] for b, a in enumerate(self.arcs)], axis=1
            )
        data = [
            {**shared, **{n: (_vec3(v[i]) if v.ndim == 3 else v[i]) for n, v in per_sample.items()}}
            for i in range(len(samples))
        ]
        return xy, data

    def frame(self, time: float, xy: np.ndarray, point_data: dict[str, np.ndarray]) -> str:
        """The .vtu text of one sample at `time` with its points and point data."""
        pieces = "".join(_data_array(n, v) for n, v in point_data.items())
        cells = "".join(
            _data_array(n, v)
            for n, v in (
                ("connectivity", self.connectivity),
                ("offsets", self.offsets),
                ("types", np.full(len(self.offsets), VTK_LINE, dtype=np.uint8)),
            )
        )
        cell_data = _data_array("beam", self.cell_beam) + _data_array("element", self.cell_element)
        field_data = _data_array("TimeValue", np.array([float(time)]))
        return (
            '<?xml version="1.0"?>\n'
            '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n<UnstructuredGrid>\n'
            f"<FieldData>{field_data}</FieldData>\n"
            f'<Piece NumberOfPoints="{len(xy)}" NumberOfCells="{len(self.offsets)}">\n'
            f"<PointData>{pieces}</PointData>\n<CellData>{cell_data}</CellData>\n"
            f"<Points>{_data_array('Points', _vec3(xy))}</Points>\n"
            f"<Cells>{cells}</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
        )


def _write(path: Path, text: str) -> None:
    temporary = path.with_name(f".{path.name}.partial")
    temporary.write_text(text, encoding="ascii")
    os.replace(temporary, path)


def write_series(
    result: ResultData,
    folder: Path,
    every: int = 1,
    per_element: int | None = None,
    stem: str = "result",
) -> Path:
    """folder/<stem>.pvd and folder/<stem>_<k>.vtu for every every-th stored sample (and the
    last); returns the .pvd path."""
    if not len(result.time):
        raise ValueError("the result has no samples to export")
    if every < 1:
        raise ValueError(f"every must be a whole number >= 1, got {every}")
    folder.mkdir(parents=True, exist_ok=True)
    grid = Grid(result, per_element or POINTS_PER_ELEMENT)
    samples = sorted({*range(0, len(result.time), every), len(result.time) - 1})
    digits = len(str(len(result.time) - 1))
    entries = []
    for first in range(0, len(samples), FRAMES_PER_BATCH):
        batch = np.array(samples[first : first + FRAMES_PER_BATCH])
        xy, data = grid.point_data(batch)
        for i, k in enumerate(batch):
            name = f"{stem}_{k:0{digits}d}.vtu"
            _write(folder / name, grid.frame(result.time[k], xy[i], data[i]))
            entries.append(
                f'<DataSet timestep="{float(result.time[k])!r}" part="0" file="{name}"/>'
            )
    collection = "\n".join(entries)
    pvd = folder / f"{stem}.pvd"
    _write(
        pvd,
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n'
        f"<Collection>\n{collection}\n</Collection>\n</VTKFile>\n",
    )
    return pvd


def read_series(pvd: Path) -> list[tuple[float, Path]]:
    """(time, .vtu path) of every frame of a .pvd collection."""
    root = ET.parse(pvd).getroot()
    return [(float(d.get("timestep")), pvd.parent / d.get("file")) for d in root.iter("DataSet")]
