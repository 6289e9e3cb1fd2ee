"""The moving beams as a GIF (pillow), an MP4 (ffmpeg) or an HTML animation for notebooks.

Frames are evenly spaced in time (or load factor; modal runs: one period of a mode), so the
playback speed is constant and said in the title ("0.25x real time at 20 frames/s"). Each
frame draws the beams with the deformation magnified by `scale`, the joints and the beam
names, optionally coloured by a smoothed field. The GIF blits the beams onto a cached
background and quantizes every frame to one palette, which keeps long animations fast.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .fields import field_name
from .figures import (
    PlottingUnavailable,
    draw_model,
    field_label,
    instants,
    mode_caption,
    new_figure,
    title,
)
from .geometry import Magnified, limits, mode_amplitude, mode_vectors, nodal_on_arc, refined_arc

if TYPE_CHECKING:
    from .result_data import ResultData

FPS = 20
FRAMES = 100
MODE_PHASES = 48  # frames of one period of a mode


@dataclass(frozen=True)
class Frames:
    """What every frame shows: the drawn lines, the field values on them, the captions."""

    drawn: Magnified
    lines: list[np.ndarray]  # per beam (frames, points, 2)
    values: list[np.ndarray] | None  # per beam (frames, points) of the colour field
    captions: list[str]
    speed: str  # the playback speed, for the title


def frames_of(
    result: ResultData, frames: int, scale: float, color_by: str | None, fps: int, mode: int = 1
) -> Frames:
    """The frames of a result: even instants, or one period of a mode for modal runs."""
    system = result.system
    field = field_name(color_by) if color_by else None
    if result.analysis in ("modes", "buckling"):
        vectors = mode_vectors(result)
        if not len(vectors):
            raise ValueError(f"this {result.analysis} result holds no mode shapes")
        vector = vectors[mode - 1]
        phases = np.linspace(0, 2 * np.pi, min(frames, MODE_PHASES), endpoint=False)
        q = result.q[0] + mode_amplitude(result, vector) * np.sin(phases)[:, None] * vector
        drawn = Magnified(system, q, 1.0)
        caption = mode_caption(result, mode - 1)
        lines = drawn.lines()
        return Frames(drawn, lines, None, [caption] * len(phases), "one period")
    index = instants(result, frames)
    drawn = Magnified(system, result.q[index], scale)
    lines = drawn.lines()
    values = None
    if field is not None:
        values = [
            nodal_on_arc(result.fields, field, b, refined_arc(system, beam.name))[index]
            for b, beam in enumerate(system.model.beams)
        ]
    unit = "" if result.analysis == "static" else " s"
    captions = [f"{result.abscissa_name} = {result.time[i]:.3f}{unit}" for i in index]
    span = result.time[index[-1]] - result.time[index[0]] if len(index) > 1 else 0.0
    per_frame = span / max(len(index) - 1, 1)
    if result.analysis == "static":
        speed = f"load factor {per_frame * fps:.3g} per second"
    else:
        speed = f"{per_frame * fps:.3g}x real time"
    return Frames(drawn, lines, values, captions, f"{speed} at {fps} frames/s")


class View:
    """A figure with one artist per beam, the joints, the beam names and a caption."""

    def __init__(self, result: ResultData, frames: Frames, scale: float, color_by: str | None):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection
        from matplotlib.colors import Normalize

        self.result, self.frames = result, frames
        self.figure = new_figure(figsize=(6.4, 4.8), dpi=80)
        self.canvas = FigureCanvasAgg(self.figure)
        axes = self.axes = self.figure.subplots()
        xlim, ylim = limits(frames.lines)
        magnified = f", deformation ×{scale:g}" if scale != 1.0 else ""
        heading = title(result, f"Animation ({frames.speed}{magnified})")
        axes.set(xlim=xlim, ylim=ylim, xlabel="x [m]", ylabel="y [m]")
        axes.set_title(heading, fontsize="small")
        axes.set_aspect("equal")
        axes.grid(alpha=0.3)
        self.norm = None
        if frames.values is not None:
            largest = max(float(np.nanmax(np.abs(v))) for v in frames.values) or 1.0
            self.norm = Normalize(-largest, largest)
            self.beams = [
                LineCollection([], linewidths=2.5, cmap="coolwarm", norm=self.norm)
                for _ in frames.lines
            ]
            for artist in self.beams:
                axes.add_collection(artist)
            self.figure.colorbar(
                self.beams[0], ax=axes, label=field_label(field_name(color_by)), shrink=0.8
            )
        else:
            self.beams = [axes.plot([], [], lw=2)[0] for _ in frames.lines]
        self.caption = axes.text(0.02, 0.95, "", transform=axes.transAxes, va="top")
        self.model_artists: list[Any] = []

    def draw(self, k: int) -> list[Any]:
        """Set every artist to frame k; returns the artists that change."""
        for b, artist in enumerate(self.beams):
            line = self.frames.lines[b][k]
            if self.frames.values is None:
                artist.set_data(line[:, 0], line[:, 1])
            else:
                artist.set_segments(np.stack([line[:-1], line[1:]], axis=1))
                values = self.frames.values[b][k]
                artist.set_array(0.5 * (values[:-1] + values[1:]))
        for artist in self.model_artists:
            artist.remove()
        self.model_artists = draw_model(self.axes, self.result, self.frames.drawn, k, legend=False)
        self.caption.set_text(self.frames.captions[k])
        return [*self.beams, *self.model_artists, self.caption]


def _gif(view: View, path: Path, fps: int) -> None:
    try:
        from PIL import Image
    except ImportError:
        raise PlottingUnavailable(
            "writing a GIF needs pillow; install it with `pip install 'ancf[plot]'`"
        ) from None
    for artist in view.draw(0):
        artist.set_animated(True)
    canvas = view.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(view.figure.bbox)
    images, palette = [], None
    for k in range(len(view.frames.captions)):
        canvas.restore_region(background)
        for artist in view.draw(k):
            artist.set_animated(True)
            view.axes.draw_artist(artist)
        rgb = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())
        # one adaptive palette from the first frame, reused: quantizing every frame is slow
        palette = palette or rgb.quantize(colors=128)
        images.append(rgb.quantize(palette=palette, dither=Image.Dither.NONE))
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
    )


def _animation(view: View, fps: int) -> Any:
    from matplotlib.animation import FuncAnimation

    return FuncAnimation(
        view.figure, view.draw, frames=len(view.frames.captions), interval=1000 / fps, blit=False
    )


def animate(
    result: ResultData,
    path: str | Path | None = None,
    *,
    scale: float = 1.0,
    frames: int = FRAMES,
    fps: int = FPS,
    color_by: str | None = None,
    mode: int = 1,
) -> Any:
    """Write path (.gif, .mp4 or .html) and return it; without path, an HTML animation for a
    notebook (IPython's HTML object where IPython is installed, else the HTML text)."""
    if not len(result.time):
        raise ValueError("the result has no samples to animate")
    view = View(result, frames_of(result, frames, scale, color_by, fps, mode), scale, color_by)
    if path is None:
        text = _animation(view, fps).to_jshtml(fps=fps)
        try:
            from IPython.display import HTML
        except ImportError:
            return text
        return HTML(text)
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".gif":
        _gif(view, path, fps)
    elif suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise PlottingUnavailable("writing an MP4 needs ffmpeg on PATH; write a .gif instead")
        from matplotlib.animation import FFMpegWriter

        _animation(view, fps).save(path, writer=FFMpegWriter(fps=fps))
    elif suffix == ".html":
        path.write_text(_animation(view, fps).to_jshtml(fps=fps), encoding="utf-8")
    else:
        raise ValueError(f"{path.name}: an animation is a .gif, .mp4 or .html file")
    return path
