"""Batch and first-run behaviour: progress in logs, the first compile announced and timed apart,
each warning once with its real reason, a replayable command, the default results folder,
`ancf compile`."""

from __future__ import annotations

import io
import json
import shlex
from pathlib import Path

import pytest
from conftest import REPO, needs_compiler
from conftest import run_ancf as ancf

from ancf_runtime.app import cli, install, progress
from ancf_runtime.kernels.paths import generated_dir
from ancf_runtime.solvers.cengine import binding

SCENE = str(REPO / "scenes" / "paper_pendulum.toml")


def summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


def test_progress_writes_a_line_every_interval_in_a_log() -> None:
    now = [0.0]
    log = io.StringIO()  # not a terminal: auto is "log"
    line = progress.Progress(log, clock=lambda: now[0], interval=5.0)
    assert line.mode == "log"
    for t in range(1, 13):  # a report every simulated 0.1 s, one second of wall time each
        now[0] = float(t)
        line(0.1 * t, 2.0, 100 * t)
    lines = log.getvalue().splitlines()
    assert len(lines) == 2 and all("\r" not in x for x in lines)
    assert (
        lines[0].startswith("ancf: ") and "25.0% t = 0.5/2 s" in lines[0] and "ETA 15 s" in lines[0]
    )
    assert "t = 1/2 s" in lines[1]
    line.note("compiling kernels")
    assert log.getvalue().endswith("ancf: compiling kernels\n")
    silent = io.StringIO()
    quiet = progress.Progress(silent, mode="none", clock=lambda: now[0])
    quiet(1.0, 2.0, 10)
    quiet.note("x")
    assert silent.getvalue() == ""
    with pytest.raises(ValueError, match="allowed: auto, bar, log, none"):
        progress.resolve("fast", log)


def test_run_with_stderr_in_a_log_reports_progress(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setattr(progress, "LOG_SECONDS", 0.0)
    monkeypatch.setattr(binding, "PROGRESS_SECONDS", 0.0)
    out = tmp_path / "out"
    args = ["run", SCENE, "--out", str(out), "--no-plots", "--set", "solver.end_time=0.5"]
    assert cli.main(args) == 0
    err = capsys.readouterr().err
    steps = [line for line in err.splitlines() if "steps/s" in line]
    assert steps and all(line.startswith("ancf: ") and "t = " in line for line in steps)
    assert cli.main([*args, "--progress", "none"]) == 0
    assert "steps/s" not in capsys.readouterr().err


@needs_compiler
def test_first_run_says_it_compiles_and_times_it_apart(tmp_path) -> None:
    cache = str(tmp_path / "cache")
    first = ancf("run", SCENE, "--out", str(tmp_path / "a"), "--no-plots", ANCF_CACHE_DIR=cache)
    assert first.returncode == 0, first.stderr
    notes = [x for x in first.stderr.splitlines() if "compiling kernels (first run" in x]
    assert len(notes) == 1, first.stderr
    wall = summary(tmp_path / "a")["wall_time"]
    assert wall["compile"] > 0.1 and wall["analysis"] < wall["compile"]
    total = sum(wall[k] for k in ("setup", "compile", "analysis", "output", "plots"))
    assert total == pytest.approx(wall["total"], rel=1e-6)
    second = ancf("run", SCENE, "--out", str(tmp_path / "b"), "--no-plots", ANCF_CACHE_DIR=cache)
    assert "compiling" not in second.stderr and summary(tmp_path / "b")["wall_time"]["compile"] == 0


def test_without_a_compiler_the_warning_comes_once_with_its_reason(tmp_path) -> None:
    done = ancf(
        "run",
        SCENE,
        "--out",
        str(tmp_path / "a"),
        "--no-plots",
        "--set",
        "solver.end_time=0.01",
        CC="no-such-compiler",
        ANCF_CACHE_DIR=str(tmp_path / "cache"),
    )
    assert done.returncode == 0, done.stderr
    warned = [x for x in done.stderr.splitlines() if "warning" in x]
    assert len(warned) == 1 and "'no-such-compiler' is not on PATH" in warned[0]
    info = summary(tmp_path / "a")
    assert info["backend"] == "numpy" and "no-such-compiler" in info["backend_reason"]
    assert "no-such-compiler" in info["notes"]["engine_fallback"]
    asked = ancf(
        "run", SCENE, "--out", str(tmp_path / "b"), "--no-plots", "--backend", "numpy",
        "--set", "solver.end_time=0.01",
    )  # fmt: skip
    assert asked.returncode == 0 and "warning" not in asked.stderr
    info = summary(tmp_path / "b")
    assert info["backend_reason"] == "the NumPy backend was asked for"
    assert "compiler" not in info["notes"]["engine_fallback"]


def test_summary_command_replays_the_run(tmp_path) -> None:
    out = tmp_path / "first"
    done = ancf(
        "run", SCENE, "--out", str(out), "--no-plots", "--backend", "numpy",
        "--set", "solver.end_time=0.02", "--set", "beams.arm.elements=3",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    info = summary(out)
    command = info["command"]
    assert command[:2] == ["ancf", "run"] and "--no-plots" in command and "numpy" in command
    replay = [a if a != str(out) else str(tmp_path / "again") for a in command[1:]]
    again = ancf(*replay, cwd=Path(info["working_directory"]))
    assert again.returncode == 0, again.stderr + shlex.join(replay)
    second = summary(tmp_path / "again")
    assert second["scene"]["sha256"] == info["scene"]["sha256"]
    assert second["statistics"]["steps"] == info["statistics"]["steps"] == 20


def test_out_defaults_to_out_and_the_scene_name(tmp_path) -> None:
    done = ancf(
        "run", SCENE, "--no-plots", "--quiet", "--set", "solver.end_time=0.01", cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "out" / "paper_pendulum" / "result.npz").is_file()
    assert summary(tmp_path / "out" / "paper_pendulum")["command"][3:5] == [
        "--out",
        str(Path("out") / "paper_pendulum"),
    ]


@needs_compiler
def test_precompile_builds_what_the_cache_lacks(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("ANCF_CACHE_DIR", str(tmp_path))
    small = [(generated_dir() / "element_common.c", "kernels")]
    monkeypatch.setattr(install, "shipped_sources", lambda: small)
    first = install.precompile(jobs=1)
    assert [(lib.source.name, lib.status) for lib in first] == [("element_common.c", "compiled")]
    again = install.precompile(jobs=1)
    assert [lib.status for lib in again] == ["cached"]
    text = install.report(first + again, 1.0)[0]
    assert "1 compiled, 1 already in the cache, 0 failed" in text and str(tmp_path) in text


def test_shipped_sources_are_every_module_and_stepper() -> None:
    names = {path.name for path, _ in install.shipped_sources()}
    assert {"element_common.c", "floating_frame.c", "stepper_elastic_gl_exact_full.c"} <= names
    assert len(names) == len(set(generated_dir().glob("*.c")))


def test_compile_without_a_compiler_says_so_and_succeeds(tmp_path) -> None:
    done = ancf("compile", CC="no-such-compiler", ANCF_CACHE_DIR=str(tmp_path))
    assert done.returncode == 0
    assert "no C compiler" in done.stderr and "NumPy kernels" in done.stderr
