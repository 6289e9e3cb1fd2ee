"""The kernel cache never loads a damaged file, and no failure to compile or load is a crash.

Each test runs `ancf` in a subprocess on a private cache: a copy of one warm cache, damaged in
one way (a truncated library, garbage, another valid library in its place, an edited generated
variant), or a cache that cannot be written, or a compiler that hangs. Every run must finish
(exit 0), say what happened in one warning, and rebuild or fall back to NumPy.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, needs_compiler, run_ancf

from ancf_runtime.kernels import artifacts

SHORT = ("--no-plots", "--quiet", "--set", "solver.end_time=0.01")
VARIANT = ("--set", 'model.axial="engineering"', "--set", 'model.bending="linear"')


def warnings_of(done: subprocess.CompletedProcess) -> list[str]:
    return [line for line in done.stderr.splitlines() if line.startswith("ancf: warning:")]


def summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


def pendulum(cache: Path, out: Path, *extra: str, **env: str) -> subprocess.CompletedProcess:
    """A 10-step run of the paper pendulum on the given kernel cache."""
    return run_ancf(
        "run",
        "scenes/paper_pendulum.toml",
        "--out",
        str(out),
        *SHORT,
        *extra,
        ANCF_CACHE_DIR=str(cache),
        **env,
    )


@pytest.fixture(scope="module")
def warm_cache(tmp_path_factory) -> Path:
    """A cache holding the paper pendulum's libraries and the engineering/linear variant."""
    cache = tmp_path_factory.mktemp("warm") / "cache"
    out = tmp_path_factory.mktemp("warm_out")
    for extra in ((), VARIANT):
        done = pendulum(cache, out, *extra)
        assert done.returncode == 0, done.stderr
    return cache


@pytest.fixture
def cache(warm_cache: Path, tmp_path: Path) -> Path:
    """This test's own copy of the warm cache."""
    copy = tmp_path / "cache"
    shutil.copytree(warm_cache, copy)
    return copy


def library(cache: Path, stem: str) -> Path:
    (path,) = cache.glob(f"c/*/{stem}.so")
    return path


def truncate(path: Path, other: Path) -> None:
    os.truncate(path, path.stat().st_size // 2)


def garbage(path: Path, other: Path) -> None:
    path.write_bytes(os.urandom(4096))


def other_library(path: Path, other: Path) -> None:
    shutil.copyfile(other, path)  # a valid library, but not this one


@needs_compiler
@pytest.mark.parametrize("damage", [truncate, garbage, other_library])
def test_a_damaged_library_is_rebuilt_once_with_a_warning(cache, tmp_path, damage) -> None:
    """Before verification a truncated .so crashed every run with a bus error (exit 135)."""
    kernels, stepper = (
        library(cache, "elastic_gl_exact_full"),
        library(cache, "stepper_elastic_gl_exact_full"),
    )
    common = library(cache, "element_common")
    damage(kernels, common)
    damage(stepper, common)
    assert artifacts.file_problem(kernels) and artifacts.file_problem(stepper)
    done = pendulum(cache, tmp_path / "a")
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    damaged = warnings_of(done)
    assert len(damaged) == 2, done.stderr
    assert all("is damaged" in w and "rebuilding it" in w for w in damaged)
    assert {Path(w.split("cached library ")[1].split(" is damaged")[0]) for w in damaged} == {
        kernels,
        stepper,
    }
    assert artifacts.file_problem(kernels) == "" and artifacts.file_problem(stepper) == ""
    info = summary(tmp_path / "a")
    assert info["backend"] == "c" and info["notes"]["engine"] == "c"  # rebuilt, not skipped
    again = pendulum(cache, tmp_path / "b")
    assert again.returncode == 0 and warnings_of(again) == []  # rebuilt once


def test_file_problem_names_each_kind_of_damage(tmp_path) -> None:
    """The verification itself: intact, missing record, changed content, unreadable."""
    built = tmp_path / "x.tmp"
    built.write_bytes(b"\x7fELF" + b"\0" * 100)
    target = tmp_path / "x.so"
    artifacts.install_file(built, target)
    assert artifacts.file_problem(target) == ""
    assert (tmp_path / "x.so.sha256").read_text().strip() == artifacts.sha256_of(target)
    target.write_bytes(b"\x7fELF" + b"\1" * 100)
    assert "does not match" in artifacts.file_problem(target)
    artifacts.record_of(target).unlink()
    assert artifacts.file_problem(target) == "missing"  # a cache miss: compiled, not loaded
    assert not list(tmp_path.glob(".tmp-*"))  # no temporary file left behind


def test_a_damaged_generated_variant_is_generated_again(cache, tmp_path) -> None:
    """An edited variant .py gave a traceback; now it is generated again, never imported."""
    (python,) = cache.glob("variants/*/elastic_eng_linear_full.py")
    python.write_text(python.read_text() + "\nthis is not python(\n")
    done = pendulum(cache, tmp_path / "a", *VARIANT, "--backend", "numpy")
    assert done.returncode == 0, done.stderr
    (warning,) = warnings_of(done)
    assert "kernel variant" in warning and "elastic_eng_linear_full.py does not match" in warning
    assert artifacts.folder_problem(python.parent) == ""
    again = pendulum(cache, tmp_path / "b", *VARIANT, "--backend", "numpy")
    assert again.returncode == 0 and warnings_of(again) == []


@needs_compiler
def test_a_hanging_compiler_is_stopped_and_numpy_runs(tmp_path) -> None:
    """A compiler that never ends is killed (with its children) after ANCF_COMPILE_TIMEOUT."""
    marker = f"sleep {600000 + os.getpid() % 100000}"  # a command line only this test runs
    hang = tmp_path / "hangcc"
    hang.write_text(
        "#!/bin/sh\n"
        'for a in "$@"; do [ "$a" = --version ] && { echo fake 1.0; exit 0; }; done\n'
        f"{marker}\n"
    )
    hang.chmod(0o755)
    done = pendulum(tmp_path / "cache", tmp_path / "a", CC=str(hang), ANCF_COMPILE_TIMEOUT="1")
    assert done.returncode == 0, done.stderr
    (warning,) = warnings_of(done)  # one warning, although several libraries were needed
    assert "did not finish within 1 s" in warning and "ANCF_COMPILE_TIMEOUT" in warning
    assert summary(tmp_path / "a")["backend"] == "numpy"
    left = subprocess.run(["pgrep", "-f", marker], capture_output=True, text=True)
    assert left.stdout == ""  # the compiler's own children were killed too


@needs_compiler
def test_a_cache_path_under_a_file_builds_into_a_temporary_folder(tmp_path) -> None:
    """ANCF_CACHE_DIR runs through a file: one warning, the run still uses C, nothing is
    written next to the file."""
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    done = pendulum(blocker / "cache", tmp_path / "a", *VARIANT)
    assert done.returncode == 0, done.stderr
    (warning,) = warnings_of(done)
    assert "cannot be written (Not a directory)" in warning and "temporary folder" in warning
    assert summary(tmp_path / "a")["backend"] == "c"
    assert blocker.read_text() == "not a folder" and sorted(tmp_path.iterdir()) == [
        tmp_path / "a",
        blocker,
    ]


def test_a_read_only_cache_generates_an_unshipped_variant_for_the_process(
    tmp_path, monkeypatch
) -> None:
    """A cache that refuses new files (as a read-only one does; root ignores chmod, so the
    refusal is simulated) still gives the variant, from a temporary folder, with one warning."""
    import tempfile
    import warnings

    from ancf_runtime.kernels import on_demand

    cache = tmp_path / "cache"
    cache.mkdir()
    monkeypatch.setenv("ANCF_CACHE_DIR", str(cache))
    real_mkdtemp, real_mkdir = tempfile.mkdtemp, Path.mkdir

    def inside(path) -> bool:
        return Path(path).resolve().is_relative_to(cache.resolve())

    def mkdtemp(suffix=None, prefix=None, dir=None):
        if dir is not None and inside(dir):
            raise PermissionError(13, "Permission denied", str(dir))
        return real_mkdtemp(suffix, prefix, dir)

    def mkdir(self, *args, **kwargs):
        if inside(self) and not self.is_dir():
            raise PermissionError(13, "Permission denied", str(self))
        return real_mkdir(self, *args, **kwargs)

    monkeypatch.setattr(tempfile, "mkdtemp", mkdtemp)
    monkeypatch.setattr(Path, "mkdir", mkdir)
    monkeypatch.setattr(artifacts, "_WARNED", set())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        folder = on_demand.generate_on_demand(
            "elastic_eng_linear_full", "engineering", "linear", "full"
        )
    assert [str(w.message) for w in caught] == [
        f"the kernel cache {cache} cannot be written (Permission denied); this process keeps "
        "the kernels it builds in a temporary folder (set ANCF_CACHE_DIR to a writable folder)"
    ]
    assert not folder.is_relative_to(cache) and artifacts.folder_problem(folder) == ""
    assert list(cache.iterdir()) == []


@needs_compiler
@pytest.mark.parametrize("cc", ["gcc -O2", "env gcc"])
def test_cc_with_arguments_compiles(tmp_path, cc) -> None:
    """CC="gcc -O2" and a wrapper such as CC="ccache gcc" (here env) were refused."""
    if shutil.which("gcc") is None:
        pytest.skip("no gcc")
    source = tmp_path / "answer.c"
    source.write_text("int answer(void) { return 42; }\n")
    code = (
        "import ctypes, sys; from pathlib import Path; from ancf_runtime.kernels import compiler;"
        "print(compiler.compiler_command()); "
        "print(ctypes.CDLL(str(compiler.compile_library(Path(sys.argv[1])))).answer())"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(source)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={
            **os.environ,
            "CC": cc,
            "ANCF_CACHE_DIR": str(tmp_path / "cache"),
            "PYTHONPATH": str(REPO),
        },
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    command, answer = done.stdout.splitlines()
    assert answer == "42" and command.endswith(f"{cc.split()[1]!r})")
