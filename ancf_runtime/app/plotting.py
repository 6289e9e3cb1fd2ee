"""PNG plots and a GIF animation of a result (matplotlib, Agg backend, imported lazily).

dynamic: trajectory.png (x-y path of each position probe), probes.png, energy.png and
shapes.png (the deformed shape at a few instants); static: load_displacement.png, energy.png
and shapes.png; modes: modes.png (the reference and each scaled mode shape). --animate adds
animation.gif. Without matplotlib (or pillow, for the GIF) PlottingUnavailable says how to
install it; the command line then warns and skips the pictures.
"""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..core.results import Result
    from ..core.system import System
    from .scene import Scene

DPI = 110
POINTS_PER_ELEMENT = 8
INSTALL_HINT = "install it with `pip install 'ancf[plot]'`, or pass --no-plots"


class PlottingUnavailable(RuntimeError):
    """matplotlib (or pillow for animations) is not installed."""


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError:
        raise PlottingUnavailable(
            f"plots skipped: matplotlib is not installed; {INSTALL_HINT}"
        ) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# ---------------------------------------------------------------------------- geometry
def centre_lines(
    system: System, q: np.ndarray, points_per_element: int = POINTS_PER_ELEMENT
) -> list[np.ndarray]:
    """Each beam's centre line r(s) for every sample row of full coordinates q: (n_samples, n_points, 2).

    One point_state kernel call per beam evaluates all samples and points at once.
    """
    from ..core.model import Point

    q = np.atleast_2d(q)
    lines = []
    for beam in system.model.beams:
        arc = np.linspace(0.0, beam.length, beam.elements * points_per_element + 1)
        locations = [system.locate(Point(beam.name, s)) for s in arc]
        elements = np.array([loc.element for loc in locations])
        position = np.tile([loc.position for loc in locations], len(q))
        rows = q[:, system.element_dofs[elements]].reshape(-1, system.element_dofs.shape[1])
        out = np.zeros((len(rows), 4))
        system.common.point_state(
            np.ascontiguousarray(rows),
            position,
            np.ascontiguousarray(np.tile(system.length[elements], len(q))),
            out,
        )
        lines.append(out[:, :2].reshape(len(q), len(arc), 2))
    return lines


def _instants(n_samples: int, count: int) -> np.ndarray:
    return np.unique(np.linspace(0, n_samples - 1, min(count, n_samples)).round().astype(int))


def _limits(
    lines: list[np.ndarray], margin: float = 0.08
) -> tuple[tuple[float, float], tuple[float, float]]:
    points = np.concatenate([line.reshape(-1, 2) for line in lines])
    points = points[np.all(np.isfinite(points), axis=1)]
    if not len(points):
        return (-1.0, 1.0), (-1.0, 1.0)
    low, high = points.min(axis=0), points.max(axis=0)
    span = max(float(np.max(high - low)), 1e-9)
    pad = margin * span
    return (low[0] - pad, high[0] + pad), (low[1] - pad, high[1] + pad)


def _wrap(title: str) -> str:
    return textwrap.fill(title, 60)


def _label(result: Result) -> str:
    return "load factor [-]" if result.analysis == "static" else "t [s]"


# ---------------------------------------------------------------------------- figures
def _save(plt: Any, figure: Any, folder: Path, name: str) -> str:
    figure.tight_layout()
    figure.savefig(folder / name, dpi=DPI)
    plt.close(figure)
    return name


def _shapes(plt: Any, folder: Path, scene: Scene, result: Result) -> str:
    index = _instants(len(result.time), scene.output.snapshots)
    lines = centre_lines(result.system, result.q[index])
    figure, axes = plt.subplots(figsize=(6.4, 4.8))
    colours = plt.cm.viridis(np.linspace(0, 1, len(index)))
    unit = "" if result.analysis == "static" else " s"
    name = "load factor" if result.analysis == "static" else "t"
    for k, i in enumerate(index):
        for b, line in enumerate(lines):
            axes.plot(
                *line[k].T,
                color=colours[k],
                label=f"{name} = {result.time[i]:.3g}{unit}" if b == 0 else None,
            )
    axes.set(xlabel="x [m]", ylabel="y [m]", title=_wrap(f"Deformed shape: {scene.title}"))
    axes.set_aspect("equal", adjustable="datalim")
    axes.legend(fontsize="small")
    axes.grid(alpha=0.3)
    return _save(plt, figure, folder, "shapes.png")


def _trajectory(plt: Any, folder: Path, scene: Scene, result: Result) -> str | None:
    positions = [p for p in result.probe_specs if p.type == "position" and p.name in result.probes]
    if not positions:
        return None
    figure, axes = plt.subplots(figsize=(6.4, 4.8))
    start = centre_lines(result.system, result.q[:1])
    for line in start:
        axes.plot(*line[0].T, color="0.7", lw=2, label="reference shape")
    for probe in positions:
        xy = result.probes[probe.name]
        axes.plot(
            xy[:, 0], xy[:, 1], label=f"{probe.name} ({probe.at.beam}@{probe.at.arc_length:g} m)"
        )
        axes.plot(*xy[-1], "o", color=axes.lines[-1].get_color())
    axes.set(xlabel="x [m]", ylabel="y [m]", title=_wrap(f"Trajectory: {scene.title}"))
    axes.set_aspect("equal", adjustable="datalim")
    axes.legend(fontsize="small")
    axes.grid(alpha=0.3)
    return _save(plt, figure, folder, "trajectory.png")


def _probes(plt: Any, folder: Path, scene: Scene, result: Result) -> str | None:
    specs = [p for p in result.probe_specs if p.name in result.probes]
    if not specs:
        return None
    figure, grid = plt.subplots(
        len(specs), 1, figsize=(6.4, 2.2 * len(specs) + 0.6), sharex=True, squeeze=False
    )
    for axes, probe in zip(grid[:, 0], specs, strict=True):
        values = result.probes[probe.name]
        for c, component in enumerate(probe.components):
            axes.plot(result.time, values[:, c], label=f"{component} [{probe.unit}]")
        axes.set(
            ylabel=f"{probe.name} [{probe.unit}]",
            title=f"{probe.name}: {probe.type} at {probe.at.beam}@{probe.at.arc_length:g} m",
        )
        axes.legend(fontsize="small")
        axes.grid(alpha=0.3)
    grid[-1, 0].set_xlabel(_label(result))
    return _save(plt, figure, folder, "probes.png")


def _energy(plt: Any, folder: Path, scene: Scene, result: Result) -> str | None:
    if not result.energy:
        return None
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    for name in ("kinetic", "axial", "bending", "gravity", "external"):
        values = result.energy.get(name)
        if values is not None and (name != "kinetic" or result.analysis == "dynamic"):
            top.plot(result.time, values, label=name)
    top.plot(result.time, result.energy["total"], "k--", label="total")
    top.set(ylabel="energy [J]", title=_wrap(f"Energy: {scene.title}"))
    top.legend(fontsize="small")
    top.grid(alpha=0.3)
    total = result.energy["total"]
    bottom.plot(result.time, total - total[0], "k")
    bottom.set(xlabel=_label(result), ylabel="total - total(0) [J]")
    bottom.grid(alpha=0.3)
    return _save(plt, figure, folder, "energy.png")


def _largest_displacement(result: Result) -> np.ndarray:
    """max over the nodes of |r - r(0)| at every sample (m): the path's abscissa without probes."""
    nodes = result.q.reshape(len(result.q), -1, 4)[:, :, :2]
    return np.linalg.norm(nodes - nodes[:1], axis=2).max(axis=1)


def _load_displacement(plt: Any, folder: Path, scene: Scene, result: Result) -> str | None:
    """Load factor against each probe (position probes as displacements), one panel per probe,
    or against the largest nodal displacement without probes; unstable samples (a negative
    eigenvalue of the tangent stiffness) are marked."""
    specs = [p for p in result.probe_specs if p.name in result.probes]
    panels = max(len(specs), 1)
    figure, grid = plt.subplots(
        1, panels, figsize=(3.4 * panels + 0.6, 4.0), sharey=True, squeeze=False
    )
    negative = np.asarray(result.extra.get("negative_eigenvalues", []))
    unstable = negative > 0 if len(negative) == len(result.time) else np.zeros(0, bool)

    def draw(axes: Any, x: np.ndarray, label: str) -> None:
        axes.plot(x, result.time, marker=".", label=label)
        if unstable.any():
            axes.plot(x[unstable], result.time[unstable], "rx", ms=5)

    if not specs:
        draw(grid[0, 0], _largest_displacement(result), "max |u|")
        grid[0, 0].set(xlabel="largest nodal displacement [m]")
        grid[0, 0].grid(alpha=0.3)
    for axes, probe in zip(grid[0], specs, strict=False):
        values = result.probes[probe.name]
        moved = probe.type == "position"
        for c, component in enumerate(probe.components):
            shift = values[0, c] if moved else 0.0
            draw(axes, values[:, c] - shift, ("d" if moved else "") + component)
        what = "displacement" if moved else probe.type.replace("_", " ")
        axes.set(xlabel=f"{probe.name} {what} [{probe.unit}]")
        axes.set_title(
            f"{probe.name} at {probe.at.beam}@{probe.at.arc_length:g} m", fontsize="medium"
        )
        axes.legend(fontsize="small")
        axes.grid(alpha=0.3)
    grid[0, 0].set_ylabel("load factor [-]")
    note = " (x: unstable)" if unstable.any() else ""
    figure.suptitle(f"Load-displacement: {scene.title}{note}", fontsize="medium")
    return _save(plt, figure, folder, "load_displacement.png")


def _mode_keys(result: Result) -> tuple[str, str]:
    """(shapes, values) keys of the result's modes: natural or buckling modes."""
    if result.analysis == "buckling":
        return "buckling_modes", "buckling_factors"
    return "mode_shapes", "frequencies_hz"


def _mode_caption(result: Result, k: int) -> str:
    values = np.ravel(result.extra.get(_mode_keys(result)[1], []))
    if k >= len(values):
        return f"mode {k + 1}"
    if result.analysis == "buckling":
        return f"mode {k + 1}: load factor {values[k]:.5g}"
    unstable = " (unstable)" if values[k] < 0 else ""
    return f"mode {k + 1}: {values[k]:.4g} Hz{unstable}"


def mode_vectors(result: Result) -> np.ndarray:
    """Mode shapes as full-coordinate rows (n_modes, n_full), whatever layout the solver used."""
    system = result.system
    shapes_key, values_key = _mode_keys(result)
    shapes = np.asarray(result.extra.get(shapes_key, np.zeros((0, system.n_full))), float)
    count = len(np.ravel(result.extra.get(values_key, [])))
    if shapes.ndim != 2:
        return np.zeros((0, system.n_full))
    if shapes.shape[0] != count and shapes.shape[1] == count:
        shapes = shapes.T
    if shapes.shape[1] == system.n and system.n != system.n_full:
        shapes = (system.D @ shapes.T).T
    return shapes


def _mode_lines(result: Result, vectors: np.ndarray) -> tuple[list[np.ndarray], float]:
    """Centre lines of the reference and of each mode (unit amplitude) and a drawing scale."""
    reference = result.q[0]
    base = centre_lines(result.system, reference)
    shifted = centre_lines(result.system, reference + vectors)
    span = max(max(float(np.ptp(line[0], axis=0).max()) for line in base), 1e-9)
    amplitude = max(
        max(float(np.abs(s - b).max()) for s, b in zip(shifted, base, strict=True)), 1e-300
    )
    return base, 0.15 * span / amplitude


def _modes(plt: Any, folder: Path, scene: Scene, result: Result) -> str | None:
    vectors = mode_vectors(result)
    if not len(vectors):
        return None
    count = len(vectors)
    columns = min(count, 2)
    rows = -(-count // columns)
    figure, grid = plt.subplots(rows, columns, figsize=(5.0 * columns, 2.6 * rows), squeeze=False)
    for k, axes in enumerate(grid.ravel()):
        if k >= count:
            axes.axis("off")
            continue
        base, scale = _mode_lines(result, vectors[k : k + 1])
        deformed = centre_lines(result.system, result.q[0] + scale * vectors[k])
        for b, d in zip(base, deformed, strict=True):
            axes.plot(*b[0].T, color="0.6", lw=1.5)
            axes.plot(*d[0].T, color="C0", lw=1.5)
        axes.set_title(_mode_caption(result, k), fontsize="medium")
        axes.set_aspect("equal", adjustable="datalim")
        axes.grid(alpha=0.3)
    buckling = result.analysis == "buckling"
    what = "Buckling modes" if buckling else "Mode shapes"
    figure.suptitle(f"{what}: {scene.title}", fontsize="medium")
    return _save(plt, figure, folder, "buckling.png" if buckling else "modes.png")


# ---------------------------------------------------------------------------- animation
def _frames(scene: Scene, result: Result) -> tuple[list[np.ndarray], list[str]]:
    """Centre lines of every frame and its caption."""
    if result.analysis in ("modes", "buckling"):
        vectors = mode_vectors(result)
        if not len(vectors):
            return [], []
        _, scale = _mode_lines(result, vectors[:1])
        phases = np.linspace(0, 2 * np.pi, min(scene.output.frames, 48), endpoint=False)
        q = result.q[0] + scale * np.sin(phases)[:, None] * vectors[0]
        return centre_lines(result.system, q), [_mode_caption(result, 0)] * len(phases)
    index = _instants(len(result.time), scene.output.frames)
    name, unit = ("load factor", "") if result.analysis == "static" else ("t", " s")
    return centre_lines(result.system, result.q[index]), [
        f"{name} = {result.time[i]:.3f}{unit}" for i in index
    ]


def write_animation(folder: Path, scene: Scene, result: Result) -> str | None:
    """animation.gif of the moving beam: each frame blits the beams onto a cached background."""
    plt = _pyplot()
    try:
        from PIL import Image
    except ImportError:
        raise PlottingUnavailable(
            f"animation skipped: writing a GIF needs pillow; {INSTALL_HINT}"
        ) from None
    lines, captions = _frames(scene, result)
    if not captions:
        return None
    figure, axes = plt.subplots(figsize=(5.6, 4.2), dpi=80)
    xlim, ylim = _limits(lines)
    axes.set(xlim=xlim, ylim=ylim, xlabel="x [m]", ylabel="y [m]", title=_wrap(scene.title))
    axes.set_aspect("equal")
    axes.grid(alpha=0.3)
    artists = [axes.plot([], [], lw=2, animated=True)[0] for _ in lines]
    caption = axes.text(0.02, 0.95, "", transform=axes.transAxes, va="top", animated=True)
    canvas = figure.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(figure.bbox)
    images, palette = [], None
    for frame, text in enumerate(captions):
        canvas.restore_region(background)
        for artist, line in zip(artists, lines, strict=True):
            artist.set_data(line[frame, :, 0], line[frame, :, 1])
            axes.draw_artist(artist)
        caption.set_text(text)
        axes.draw_artist(caption)
        rgb = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())
        # one adaptive palette from the first frame, reused: quantizing every frame is slow
        palette = palette or rgb.quantize(colors=128)
        images.append(rgb.quantize(palette=palette, dither=Image.Dither.NONE))
    plt.close(figure)
    images[0].save(
        folder / "animation.gif", save_all=True, append_images=images[1:], duration=50, loop=0
    )
    return "animation.gif"


def make_plots(
    folder: Path, scene: Scene, result: Result, *, plots: bool = True, animate: bool = False
) -> list[str]:
    """Write the plots (and the animation) of a result into folder; returns the file names."""
    plt = _pyplot()
    folder = Path(folder)
    with plt.rc_context({"axes.titlesize": "medium", "figure.titlesize": "medium"}):
        return _draw_all(plt, folder, scene, result, plots, animate)


def _draw_all(
    plt: Any, folder: Path, scene: Scene, result: Result, plots: bool, animate: bool
) -> list[str]:
    written: list[str | None] = []
    if plots:
        if result.analysis in ("modes", "buckling"):
            written.append(_modes(plt, folder, scene, result))
        else:
            if result.analysis == "dynamic":
                written.append(_trajectory(plt, folder, scene, result))
                written.append(_probes(plt, folder, scene, result))
            else:
                written.append(_load_displacement(plt, folder, scene, result))
            written += [_energy(plt, folder, scene, result), _shapes(plt, folder, scene, result)]
    if animate:
        written.append(write_animation(folder, scene, result))
    return [name for name in written if name]
