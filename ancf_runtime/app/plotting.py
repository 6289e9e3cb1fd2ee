"""The PNG plots and the GIF of a run's results folder; the figures themselves are the Result's
(core.figures, core.animation), drawn with the scene's title and [output] settings.

dynamic: trajectory.png (x-y path of each position probe), probes.png, energy.png and
shapes.png (the deformed shape at a few instants); static: load_displacement.png, energy.png
and shapes.png; modes: modes.png (the state the modes are about and each scaled mode shape);
buckling: buckling.png (the buckling modes with their load factors). --animate adds
animation.gif. [output] scale magnifies the deformation of shapes.png and the GIF, color_by
colours shapes.png by a field. Without matplotlib (or pillow, for the GIF)
PlottingUnavailable says how to install it; the command line then warns and skips the pictures.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..core import animation, figures
from ..core.figures import PlottingUnavailable
from ..core.files import replace_file

if TYPE_CHECKING:
    from ..core.results import Result
    from .scene import Scene

__all__ = ["PlottingUnavailable", "make_plots"]

DPI = 110


def _save(figure: Any | None, folder: Path, name: str) -> str | None:
    if figure is None:
        return None
    replace_file(folder / name, lambda path: figure.savefig(path, dpi=DPI))
    return name


def _figures(scene: Scene, result: Result) -> list[tuple[str, Any]]:
    """(file name, figure) of every plot of the analysis; a figure may be None (nothing to draw)."""
    name = scene.title
    if result.analysis == "modes":
        return [("modes.png", figures.modes_figure(result, name))]
    if result.analysis == "buckling":
        return [("buckling.png", figures.modes_figure(result, name))]
    out = []
    if result.analysis == "dynamic":
        out += [
            ("trajectory.png", figures.trajectory_figure(result, name)),
            ("probes.png", figures.probes_figure(result, name)),
        ]
    else:
        out.append(("load_displacement.png", figures.load_displacement_figure(result, name)))
    color_by = None if scene.output.color_by == "time" else scene.output.color_by
    shapes = figures.shapes_figure(
        result, scene.output.scale, color_by, scene.output.snapshots, name
    )
    return [*out, ("energy.png", figures.energy_figure(result, name)), ("shapes.png", shapes)]


def make_plots(
    folder: Path, scene: Scene, result: Result, *, plots: bool = True, animate: bool = False
) -> list[str]:
    """Write the plots (and the animation) of a result into folder; returns the file names."""
    folder = Path(folder)
    written: list[str | None] = []
    try:
        if plots:
            written += [_save(figure, folder, file) for file, figure in _figures(scene, result)]
        if animate:
            color_by = None if scene.output.color_by == "time" else scene.output.color_by
            replace_file(
                folder / "animation.gif",
                lambda path: animation.animate(
                    result,
                    path,
                    scale=scene.output.scale,
                    frames=scene.output.frames,
                    color_by=color_by,
                ),
            )
            written.append("animation.gif")
    except PlottingUnavailable as error:
        raise PlottingUnavailable(f"plots skipped: {error}, or pass --no-plots") from None
    return [name for name in written if name]
