"""--out loses nothing: ancf removes only what an earlier run listed as its own, never
overwrites a file it did not write, touches nothing before the model is checked, writes
through new temporary files (never through a link), and always ends with a summary.json that
says what happened, or with one line if even that cannot be written."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, run_ancf

from ancf_runtime.app.pipeline import run_scene
from ancf_runtime.app.scene import SceneError

SCENE = "scenes/paper_pendulum.toml"
SHORT = ("--no-plots", "--quiet", "--set", "solver.end_time=0.01")


def snapshot(folder: Path) -> dict[str, tuple[bytes, int]]:
    """Every file under folder: its content and modification time (ns)."""
    return {
        str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def run(out: Path | str, *extra: str, scene: str = SCENE, cwd: Path = REPO):
    return run_ancf("run", str(Path(REPO) / scene), "--out", str(out), *SHORT, *extra, cwd=cwd)


@pytest.fixture
def earlier(tmp_path: Path) -> Path:
    """A folder holding an earlier run's results, its ParaView series and the user's notes."""
    out = tmp_path / "out"
    done = run(out, "--vtk")
    assert done.returncode == 0, done.stderr
    (out / "notes.txt").write_text("my notes")
    return out


def test_a_model_error_leaves_the_folder_untouched(earlier, tmp_path) -> None:
    """Exit 2 found while building the model (a redundant joint) used to empty the folder."""
    text = (REPO / SCENE).read_text()
    joint = '[[joints]]\nname = "A"'
    assert joint in text
    redundant = tmp_path / "redundant.toml"
    redundant.write_text(
        text.replace(joint, '[[joints]]\ntype = "pin"\nat = "arm.start"\n\n' + joint)
    )
    before = snapshot(earlier)
    done = run_ancf("run", str(redundant), "--out", str(earlier), *SHORT)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "joints[" in done.stderr and "redundant" in done.stderr
    assert snapshot(earlier) == before


@pytest.mark.parametrize("name", ["energy.csv", "probe_tip.csv", "summary.json", "result.npz"])
def test_a_users_file_with_an_ancf_name_is_never_overwritten(tmp_path, name) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / name).write_text("the user's own data")
    before = snapshot(out)
    done = run(out)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert f"--out: {name} is there and no earlier ancf run's summary.json lists it" in done.stderr
    assert snapshot(out) == before


def test_only_files_an_earlier_run_listed_are_removed(earlier) -> None:
    """The earlier series goes (listed); the user's files stay, also probe_measurements.csv,
    whose name has ancf's form but is not written by this run."""
    (earlier / "probe_measurements.csv").write_text("t,x\n0,1\n")
    (earlier / "vtk" / "mine.txt").write_text("mine")
    listed = json.loads((earlier / "summary.json").read_text())["files"]
    assert "vtk/result.pvd" in listed
    done = run(earlier)
    assert done.returncode == 0, done.stderr
    assert not (earlier / "vtk" / "result.pvd").exists()
    assert (earlier / "notes.txt").read_text() == "my notes"
    assert (earlier / "probe_measurements.csv").read_text() == "t,x\n0,1\n"
    assert (earlier / "vtk" / "mine.txt").read_text() == "mine"


def test_a_forged_summary_cannot_make_ancf_delete_other_files(tmp_path) -> None:
    """summary.json's list is trusted only for names ancf writes, inside the folder."""
    out = tmp_path / "out"
    out.mkdir()
    outside = tmp_path / "precious.txt"
    outside.write_text("keep")
    (out / "notes.txt").write_text("keep")
    (out / "summary.json").write_text(
        json.dumps(
            {
                "versions": {"ancf_runtime": "0"},
                "files": ["notes.txt", "../precious.txt", str(outside), "summary.json"],
            }
        )
    )
    done = run(out)
    assert done.returncode == 0, done.stderr
    assert outside.read_text() == "keep" and (out / "notes.txt").read_text() == "keep"


def test_an_empty_out_is_refused(tmp_path) -> None:
    """`--out ""` used to write into the current folder."""
    for command in (("run", str(REPO / SCENE), "--out", ""), ("sweep", "x.toml", "--out", " ")):
        done = run_ancf(*command, cwd=tmp_path)
        assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
        assert "--out: must name a folder, got an empty string" in done.stderr
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(SceneError, match="out: must name a folder"):
        run_scene(REPO / SCENE, out="")


@pytest.mark.parametrize("name", ["sweep.csv", "cases"])
def test_a_sweep_never_overwrites_what_no_sweep_wrote(tmp_path, name) -> None:
    """A sweep rewrites sweep.csv and replaces case folders: only in a folder it marked."""
    sweep = tmp_path / "s.toml"
    sweep.write_text(
        f'base = "{REPO / SCENE}"\n[set]\nsolver.end_time = 0.002\n'
        '[parameters]\n"beams.arm.elements" = [2]\n'
    )
    out = tmp_path / "out"
    out.mkdir()
    if name == "cases":
        (out / "cases").mkdir()
        (out / "cases" / "mine.txt").write_text("the user's own data")
    else:
        (out / name).write_text("the user's own data")
    before = snapshot(out)
    done = run_ancf("sweep", str(sweep), "--out", str(out), "--quiet")
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert f"--out: holds {name} that no ancf sweep wrote" in done.stderr
    assert snapshot(out) == before
    fresh = tmp_path / "fresh"
    for _ in range(2):  # a sweep's own folder is its own the second time too
        done = run_ancf("sweep", str(sweep), "--out", str(fresh), "--quiet")
        assert done.returncode == 0, done.stderr
    assert (fresh / "ancf-sweep.json").is_file() and (fresh / "sweep.csv").is_file()


def test_links_at_temporary_and_result_names_are_not_followed(tmp_path) -> None:
    """The temporary names were predictable (.energy.csv.partial) and opened through links."""
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("untouched")
    for name in (".energy.csv.partial", ".summary.json.partial", ".result.npz.partial"):
        (out / name).symlink_to(victim)
    done = run(out)
    assert done.returncode == 0, done.stderr
    assert victim.read_text() == "untouched"
    (out / "energy.csv").unlink()
    (out / "energy.csv").symlink_to(victim)  # not ancf's: a link the user made
    done = run(out)
    assert done.returncode == 2 and "energy.csv is there" in done.stderr
    assert victim.read_text() == "untouched" and (out / "energy.csv").is_symlink()


def _limited_run(out: Path, max_bytes: int) -> subprocess.CompletedProcess:
    """ancf run with files limited to max_bytes (RLIMIT_FSIZE): a write past it fails with
    EFBIG, as on a full disk."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (max_bytes, max_bytes))

    command = ["run", str(REPO / SCENE), "--out", str(out), *SHORT[:-1], "solver.end_time=0.5"]
    return subprocess.run(
        [sys.executable, "-m", "ancf_runtime.app.cli", *command],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        preexec_fn=limit,
    )


def test_a_full_disk_ends_with_a_summary_that_says_so(tmp_path) -> None:
    out = tmp_path / "out"
    done = _limited_run(out, 60_000)  # result.npz (about 400 kB) fails, summary.json fits
    assert done.returncode == 3 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "writing result.npz" in done.stderr and "summary.json says so" in done.stderr
    info = json.loads((out / "summary.json").read_text())
    assert info["status"] == "failed" and "File too large" in info["message"]
    assert info["files"] == ["summary.json"] and sorted(os.listdir(out)) == ["summary.json"]


def test_when_even_the_summary_cannot_be_written_one_line_says_so(tmp_path) -> None:
    out = tmp_path / "out"
    done = _limited_run(out, 2_000)
    assert done.returncode == 3 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "cannot write the results" in done.stderr and "summary.json not written" in done.stderr
    assert "Traceback" not in done.stderr and os.listdir(out) == []  # no temporary file left


def test_an_out_name_too_long_for_the_file_system_is_one_line(tmp_path) -> None:
    done = run(tmp_path / ("x" * 300))
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "--out: cannot write results here: File name too long" in done.stderr
