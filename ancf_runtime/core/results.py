"""Result of an analysis: states, energies, probes, reactions, fields and solver statistics.

A failed run is a result too: status "failed", its message, and everything computed before.
The Result's methods for people (repr, plots, animation, tables, VTK) live in the modules
they name (display, figures, animation, dataframes, vtk), imported when called; matplotlib,
pandas and xarray load only there.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import display
from .probes import Probe, energies, evaluate_probe
from .reactions import ground_reactions
from .result_data import ResultData, SolverStats

__all__ = ["Result", "ResultData", "RunFailedWarning", "SolverStats", "build_result"]

if TYPE_CHECKING:
    from .system import System


class RunFailedWarning(UserWarning):
    """A run returned a failed Result (its message says where and why)."""


def warn_if_failed(result: Result, stacklevel: int = 2) -> None:
    """Warn (RunFailedWarning) when a result is a failed run; stacklevel as in warnings.warn."""
    if not result.ok:
        # The message names where it failed; the last stored sample can be earlier (every > 1).
        kept = (
            f" (kept to {result.abscissa_name} = {result.reached:.6g})" if len(result.time) else ""
        )
        warnings.warn(
            f"the {result.analysis} run failed{kept}: {' '.join(result.message.split())}",
            RunFailedWarning,
            stacklevel=stacklevel + 1,
        )


@dataclass(repr=False)
class Result(ResultData):
    """What every analysis returns; a failed run too: status "failed", its message, and every
    sample computed before.

    analysis: "dynamic", "static" or "modes". system: the System that was solved (its model,
    coordinates and kernels). time: (samples,) t in s; the load factor (-) of a static run; [0]
    for modes. q: (samples, 4 nodes) absolute nodal coordinates [x, y, x', y'] of every node
    (m and -). qd: their rates (m/s, 1/s), dynamic runs only (else None). stats: SolverStats.
    status: "ok" or "failed"; message: why it failed ("" when ok); method: the integrator or
    solver. energy: name -> (samples,) in J: kinetic, axial, bending, gravity (zero at y = 0),
    external (work of the loads), total = kinetic + axial + bending + gravity - external.
    probes: name -> (samples, components) with the components and unit of its type
    (probe_specs, e.g. tip [x, y] m). reactions: joint name -> (samples, 2) [Fx, Fy] in N at a
    pin, (samples, 3) [Fx, Fy, M] in N, N, N m at a clamp: what the ground applies. extra:
    the solver's other arrays (modes: frequencies_hz in Hz, mode_shapes (modes, full
    coordinates) mass-normalized, axial_fraction -) and scalar notes (e.g. which engine ran).
    title: the scene's title ("" from Python).

    Derived: fields (strain, curvature, N and M along every beam, core.fields.Fields),
    arrays() (every array as result.npz stores it), quantities() (their units). For people:
    plot_probes, plot_energy, plot_shapes, plot_modes, animate, to_dataframe, to_xarray,
    to_vtk; a short repr and an HTML table in notebooks.
    """

    # ------------------------------------------------------------------ for people
    def __repr__(self) -> str:
        return display.text(self)

    def _repr_html_(self) -> str:
        return display.html(self)

    def to_dataframe(self):
        """The per-sample series as a pandas DataFrame indexed by t (or the load factor):
        probes ("tip.x"), energies ("energy.kinetic"), reactions ("reaction.joint0.Fx") and
        any other per-sample array, one column per component; df.attrs["units"] maps every
        column to its unit. Needs pandas (pip install 'ancf[io]')."""
        from .dataframes import series_frame

        return series_frame(self)

    def fields_dataframe(self, where: str = "gauss"):
        """The fields as a long pandas table: one row per sample and Gauss point (where="gauss")
        or node ("nodal"): sample, beam, arc_length [m] and the four fields with their units."""
        from .dataframes import fields_frame

        return fields_frame(self.fields, where)

    def to_xarray(self):
        """Every array as an xarray Dataset: dims (time, component) for probes, energies and
        reactions, (time, gauss) and (time, node) for the fields, component labels as
        coordinates and units in attrs["units"]. Needs xarray (pip install 'ancf[io]')."""
        from .dataframes import dataset

        return dataset(self)

    def to_vtk(self, folder: str | Path, every: int = 1, per_element: int | None = None) -> Path:
        """A ParaView time series in folder: result.pvd plus one .vtu file per stored sample
        (every: keep each every-th), the beams as polylines refined inside each element, the
        smoothed fields, displacement and velocity as point data. Returns the .pvd path."""
        from .vtk import write_series

        return write_series(self, Path(folder), every=every, per_element=per_element)

    def plot_probes(self, **options: Any):
        """Every probe against t (or the load factor), one panel per probe; a Figure."""
        from .figures import probes_figure

        return probes_figure(self, **options)

    def plot_energy(self, **options: Any):
        """Energies (J): kinetic, gravity, external work and total; the elastic energies on
        their own axis; the drift of the total. A Figure."""
        from .figures import energy_figure

        return energy_figure(self, **options)

    def plot_shapes(self, scale: float = 1.0, color_by: str | None = None, **options: Any):
        """The deformed beams at a few instants (snapshots=6), the deformation magnified by
        scale, coloured by a smoothed field (color_by "M", "N", "strain" or "curvature"),
        with joints and beam names. A Figure."""
        from .figures import shapes_figure

        return shapes_figure(self, scale=scale, color_by=color_by, **options)

    def plot_modes(self, **options: Any):
        """Modal runs: the reference and each mode shape, with its frequency. A Figure."""
        from .figures import modes_figure

        return modes_figure(self, **options)

    def animate(self, path: str | Path | None = None, **options: Any):
        """The moving beams: path ending .gif (pillow), .mp4 (needs ffmpeg) or .html writes a
        file and returns its path; without path, an HTML animation for notebooks. Options:
        scale, frames (100), fps (20), color_by."""
        from .animation import animate

        return animate(self, path, **options)


def build_result(
    analysis: str,
    system: System,
    time: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray | None,
    stats: SolverStats,
    *,
    probes: tuple[Probe, ...] = (),
    external_work: np.ndarray | None = None,
    dissipated_work: np.ndarray | None = None,
    with_reactions: bool = True,
    status: str = "ok",
    message: str = "",
    method: str = "",
    extra: dict[str, Any] | None = None,
) -> Result:
    """Assemble a Result: energies and probes from the stored states in vectorized kernel calls."""
    time = np.asarray(time, float)
    q = np.asarray(q, float).reshape(len(time), system.n_full)
    if qd is not None:
        qd = np.asarray(qd, float).reshape(len(time), system.n_full)
    energy = energies(system, q, qd) if len(time) else {}
    if energy:
        work = np.zeros(len(time)) if external_work is None else np.asarray(external_work, float)
        energy["external"] = work
        dissipated = (
            np.zeros(len(time)) if dissipated_work is None else np.asarray(dissipated_work, float)
        )
        energy["dissipated"] = dissipated
        energy["total"] = (
            energy["kinetic"]
            + energy["axial"]
            + energy["bending"]
            + energy["gravity"]
            - work
            + dissipated
        )
    probe_values = (
        {p.name: evaluate_probe(system, p, q, qd, time) for p in probes} if len(time) else {}
    )
    reactions = {}
    if analysis in ("static", "dynamic") and with_reactions:
        reactions = ground_reactions(
            system, time, q, analysis == "dynamic", analysis == "static", qd
        )
    return Result(
        analysis,
        system,
        time,
        q,
        qd,
        stats,
        status,
        message,
        method,
        energy,
        probe_values,
        tuple(probes),
        reactions,
        extra or {},
    )
