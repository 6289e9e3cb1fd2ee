"""Figures of a Result (matplotlib, imported when a figure is drawn; no pyplot state).

Each function returns a matplotlib Figure that says what it shows: axis labels with units, the
scene's title, and "FAILED at t = ..." in the title of a failed run. The command line saves
them as PNGs (app.plotting); a notebook shows them as they are returned.
"""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING, Any

import numpy as np

from .fields import field_name
from .geometry import (
    MODE_DRAWING_SPAN,
    Magnified,
    mode_amplitude,
    mode_keys,
    mode_vectors,
    nodal_on_arc,
    refined_arc,
)
from .quantities import FIELD_SYMBOLS, field_quantity

if TYPE_CHECKING:
    from .result_data import ResultData

INSTALL_HINT = "install it with `pip install 'ancf[plot]'`"
TITLE_WIDTH = 70
ELASTIC = ("axial", "bending")
JOINT_MARKERS = {  # type: (marker, face colour, size)
    "pin": ("o", "white", 7),
    "clamp": ("s", "black", 7),
    "revolute": ("o", "0.3", 5),
    "weld": ("D", "0.3", 5),
}


class PlottingUnavailable(RuntimeError):
    """matplotlib (or pillow for GIF animations) is not installed."""


def new_figure(**options: Any) -> Any:
    """A matplotlib Figure that belongs to no pyplot window; PlottingUnavailable without it."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise PlottingUnavailable(f"matplotlib is not installed; {INSTALL_HINT}") from None
    return Figure(**options)


def failure_note(result: ResultData) -> str:
    """ "FAILED at t = 0.52 s" for a failed run, "" for one that succeeded."""
    if result.ok:
        return ""
    if not len(result.time):
        return "FAILED before the first sample"
    unit = "" if result.analysis == "static" else " s"
    return f"FAILED at {result.abscissa_name} = {result.reached:.4g}{unit}"


def title(result: ResultData, what: str, name: str | None = None) -> str:
    """A figure title: what it shows, the scene's title, and the failure note."""
    parts = [what + (f": {name}" if name else f": {result.title}" if result.title else "")]
    note = failure_note(result)
    if note:
        parts.append(f"— {note}")
    return textwrap.fill(" ".join(parts), TITLE_WIDTH)


def abscissa_label(result: ResultData) -> str:
    return "load factor [-]" if result.analysis == "static" else "t [s]"


# ---------------------------------------------------------------------------- probes
def probes_figure(result: ResultData, name: str | None = None) -> Any:
    """Every probe against t or the load factor, one panel per probe."""
    specs = [p for p in result.probe_specs if p.name in result.probes]
    figure = new_figure(figsize=(6.4, 2.2 * max(len(specs), 1) + 0.8), layout="constrained")
    grid = figure.subplots(max(len(specs), 1), 1, sharex=True, squeeze=False)[:, 0]
    for axes, probe in zip(grid, specs, strict=False):
        values = result.probes[probe.name]
        for c, component in enumerate(probe.components):
            axes.plot(result.time, values[:, c], label=f"{component} [{probe.unit}]")
        axes.set_ylabel(f"{probe.name} [{probe.unit}]")
        axes.set_title(
            f"{probe.name}: {probe.type.replace('_', ' ')} at {probe.where}", fontsize="medium"
        )
        axes.legend(fontsize="small")
        axes.grid(alpha=0.3)
    if not specs:
        grid[0].text(0.5, 0.5, "no probes", ha="center", va="center", transform=grid[0].transAxes)
    grid[-1].set_xlabel(abscissa_label(result))
    figure.suptitle(title(result, "Probes", name), fontsize="medium")
    return figure


def trajectory_figure(result: ResultData, name: str | None = None) -> Any | None:
    """The x-y path of every position probe over the reference shape; None without one."""
    positions = [p for p in result.probe_specs if p.type == "position" and p.name in result.probes]
    if not positions:
        return None
    figure = new_figure(figsize=(6.4, 4.8), layout="constrained")
    axes = figure.subplots()
    start = Magnified(result.system, result.q[:1])
    for line in start.lines():
        axes.plot(*line[0].T, color="0.7", lw=2)
    axes.plot([], [], color="0.7", lw=2, label="shape at the first sample")
    for probe in positions:
        xy = result.probes[probe.name]
        axes.plot(xy[:, 0], xy[:, 1], label=f"{probe.name} ({probe.at} m)")
        axes.plot(*xy[-1], "o", color=axes.lines[-1].get_color())
    axes.set(xlabel="x [m]", ylabel="y [m]")
    axes.set_title(title(result, "Trajectory", name), fontsize="medium")
    axes.set_aspect("equal", adjustable="datalim")
    axes.legend(fontsize="small")
    axes.grid(alpha=0.3)
    return figure


def _largest_displacement(result: ResultData) -> np.ndarray:
    """max over the nodes of |r - r(first sample)| (m): the path's abscissa without probes."""
    nodes = result.q.reshape(len(result.q), -1, 4)[:, :, :2]
    return np.linalg.norm(nodes - nodes[:1], axis=2).max(axis=1)


def load_displacement_figure(result: ResultData, name: str | None = None) -> Any | None:
    """Static runs: the load factor against every probe (positions as displacements), or
    against the largest nodal displacement without probes; unstable samples (a negative
    eigenvalue of the tangent stiffness) are marked with red crosses."""
    if not len(result.time):
        return None
    specs = [p for p in result.probe_specs if p.name in result.probes]
    panels = max(len(specs), 1)
    figure = new_figure(figsize=(3.4 * panels + 0.6, 4.2), layout="constrained")
    grid = figure.subplots(1, panels, sharey=True, squeeze=False)[0]
    negative = np.ravel(result.extra.get("negative_eigenvalues", []))
    unstable = negative > 0 if len(negative) == len(result.time) else np.zeros(0, bool)

    def draw(axes: Any, x: np.ndarray, label: str) -> None:
        axes.plot(x, result.time, marker=".", label=label)
        if unstable.any():
            axes.plot(x[unstable], result.time[unstable], "rx", ms=5)

    if not specs:
        draw(grid[0], _largest_displacement(result), "max |u|")
        grid[0].set_xlabel("largest nodal displacement [m]")
        grid[0].grid(alpha=0.3)
    for axes, probe in zip(grid, specs, strict=False):
        values = result.probes[probe.name]
        moved = probe.type == "position"
        for c, component in enumerate(probe.components):
            shift = values[0, c] if moved else 0.0
            draw(axes, values[:, c] - shift, ("d" if moved else "") + component)
        what = "displacement" if moved else probe.type.replace("_", " ")
        axes.set_xlabel(f"{probe.name} {what} [{probe.unit}]")
        unit = " m" if probe.at is not None else ""
        axes.set_title(f"{probe.name} at {probe.where}{unit}", fontsize="medium")
        axes.legend(fontsize="small")
        axes.grid(alpha=0.3)
    grid[0].set_ylabel("load factor [-]")
    note = " (x: unstable)" if unstable.any() else ""
    figure.suptitle(title(result, "Load-displacement" + note, name), fontsize="medium")
    return figure


# ---------------------------------------------------------------------------- energy
def energy_figure(result: ResultData, name: str | None = None) -> Any:
    """Kinetic, gravity, external work and total (J); the elastic energies on their own axis,
    which the swing's energies would flatten; the drift of the total."""
    figure = new_figure(figsize=(6.4, 7.2), layout="constrained")
    top, middle, bottom = figure.subplots(3, 1, sharex=True)
    time = result.time
    for key, values in result.energy.items():
        if key in (*ELASTIC, "total") or (key == "kinetic" and result.analysis != "dynamic"):
            continue
        top.plot(time, values, label=key)
    if "total" in result.energy:
        top.plot(time, result.energy["total"], "k--", label="total")
    top.set_ylabel("energy [J]")
    top.set_title(title(result, "Energy", name), fontsize="medium")
    for key in ELASTIC:
        if key in result.energy:
            middle.plot(time, result.energy[key], label=f"{key} strain")
    middle.set_ylabel("elastic energy [J]")
    middle.set_title("strain energies, on their own scale", fontsize="small")
    if "total" in result.energy and len(time):
        total = result.energy["total"]
        bottom.plot(time, total - total[0], "k")
    bottom.set(xlabel=abscissa_label(result), ylabel="total − total(0) [J]")
    for axes in (top, middle, bottom):
        axes.grid(alpha=0.3)
    for axes in (top, middle):
        if axes.lines:
            axes.legend(fontsize="small")
    return figure


# ---------------------------------------------------------------------------- shapes
def instants(result: ResultData, count: int) -> np.ndarray:
    """Sample indices of `count` instants evenly spaced in time (or load factor)."""
    n = len(result.time)
    if n == 0:
        return np.zeros(0, dtype=int)
    targets = np.linspace(result.time[0], result.time[-1], min(count, n))
    index = np.clip(np.searchsorted(result.time, targets), 0, n - 1)
    return np.unique(index)


def draw_model(
    axes: Any, result: ResultData, drawn: Magnified, k: int, names: bool = True, legend: bool = True
) -> list[Any]:
    """Joints (markers by type), point masses if the model has any, and the beam names (names),
    at the drawn positions of sample k of `drawn`; legend: label the joint types once.
    Returns the artists."""
    model = result.system.model
    artists, seen = [], set()
    for joint in model.joints:
        marker, face, size = JOINT_MARKERS.get(joint.type, ("x", "black", 6))
        x, y = drawn.point(joint.at)[k]
        label = joint.type if legend and joint.type not in seen else None
        seen.add(joint.type)
        artists += axes.plot(
            x, y, marker, mfc=face, mec="black", ms=size, zorder=5, label=label, ls="none"
        )
    for body in model.bodies:  # point masses and rigid bodies, where a model has them
        x, y = drawn.point(body.at)[k]
        artists += axes.plot(x, y, "o", color="C3", ms=8, zorder=5)
    for beam in model.beams if names else ():
        x, y = drawn.point(beam.at(beam.length / 2))[k]
        artists.append(
            axes.annotate(
                beam.name,
                (x, y),
                xytext=(4, 4),
                textcoords="offset points",
                fontsize="small",
                color="0.25",
            )
        )
    return artists


def field_label(name: str) -> str:
    """ "M = bending moment [N m]" for a colour bar."""
    unit = field_quantity(name, "nodal").unit
    return f"{FIELD_SYMBOLS[name]} = {name.replace('_', ' ')} [{unit}]"


def shapes_figure(
    result: ResultData,
    scale: float = 1.0,
    color_by: str | None = None,
    snapshots: int = 6,
    name: str | None = None,
) -> Any:
    """The deformed beams at `snapshots` instants, the deformation magnified by scale, coloured
    by time or by a smoothed field, with the joints and the beam names."""
    from matplotlib.collections import LineCollection

    index = instants(result, snapshots)
    drawn = Magnified(result.system, result.q[index], scale)
    lines = drawn.lines()
    figure = new_figure(figsize=(6.8, 5.0), layout="constrained")
    axes = figure.subplots()
    unit = "" if result.analysis == "static" else " s"
    colours = _time_colours(len(index))
    collections, values = [], []
    field = field_name(color_by) if color_by else None
    for k, i in enumerate(index):
        label = f"{result.abscissa_name} = {result.time[i]:.3g}{unit}"
        for b, line in enumerate(lines):
            if field is None:
                axes.plot(*line[k].T, color=colours[k], label=label if b == 0 else None)
                continue
            arc = refined_arc(result.system, result.system.model.beams[b].name)
            v = nodal_on_arc(result.fields, field, b, arc)[i]
            segments = np.stack([line[k][:-1], line[k][1:]], axis=1)
            collections.append(LineCollection(segments, linewidths=2.2))
            values.append(0.5 * (v[:-1] + v[1:]))
        if field is not None:
            axes.annotate(
                label,
                lines[-1][k][-1],
                xytext=(3, -8),
                textcoords="offset points",
                fontsize="x-small",
            )
        last = k == len(index) - 1
        draw_model(axes, result, drawn, k, names=last, legend=last)
    if field is not None:
        _colour_by(figure, axes, collections, values, field)
    magnified = f" (deformation ×{scale:g})" if scale != 1.0 else ""
    axes.set(xlabel="x [m]", ylabel="y [m]")
    axes.set_title(title(result, f"Deformed shape{magnified}", name), fontsize="medium")
    axes.set_aspect("equal", adjustable="datalim")
    axes.autoscale_view()
    axes.legend(fontsize="small")
    axes.grid(alpha=0.3)
    return figure


def _time_colours(count: int) -> np.ndarray:
    from matplotlib import colormaps

    return colormaps["viridis"](np.linspace(0, 1, max(count, 1)))


def _colour_by(figure: Any, axes: Any, collections: list, values: list, field: str) -> None:
    from matplotlib.colors import Normalize

    every = np.concatenate(values) if values else np.zeros(1)
    finite = every[np.isfinite(every)]
    largest = float(np.abs(finite).max()) if len(finite) else 1.0
    norm = Normalize(-largest or -1.0, largest or 1.0)
    for collection, v in zip(collections, values, strict=True):
        collection.set(array=v, cmap="coolwarm", norm=norm)
        axes.add_collection(collection)
    figure.colorbar(collections[0], ax=axes, label=field_label(field), shrink=0.8)


# ---------------------------------------------------------------------------- modes
def mode_caption(result: ResultData, k: int) -> str:
    """ "mode 2: 3.1 Hz", "mode 1: -0.8 Hz (unstable)" or "mode 1: load factor 1.0002"."""
    values = np.ravel(result.extra.get(mode_keys(result)[1], []))
    if k >= len(values):
        return f"mode {k + 1}"
    if result.analysis == "buckling":
        return f"mode {k + 1}: load factor {values[k]:.5g}"
    return f"mode {k + 1}: {values[k]:.4g} Hz" + (" (unstable)" if values[k] < 0 else "")


def modes_figure(result: ResultData, name: str | None = None) -> Any | None:
    """Modal and buckling runs: the state they are about (grey) and each mode shape, labelled
    with its frequency (negative: unstable) or its critical load factor."""
    vectors = mode_vectors(result)
    if not len(vectors):
        return None
    count = len(vectors)
    columns = min(count, 2)
    rows = -(-count // columns)
    figure = new_figure(figsize=(5.2 * columns, 2.9 * rows + 0.8), layout="constrained")
    grid = figure.subplots(rows, columns, squeeze=False)
    reference = Magnified(result.system, result.q[:1])
    for k, axes in enumerate(grid.ravel()):
        if k >= count:
            axes.axis("off")
            continue
        amplitude = mode_amplitude(result, vectors[k])
        drawn = Magnified(result.system, result.q[0] + amplitude * vectors[k])
        for base, line in zip(reference.lines(), drawn.lines(), strict=True):
            axes.plot(*base[0].T, color="0.65", lw=1.5)
            axes.plot(*line[0].T, color="C0", lw=1.8)
        draw_model(axes, result, drawn, 0, names=False)
        axes.set_title(mode_caption(result, k), fontsize="medium")
        axes.set(xlabel="x [m]", ylabel="y [m]")
        axes.set_aspect("equal", adjustable="datalim")
        axes.grid(alpha=0.3)
    buckling = result.analysis == "buckling"
    about = result.extra.get("about", "reference")
    base = "the static state" if about == "static" else "reference"
    normalized = "unit largest coordinate" if buckling else "mass-normalized (φᵀMφ = 1)"
    figure.suptitle(
        title(result, "Buckling modes" if buckling else "Mode shapes", name)
        + f"\n{normalized}, each drawn with its largest displacement at "
        f"{100 * MODE_DRAWING_SPAN:.0f} % of the span; grey: {base}",
        fontsize="medium",
    )
    return figure
