"""The run pipeline: scene -> model -> system -> analysis -> result -> files.

Every run passes these stages in this order, whoever starts it: ``ancf run``, a sweep case or
a Python user (:func:`run_scene`). The stages are listed once, here:

1. scene:    read and validate the TOML file (model, probes, settings)        scene.load_scene
2. system:   assemble the model: kernels, constraint elimination, matrices    scene.build_system
3. analysis: static, modes or dynamic (ANCF or floating frame) -> Result      analyse
4. files:    result.npz, CSVs, summary.json, then plots                       write_files
"""

from __future__ import annotations

import importlib.util
import os
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .scene import Scene, SceneError, build_system, load_scene

if TYPE_CHECKING:
    from ..core.results import Result
    from ..core.system import System

STAGES = ("scene", "system", "analysis", "files")
ProgressCallback = Callable[[float, float, int], None]


def require_solver(scene: Scene) -> None:
    """Refuse, as a scene error, an analysis whose solver module is not in this installation."""
    needed = {
        "static": "solvers.static",
        "modes": "solvers.modal",
        "buckling": "solvers.buckling",
    }.get(scene.analysis)
    key = "analysis"
    if scene.dynamic is not None:
        from ..solvers.dynamics.registry import stepper_module

        needed, key = stepper_module(scene.dynamic.integrator), "solver.integrator"
    if needed and importlib.util.find_spec(f"ancf_runtime.{needed}") is None:
        what = (
            scene.dynamic.integrator
            if scene.dynamic is not None
            else f"analysis {scene.analysis!r}"
        )
        raise SceneError(
            scene.path,
            key,
            f"{what} is not available: this installation lacks ancf_runtime.{needed}",
        )


def analyse(scene: Scene, system: System, progress: ProgressCallback | None = None) -> Result:
    """Stage 3: the scene's analysis on its system."""
    from ..solvers.analyses import run_buckling, run_dynamic, run_modes, run_static

    if scene.dynamic is not None:
        if scene.floating_frame is not None:
            from .. import floating_frame

            beam, modes, stiffening = scene.floating_frame
            return floating_frame.simulate(
                scene.model,
                beam,
                modes=modes,
                stiffening=stiffening,
                options=scene.dynamic,
                probes=scene.probes,
                backend=system.backend,
                progress=progress,
            )
        start = None
        if scene.initial is not None:
            from .start import prepare_start

            prepared = prepare_start(scene, system)
            if not isinstance(prepared, tuple):
                return prepared  # the static start failed
            system, start = prepared
        return run_dynamic(system, scene.dynamic, scene.probes, progress, start)
    if scene.analysis == "static":
        return run_static(system, scene.options, probes=scene.probes)
    if scene.analysis == "buckling":
        return run_buckling(system, scene.options, probes=scene.probes)
    return run_modes(system, scene.options, probes=scene.probes)


def prepare_folder(folder: Path) -> None:
    """Create the results folder and remove the files an earlier run left there."""
    from .output import stale_results

    try:
        folder.mkdir(parents=True, exist_ok=True)
        for old in stale_results(folder):
            old.unlink()
        probe = folder / ".ancf-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as error:
        raise SceneError(
            folder, "--out", f"cannot write results here: {error.strerror or error}"
        ) from None


@dataclass
class Run:
    """What one pass through the pipeline produced; result is None if the analysis crashed."""

    scene: Scene
    system: System | None
    result: Result | None
    status: str
    message: str
    marks: list[float]  # start, system built, analysed (perf_counter)
    files: list[str] = field(default_factory=list)

    @property
    def analysis_time(self) -> float:
        return self.marks[2] - self.marks[1]


def write_files(
    folder: Path,
    run: Run,
    command: Sequence[str],
    plots: bool,
    animate: bool,
) -> list[str]:
    """Stage 4: results, summary.json, then plots (the summary is rewritten with the plots)."""
    from . import output

    scene, system, result, marks = run.scene, run.system, run.result, run.marks
    files = output.write_results(folder, result) if result is not None else []
    files.append("summary.json")

    def write_summary(plot_time: float = 0.0) -> None:
        now = time.perf_counter()
        wall = {
            "setup": marks[1] - marks[0],
            "analysis": marks[2] - marks[1],
            "output": now - marks[2] - plot_time,
            "plots": plot_time,
            "total": now - marks[0],
        }
        content = output.summary(
            scene,
            system,
            result,
            status=run.status,
            message=run.message,
            wall_time=wall,
            files=files,
        )
        content["command"] = list(command)
        output.write_summary(folder, content)

    write_summary()
    if result is not None and len(result.time) and (plots or animate):
        plot_start = time.perf_counter()
        from . import plotting

        try:
            files += plotting.make_plots(folder, scene, result, plots=plots, animate=animate)
        except plotting.PlottingUnavailable as error:
            warnings.warn(str(error), stacklevel=1)
        except Exception as error:  # pictures are extras: never lose the results over them
            if os.environ.get("ANCF_DEBUG"):
                raise
            warnings.warn(f"plots failed ({type(error).__name__}: {error})", stacklevel=1)
        write_summary(time.perf_counter() - plot_start)
    return files


def execute(
    scene: Scene,
    *,
    backend: str | None = None,
    out: Path | None = None,
    plots: bool = False,
    animate: bool = False,
    progress: ProgressCallback | None = None,
    command: Sequence[str] = (),
    started: float | None = None,
) -> Run:
    """Stages 2-4 for a loaded scene. A crash inside the analysis, or Ctrl-C, is a failed run
    (its message says why), not an exception; a bad model raises SceneError before anything
    runs. With `out`, the files are written (also for a failed run)."""
    marks = [time.perf_counter() if started is None else started]
    system = build_system(scene, backend)
    require_solver(scene)
    marks.append(time.perf_counter())
    result, status, message = None, "ok", ""
    try:
        result = analyse(scene, system, progress)
        status, message = result.status, result.message
    except SceneError:
        raise
    except Exception as error:  # a crash inside the solver is a failed simulation
        if os.environ.get("ANCF_DEBUG"):
            raise
        status, message = "failed", f"the analysis stopped with {type(error).__name__}: {error}"
    except KeyboardInterrupt:
        status, message = "failed", "interrupted by the user"
    finally:
        if progress is not None and hasattr(progress, "close"):
            progress.close()
    marks.append(time.perf_counter())
    run = Run(scene, system, result, status, message, marks)
    if out is not None:
        run.files = write_files(out, run, command, plots, animate)
    return run


def run_scene(
    scene: str | Path | Scene,
    overrides: Sequence[str] = (),
    *,
    backend: str | None = None,
    out: str | Path | None = None,
    progress: ProgressCallback | None = None,
) -> Result:
    """Run a scene file (or a loaded Scene) from Python and return its Result.

    overrides: "key.path=value" strings as in ``ancf run --set``. out: also write the result
    files there (no plots). Bad input raises SceneError; a failed simulation returns a Result
    with status "failed" and its message.
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene, list(overrides))
    elif overrides:
        raise ValueError("overrides apply to a scene file; apply them before loading the Scene")
    folder = Path(out) if out is not None else None
    if folder is not None:
        prepare_folder(folder)
    run = execute(scene, backend=backend, out=folder, progress=progress)
    if run.result is None:
        raise RuntimeError(run.message)
    return run.result
