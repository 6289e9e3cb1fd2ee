"""Result files of a run: result.npz, one CSV per probe, energy.csv, summary.json and the
ParaView series (vtk/result.pvd with one .vtu file per stored sample).

result.npz holds every array of the Result (Result.arrays(): states, energies, probes,
reactions, the fields along the beams, the solver's arrays); summary.json["result"] holds what
load_result needs besides (the model, the probes, the statistics, every array's unit).

Every file is written to a new temporary name, created exclusively (never through a link), and
renamed, so a reader (or a run killed half-way) never sees a truncated file; a failed run
writes the same files with what it computed.

A results folder is shared with its owner: a new run removes only the files that an earlier
run's summary.json lists as its own (:func:`earlier_files`), and refuses to start when a file
it would write is there but is not an earlier run's (:func:`foreign_files`).
"""

from __future__ import annotations

import json
import platform
import re
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import __version__
from ..core.files import replace_file, replace_text

if TYPE_CHECKING:
    from ..core.results import Result
    from ..core.system import System
    from .scene import Scene

ENERGY_COLUMNS = ("kinetic", "axial", "bending", "gravity", "external", "dissipated", "total")
# Every file name a run may write besides probe_<name>.csv and the ParaView series.
RESULT_FILES = (
    "result.npz",
    "energy.csv",
    "modes.csv",
    "buckling.csv",
    "summary.json",
    "trajectory.png",
    "probes.png",
    "energy.png",
    "shapes.png",
    "load_displacement.png",
    "modes.png",
    "buckling.png",
    "animation.gif",
)
VTK_FOLDER = "vtk"  # the ParaView series: result.pvd and result_<sample>.vtu
_SERIES = re.compile(r"^vtk/result(?:\.pvd|_\d+\.vtu)$")
_PROBE = re.compile(r"^probe_[A-Za-z0-9_-]+\.csv$")


def is_result_name(name: str) -> bool:
    """Whether a path relative to a results folder is a name ancf writes."""
    return name in RESULT_FILES or bool(_PROBE.match(name) or _SERIES.match(name))


def earlier_files(folder: Path) -> list[str]:
    """The files an earlier ancf run wrote into folder, as its summary.json lists them (only
    names ancf writes; none if there is no summary.json of ancf's)."""
    path = folder / "summary.json"
    if path.is_symlink() or not path.is_file():
        return []
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    if not isinstance(info, dict) or "ancf_runtime" not in (info.get("versions") or {}):
        return []
    files = info.get("files")
    if not isinstance(files, list):
        return []
    return [f for f in files if isinstance(f, str) and is_result_name(f)]


def present_result_names(folder: Path) -> list[str]:
    """The entries of folder (and of its vtk/) that have a name ancf writes."""
    names = [n for n in RESULT_FILES if (folder / n).is_symlink() or (folder / n).exists()]
    names += sorted(p.name for p in folder.glob("probe_*.csv") if _PROBE.match(p.name))
    series = folder / VTK_FOLDER
    if series.is_dir() and not series.is_symlink():
        names += sorted(
            f"{VTK_FOLDER}/{p.name}"
            for p in series.iterdir()
            if _SERIES.match(f"{VTK_FOLDER}/{p.name}")
        )
    return names


def foreign_files(folder: Path, probes: list[str], vtk: bool) -> list[str]:
    """The files a run would write into folder that are there but are not an earlier ancf
    run's (a user's own energy.csv, say): ancf never overwrites them."""
    own = set(earlier_files(folder))
    planned = {*RESULT_FILES, *(f"probe_{name}.csv" for name in probes)}
    return [  # ancf writes no links: a link is the user's even where the earlier run wrote
        name
        for name in present_result_names(folder)
        if (name not in own or (folder / name).is_symlink())
        and (name in planned or (vtk and _SERIES.match(name)))
    ]


def write_text(path: Path, text: str) -> None:
    """Write a UTF-8 text file through a temporary file (core.files.replace_text)."""
    replace_text(path, text)


def write_csv(path: Path, header: list[str], columns: list[np.ndarray]) -> None:
    """A CSV with one header row (names with units) and full-precision numbers."""
    table = np.column_stack([np.asarray(c, float).reshape(len(c), -1) for c in columns])
    lines = [",".join(header)]
    lines.extend(",".join(f"{v:.12g}" for v in row) for row in table)
    write_text(path, "\n".join(lines) + "\n")


def abscissa(result: Result) -> tuple[str, str]:
    """(npz key, CSV column header) of a result's first column."""
    if result.analysis == "static":
        return "load_factor", "load_factor [-]"
    return "t", "t [s]"


def result_arrays(result: Result, fields: bool = True) -> dict[str, np.ndarray]:
    """What result.npz holds: Result.arrays(), with the modal frequencies always present."""
    arrays = result.arrays(fields)
    if result.analysis == "modes" and "frequencies_hz" in result.extra:
        arrays["frequencies_hz"] = np.asarray(result.extra["frequencies_hz"], float)
    return arrays


def write_npz(path: Path, result: Result, fields: bool = True) -> None:
    arrays = result_arrays(result, fields)

    def save(temporary: Path) -> None:
        with open(temporary, "wb") as handle:  # a file object: numpy would add ".npz" to a name
            np.savez(handle, **arrays)

    replace_file(path, save)


def write_probe_csvs(folder: Path, result: Result) -> list[str]:
    """probe_<name>.csv for every probe: the abscissa, then each component with its unit."""
    _, first = abscissa(result)
    names = []
    for probe in result.probe_specs:
        values = result.probes.get(probe.name)
        if values is None:
            continue
        header = [first] + [f"{c} [{probe.unit}]" for c in probe.components]
        name = f"probe_{probe.name}.csv"
        write_csv(folder / name, header, [result.time, values])
        names.append(name)
    return names


def write_energy_csv(folder: Path, result: Result) -> list[str]:
    if not result.energy:
        return []
    _, first = abscissa(result)
    columns = [result.energy.get(k, np.zeros(len(result.time))) for k in ENERGY_COLUMNS]
    write_csv(
        folder / "energy.csv",
        [first] + [f"{k} [J]" for k in ENERGY_COLUMNS],
        [result.time, *columns],
    )
    return ["energy.csv"]


def write_modes_csv(folder: Path, result: Result) -> list[str]:
    frequencies = result.extra.get("frequencies_hz")
    if result.analysis != "modes" or frequencies is None:
        return []
    frequencies = np.asarray(frequencies, float)
    header, columns = (
        ["mode [-]", "frequency [Hz]"],
        [np.arange(1, len(frequencies) + 1), frequencies],
    )
    omega_squared = result.extra.get("omega_squared")
    if omega_squared is not None and len(np.ravel(omega_squared)) == len(frequencies):
        header.append("omega_squared [rad^2/s^2]")
        columns.append(np.ravel(omega_squared))
    fraction = result.extra.get("axial_fraction")
    if fraction is not None and len(np.ravel(fraction)) == len(frequencies):
        header.append("axial_fraction [-]")
        columns.append(np.ravel(fraction))
    ratio = result.extra.get("damping_ratio")
    if ratio is not None and len(np.ravel(ratio)) == len(frequencies):
        header.append("damping_ratio [-]")
        columns.append(np.ravel(ratio))
    write_csv(folder / "modes.csv", header, columns)
    return ["modes.csv"]


def write_buckling_csv(folder: Path, result: Result) -> list[str]:
    factors = result.extra.get("buckling_factors")
    if result.analysis != "buckling" or factors is None:
        return []
    factors = np.asarray(factors, float)
    write_csv(
        folder / "buckling.csv",
        ["mode [-]", "load_factor [-]"],
        [np.arange(1, len(factors) + 1), factors],
    )
    return ["buckling.csv"]


def kernel_versions(system: System | None) -> dict[str, Any]:
    """Generator version and ABI of the kernels, and the modules this system loaded."""
    from .. import kernels

    info = kernels.manifest()
    versions: dict[str, Any] = {
        "generator_version": info.get("generator_version"),
        "abi": info.get("abi_version"),
        "runtime_abi": kernels.ABI_VERSION,
        "sympy_version": info.get("sympy_version"),
    }
    if system is not None:
        versions["modules"] = sorted(g.module.name for g in system.groups)
    return versions


def model_summary(scene: Scene, system: System | None) -> dict[str, Any]:
    f = scene.model.formulation
    summary: dict[str, Any] = {
        "formulation": {"axial": f.axial, "bending": f.bending, "quadrature": f.quadrature}
        if f.file is None
        else {"file": f.file, "quadrature": f.quadrature},
        "gravity": list(scene.model.gravity),
        "beams": [
            {"name": b.name, "elements": b.elements, "length": b.length}
            | ({"parameters": dict(b.parameters)} if b.parameters else {})
            for b in scene.model.beams
        ],
        "joints": [j.describe() for j in scene.model.joints],
        "loads": len(scene.model.loads),
    }
    if system is not None:
        summary.update(
            dofs=system.n_full,
            independent_dofs=system.n,
            constraints=system.n_full - system.n,
            elements=system.n_elements,
            layout={"kind": system.layout.kind, "bandwidth": system.layout.bandwidth},
        )
    return summary


def _method(scene: Scene, result: Result | None) -> str:
    if result is not None and result.method:
        return result.method
    if scene.dynamic is not None:
        return scene.dynamic.integrator
    return {"static": "newton-load-stepping", "buckling": "linear-buckling"}.get(
        scene.analysis, "shift-invert"
    )


def summary(
    scene: Scene,
    system: System | None,
    result: Result | None,
    *,
    status: str,
    message: str,
    wall_time: dict[str, float],
    files: list[str],
    backend: str | None = None,
) -> dict[str, Any]:
    """The summary.json content of a run (also of one that failed before it had a result);
    its "result" describes the arrays result.npz holds (with the fields if [output] fields)."""
    info: dict[str, Any] = {
        "title": scene.title,
        "scene": {"path": str(scene.path), "sha256": scene.sha256},
        "analysis": scene.analysis,
        "status": status,
        "message": message,
        "versions": {
            "ancf_runtime": __version__,
            "kernels": kernel_versions(system),
            "python": platform.python_version(),
            "numpy": np.__version__,
        },
        "model": model_summary(scene, system),
        "dofs": system.n_full if system is not None else None,
        "independent_dofs": system.n if system is not None else None,
        "integrator": _method(scene, result),
        "backend": system.backend if system is not None else backend,
        "backend_reason": system.common.numpy_reason if system is not None else "",
        "settings": {**asdict(scene.options), "backend": scene.backend, **vars(scene.output)},
        "statistics": result.stats.as_dict() if result is not None else {},
        "wall_time": wall_time,
        "samples": len(result.time) if result is not None else 0,
        "files": sorted(files),
    }
    if result is not None and len(result.time):
        info["reached"] = float(result.time[-1])
    if result is not None:  # scalar notes of the solver, e.g. which engine ran
        notes = result.notes()
        if notes:
            info["notes"] = notes
    for name in ("frequencies_hz", "omega_squared", "buckling_factors"):
        if result is not None and name in result.extra:
            info[name] = [float(f) for f in np.ravel(result.extra[name])]
    if result is not None:  # what load_result needs besides result.npz
        info["result"] = result.metadata(scene.output.fields)
    return info


def write_summary(folder: Path, content: dict[str, Any]) -> None:
    write_text(folder / "summary.json", json.dumps(content, indent=2, default=_jsonable) + "\n")


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def write_results(folder: Path, result: Result, fields: bool = True) -> list[str]:
    """result.npz (fields: with the section fields) and the CSVs of a result; returns the
    file names written."""
    folder.mkdir(parents=True, exist_ok=True)
    write_npz(folder / "result.npz", result, fields)
    files = ["result.npz"]
    files += write_probe_csvs(folder, result)
    files += write_energy_csv(folder, result)
    files += write_modes_csv(folder, result)
    files += write_buckling_csv(folder, result)
    return files


def write_vtk(folder: Path, result: Result) -> list[str]:
    """The ParaView series in folder/vtk/; returns the file names (relative to folder)."""
    if not len(result.time):
        return []
    pvd = result.to_vtk(folder / VTK_FOLDER)
    series = [pvd, *sorted(pvd.parent.glob("result_*.vtu"))]
    return [str(p.relative_to(folder)) for p in series]
