"""The run pipeline: scene -> model -> system -> analysis -> result -> files.

Every run passes these stages in this order, whoever starts it: ``ancf run``, a sweep case or
a Python user (:func:`run_scene`). The stages are listed once, here:

1. scene:    read and validate the TOML file (model, probes, settings)        scene.load_scene
2. system:   assemble the model: kernels, constraint elimination, matrices    scene.build_system
3. analysis: static, modes or dynamic (ANCF or floating frame) -> Result      analyse
4. files:    result.npz, CSVs, summary.json, the VTK series, then plots       write_files

load_result(folder) reads stage 4's files back into the Result that wrote them. Kernels that
compile on first use (stages 2 and 3) are timed apart: summary.json's wall_time has "compile",
and "setup" and "analysis" exclude it.
"""

from __future__ import annotations

import importlib.util
import json
import os
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..kernels import compiler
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


def prepare_folder(
    folder: Path, scene: Scene | None = None, vtk: bool = False, key: str = "--out"
) -> None:
    """Make folder ready for a run's files, after the whole model was checked: create it, refuse
    when a file the run would write is there but is not an earlier ancf run's (the user's own),
    and remove only the files an earlier run's summary.json lists (the summary last). key: the
    argument's name in the interface used ("--out", or "out" in Python)."""
    from ..kernels.artifacts import os_reason
    from .output import earlier_files, foreign_files

    if not str(folder).strip():
        raise SceneError(folder, key, "must name a folder, got an empty string")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probes = [p.name for p in scene.probes] if scene is not None else []
        foreign = foreign_files(folder, probes, vtk or bool(scene and scene.output.vtk))
        if foreign:
            raise SceneError(
                folder,
                key,
                f"{foreign[0]} is there and no earlier ancf run's summary.json lists it; ancf "
                "does not overwrite files it did not write: move it, or choose another folder",
            )
        owned = sorted(earlier_files(folder), key=lambda name: name == "summary.json")
        for name in owned:
            old = folder / name
            if old.is_file() and not old.is_symlink():
                old.unlink()
        probe = write_probe(folder)
        probe.unlink()
    except OSError as error:
        raise SceneError(folder, key, f"cannot write results here: {os_reason(error)}") from None


def write_probe(folder: Path) -> Path:
    """A new empty file in folder, created exclusively (proves the folder is writable)."""
    import tempfile

    fd, name = tempfile.mkstemp(prefix=".ancf-write-test-", dir=folder)
    os.close(fd)
    return Path(name)


#: The scene keys of the settings a refused budget names (solvers.dynamics.budget).
SCENE_SETTINGS = {
    "every": "output.every",
    "time_step": "solver.time_step",
    "end_time": "solver.end_time",
    "max_stored_mb": "solver.max_stored_mb",
}


def stored_budget(scene: Scene, system: System):
    """The Budget of a dynamic scene's stored samples (None for static and modal scenes)."""
    if scene.dynamic is None:
        return None
    from ..solvers.dynamics.budget import system_budget

    return system_budget(system, scene.dynamic, scene.probes, scene.output.fields)


def check_model(scene: Scene, system: System) -> None:
    """Everything about a scene that can be refused before anything runs or is written: the
    solver is installed, a static model is held by its joints, a dynamic run's stored samples
    fit in solver.max_stored_mb. Raises SceneError in scene words."""
    from ..core.errors import ModelError, OptionError

    require_solver(scene)
    if scene.analysis == "static":
        from ..solvers.held import require_held

        try:
            require_held(system)
        except ModelError as error:
            raise SceneError(scene.path, "joints", str(error)) from None
    budget = stored_budget(scene, system)
    if budget is not None:
        from ..solvers.dynamics.budget import check_budget

        try:
            check_budget(budget, scene.dynamic, SCENE_SETTINGS)
        except OptionError as error:
            raise SceneError(scene.path, SCENE_SETTINGS[error.field], str(error)) from None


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
    write_error: str = ""  # why writing the files stopped ("" when they all were written)
    compiled: list[float] = field(default_factory=lambda: [0.0, 0.0])  # s, in setup, analysis

    @property
    def analysis_time(self) -> float:
        """Wall time of the analysis (s), without compiling kernels."""
        return self.marks[2] - self.marks[1] - self.compiled[1]

    def wall_time(self, now: float, plot_time: float = 0.0) -> dict[str, float]:
        """summary.json's wall_time (s): setup, compile, analysis, output, plots, total."""
        marks = self.marks
        return {
            "setup": marks[1] - marks[0] - self.compiled[0],
            "compile": sum(self.compiled),
            "analysis": self.analysis_time,
            "output": now - marks[2] - plot_time,
            "plots": plot_time,
            "total": now - marks[0],
        }


class CompileNotice:
    """Calls note("compiling kernels (first run)...") once, when the first kernel compiles
    inside any of its blocks (``with notice:``)."""

    def __init__(self, note: Callable[[str], None] | None) -> None:
        self.note, self.said = note, False

    def __call__(self, source: str) -> None:
        if self.note is not None and not self.said:
            self.said = True
            self.note("compiling kernels (first run; later runs load them from the cache)...")

    def __enter__(self) -> None:
        self.block = compiler.observe(self)
        self.block.__enter__()

    def __exit__(self, *exc: object) -> None:
        self.block.__exit__(*exc)


def announce_compiles(note: Callable[[str], None] | None) -> CompileNotice:
    """A notice of the first compile (see CompileNotice); use it in a with statement."""
    return CompileNotice(note)


def write_files(
    folder: Path,
    run: Run,
    command: Sequence[str],
    plots: bool,
    animate: bool,
    vtk: bool = False,
) -> list[str]:
    """Stage 4: results, the VTK series (vtk, or [output] vtk), summary.json, then plots (the
    summary is rewritten with the plots). command: the command line that replays the run."""
    from ..kernels.artifacts import os_reason
    from . import output

    scene, system, result = run.scene, run.system, run.result
    files: list[str] = []
    writing = ""  # the file being written when writing failed

    def attempt(name: str, write: Callable[[], list[str]]) -> None:
        nonlocal writing
        if writing:
            return
        try:
            files.extend(write())
        except OSError as error:
            writing = name
            reason = f"writing {name} into {folder} failed ({os_reason(error)})"
            run.write_error = reason
            run.message = f"{run.message}; {reason}" if run.message else reason
            run.status = "failed"

    if result is not None:
        attempt("result.npz", lambda: output.write_results(folder, result, scene.output.fields))
        if vtk or scene.output.vtk:
            attempt("the ParaView series", lambda: output.write_vtk(folder, result))
    files.append("summary.json")

    def write_summary(plot_time: float = 0.0) -> None:
        content = output.summary(
            scene,
            system,
            result,
            status=run.status,
            message=run.message,
            wall_time=run.wall_time(time.perf_counter(), plot_time),
            files=files,
        )
        content["command"] = list(command)
        content["working_directory"] = os.getcwd()
        output.write_summary(folder, content)

    write_summary()  # an OSError here propagates: the caller says it in one line
    if not writing and result is not None and len(result.time) and (plots or animate):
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
    vtk: bool = False,
    note: Callable[[str], None] | None = None,
    out_key: str = "--out",
) -> Run:
    """Stages 2-4 for a loaded scene. A crash inside the analysis, or Ctrl-C, is a failed run
    (its message says why), not an exception; a bad model raises SceneError before anything
    runs and before `out` is touched. With `out`, the folder is prepared (prepare_folder) once
    the model is checked, and the files are written (also for a failed run, and a failure to
    write is a failed run whose summary.json says so). note: told once when a kernel compiles
    (the first run on a machine)."""
    from ..core.results import RunFailedWarning

    marks = [time.perf_counter() if started is None else started]
    compiled = [compiler.compile_seconds()]
    notice = announce_compiles(note)
    with notice:
        system = build_system(scene, backend)
    check_model(scene, system)
    if out is not None:
        prepare_folder(out, scene, vtk, out_key)
    budget = stored_budget(scene, system)
    if note is not None and budget is not None:
        note(f"storing {budget.describe()} of results")
    marks.append(time.perf_counter())
    compiled.append(compiler.compile_seconds())
    result, status, message = None, "ok", ""
    try:
        with notice, warnings.catch_warnings():
            warnings.simplefilter("ignore", RunFailedWarning)  # callers report failures
            result = analyse(scene, system, progress)
        result.title = scene.title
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
    compiled.append(compiler.compile_seconds())
    spent = [compiled[1] - compiled[0], compiled[2] - compiled[1]]
    run = Run(scene, system, result, status, message, marks, compiled=spent)
    if out is not None:
        run.files = write_files(out, run, command, plots, animate, vtk)
    return run


def run_scene(
    scene: str | Path | Scene,
    overrides: Sequence[str] = (),
    *,
    backend: str | None = None,
    out: str | Path | None = None,
    progress: ProgressCallback | None = None,
    vtk: bool = False,
) -> Result:
    """Run a scene file (or a loaded Scene) from Python and return its Result.

    overrides: "key.path=value" strings as in ``ancf run --set``. out: also write the result
    files there (no plots; vtk: with the ParaView series), as ``ancf run`` writes them, so that
    load_result(out) reads them back. Bad input raises SceneError; a failed simulation returns
    a Result with status "failed" and its message, and warns (RunFailedWarning).
    """
    from ..core.results import warn_if_failed

    if not isinstance(scene, Scene):
        scene = load_scene(scene, list(overrides))
    elif overrides:
        raise ValueError("overrides apply to a scene file; apply them before loading the Scene")
    if out is not None and not str(out).strip():
        raise SceneError(scene.path, "out", "must name a folder, got an empty string")
    folder = Path(out) if out is not None else None
    command = ["ancf", "run", str(scene.path), "--out", str(folder), "--no-plots"]
    command += [f"--set={s}" for s in overrides] + (["--backend", backend] if backend else [])
    command += ["--vtk"] if vtk else []
    run = execute(
        scene,
        backend=backend,
        out=folder,
        progress=progress,
        command=command,
        vtk=vtk,
        out_key="out",
    )
    if run.result is None:
        raise RuntimeError(run.message)
    warn_if_failed(run.result)
    return run.result


def load_result(folder: str | Path, backend: str = "numpy") -> Result:
    """The Result that ``ancf run`` (or run_scene with out) wrote into folder: every array of
    result.npz, and from summary.json the model (its System is rebuilt; backend: of its
    kernels), the probes, the status, the statistics and the solver's notes. Raises
    FileNotFoundError or ValueError naming the file and what is missing."""
    import numpy as np

    from ..core.results import Result

    folder = Path(folder)
    summary_path, npz_path = folder / "summary.json", folder / "result.npz"
    if not summary_path.is_file():
        raise FileNotFoundError(f"{summary_path}: no summary.json; is {folder} a results folder?")
    info = json.loads(summary_path.read_text(encoding="utf-8"))
    if not npz_path.is_file():
        stopped = f" (the run stopped before it had results: {info.get('message')})"
        raise FileNotFoundError(
            f"{npz_path}: no result.npz{stopped if info.get('message') else ''}"
        )
    if "result" not in info:
        raise ValueError(
            f"{summary_path}: has no 'result' entry (written by an older ancf); run the scene again"
        )
    with np.load(npz_path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    return Result.from_arrays(arrays, info["result"], backend)
