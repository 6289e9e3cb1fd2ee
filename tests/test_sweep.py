"""`ancf sweep`: the sweep file, the table, failing cases, resume, Ctrl-C and a Dask cluster.

Every case is the paper's pendulum cut to 50 steps (solver.end_time = 0.05), so the whole file
runs in well under a minute; the Dask test starts its own LocalCluster (2 worker processes).
"""

from __future__ import annotations

import contextlib
import csv
import importlib.util
import io
import json
import logging
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from ancf_runtime.app import cli, sweep
from ancf_runtime.app.progress import SweepProgress
from ancf_runtime.app.scene import apply_override, load_scene
from ancf_runtime.app.sweep.records import done_record

REPO = Path(__file__).resolve().parent.parent
BASE = REPO / "scenes" / "paper_pendulum.toml"
COLLECT = ["max_tip_deflection", "energy_error", "probe:tip:y:min", "steps", "wall_time"]
# Five cases: three moduli, one the scene refuses (E < 0), one that diverges (rk4, h = 1 ms).
SMALL = f"""
collect = {json.dumps(COLLECT)}

[set]
solver.end_time = 0.05

[[zip]]
beams.arm.youngs_modulus = [1e8, 1e9, 1e10, -1e9, 1e9]
solver.integrator = ["generalized-alpha", "generalized-alpha", "generalized-alpha", "generalized-alpha", "rk4"]
"""
COLUMNS = [
    "case",
    "case_hash",
    "beams.arm.youngs_modulus",
    "solver.integrator",
    "max_tip_deflection",
    "energy_error",
    "probe:tip:y:min",
    "steps",
    "status",
    "message",
    "wall_time",
]
NUMERIC = ["max_tip_deflection", "energy_error", "probe:tip:y:min", "steps"]


def write_sweep(folder: Path, body: str, name: str = "sweep.toml") -> Path:
    """A sweep file in `folder`: the shipped pendulum as its base (relative to it), then body."""
    path = folder / name
    path.write_text(f'base = "{os.path.relpath(BASE, folder)}"\n{body}')
    return path


def run(*args: str | Path) -> int:
    return cli.main(["sweep", *map(str, args)])


def read_table(folder: Path) -> tuple[list[str], list[dict[str, str]]]:
    reader = csv.reader(io.StringIO((folder / "sweep.csv").read_text()))
    header = next(reader)
    return header, [dict(zip(header, row, strict=True)) for row in reader]


def mtimes(folder: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in (folder / "records").glob("*.json")}


@pytest.fixture(scope="module")
def local(tmp_path_factory) -> tuple[Path, Path, int]:
    """SMALL, run once in a local pool of 2 processes: (sweep file, out, exit code)."""
    folder = tmp_path_factory.mktemp("sweep")
    path, out = write_sweep(folder, SMALL), folder / "out"
    return path, out, run(path, "--out", out, "--workers", "2", "--quiet")


# ---------------------------------------------------------------------------- the table
def test_local_sweep_writes_the_table(local) -> None:
    _, out, code = local
    assert code == cli.EXIT_FAILED  # two cases failed on purpose; the others ran
    header, rows = read_table(out)
    assert header == COLUMNS
    assert [r["case"] for r in rows] == ["0", "1", "2", "3", "4"]
    assert [r["status"] for r in rows] == ["ok", "ok", "ok", "failed", "failed"]
    ok = rows[:3]
    deflection = [float(r["max_tip_deflection"]) for r in ok]
    assert deflection[0] > deflection[1] > deflection[2] > 0  # a softer arm bends more
    assert all(float(r["energy_error"]) < 1e-3 for r in ok)
    assert all(-0.02 < float(r["probe:tip:y:min"]) < 0 for r in ok)  # the tip starts to fall
    assert all(r["steps"] == "50" and float(r["wall_time"]) > 0 for r in ok)
    assert all(r["message"] == "" for r in ok)


def test_failed_cases_are_rows_with_their_message(local) -> None:
    _, out, _ = local
    _, rows = read_table(out)
    refused, diverged = rows[3], rows[4]
    assert "youngs_modulus" in refused["message"] and "must be positive" in refused["message"]
    assert "rk4" in diverged["message"] and "too large" in diverged["message"]
    assert refused["max_tip_deflection"] == diverged["max_tip_deflection"] == ""
    assert refused["wall_time"] == ""  # refused before any worker ran it
    records = {
        r["case_hash"]: json.loads((out / "records" / f"{r['case_hash'][:16]}.json").read_text())
        for r in rows
    }
    assert records[refused["case_hash"]]["folder"] is None
    # the diverged run keeps its partial results, as `ancf run` does
    assert (out / records[diverged["case_hash"]]["folder"] / "summary.json").is_file()


def test_case_folders_hold_the_run_of_each_case(local) -> None:
    _, out, _ = local
    _, rows = read_table(out)
    for row in rows[:3]:
        folder = out / "cases" / row["case_hash"][:16]
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["scene"]["sha256"] == row["case_hash"]  # the case hash is the scene hash
        assert summary["status"] == "ok"
        assert (
            f"--set=beams.arm.youngs_modulus={float(row['beams.arm.youngs_modulus'])!r}"
            in summary["command"]
        )
        with np.load(folder / "result.npz") as arrays:
            u2 = np.abs(arrays["probe_tip_deflection"][:, 1]).max()
        assert u2 == pytest.approx(float(row["max_tip_deflection"]), rel=1e-15)
        assert not list(folder.glob("*.png"))  # no plots per case


@pytest.mark.skipif(importlib.util.find_spec("pyarrow") is None, reason="pyarrow is not installed")
def test_parquet_matches_the_csv(local) -> None:
    import pyarrow.parquet as pq

    _, out, _ = local
    table = pq.read_table(out / "sweep.parquet").to_pydict()
    header, rows = read_table(out)
    assert list(table) == header
    assert table["case_hash"] == [r["case_hash"] for r in rows]
    assert table["max_tip_deflection"][:3] == [float(r["max_tip_deflection"]) for r in rows[:3]]
    assert table["max_tip_deflection"][3:] == [None, None]
    assert table["steps"][:3] == [50, 50, 50]


# ---------------------------------------------------------------------------- Dask
def test_dask_cluster_gives_the_same_table(local, tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    path, local_out, _ = local
    out = tmp_path / "dask"
    with distributed.LocalCluster(
        n_workers=2,
        processes=True,
        threads_per_worker=1,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        code = run(
            path,
            "--out",
            out,
            "--scheduler",
            cluster.scheduler_address,
            "--summary-only",
            "--quiet",
        )
        with distributed.Client(cluster.scheduler_address) as client:
            warmed = client.run(sweep.warmed_keys)
    assert code == cli.EXIT_FAILED
    header, rows = read_table(out)
    _, expected = read_table(local_out)
    assert header == COLUMNS
    for row, want in zip(rows, expected, strict=True):
        assert {k: row[k] for k in ("case", "case_hash", "status", "message")} == {
            k: want[k] for k in ("case", "case_hash", "status", "message")
        }
        for key in NUMERIC:
            if want[key]:
                assert float(row[key]) == pytest.approx(float(want[key]), rel=1e-9, abs=1e-15)
            else:
                assert row[key] == ""
    assert not any((out / "cases").iterdir())  # --summary-only
    spec = sweep.load_sweep(path)
    ok = [c for c in sweep.expand(spec) if not c.error and c.overrides[-1].endswith('alpha"')]
    assert len(ok) == 3
    for case in ok:  # done for another --summary-only run; a run that wants folders reruns it
        assert done_record(out, case, spec.collectors, summary_only=True) is not None
        assert done_record(out, case, spec.collectors, summary_only=False) is None
    # Each worker loaded the kernels once (one kernel key: green-lagrange, exact, full; two
    # integrators), not once per case.
    assert len(warmed) == 2
    assert all(1 <= len(keys) <= 2 for keys in warmed.values())


def test_missing_dask_is_a_clear_message(local, tmp_path, monkeypatch, capsys) -> None:
    path, _, _ = local
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert (
        run(path, "--out", tmp_path / "o", "--scheduler", "tcp://127.0.0.1:1") == cli.EXIT_BAD_INPUT
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'ancf[dask]'" in err


# ---------------------------------------------------------------------------- resume
def test_rerun_skips_finished_cases_and_completes_missing_ones(local, tmp_path, capsys) -> None:
    _, done, _ = local
    out = tmp_path / "resumed"
    shutil.copytree(done, out)
    _, rows = read_table(out)
    lost = rows[1]["case_hash"][:16]
    # as if the sweep had stopped before case 1 finished
    (out / "records" / f"{lost}.json").unlink()
    before = mtimes(out)
    folders = {p.name: (p / "summary.json").stat().st_mtime_ns for p in (out / "cases").iterdir()}
    grown = write_sweep(tmp_path, SMALL + '[parameters]\n"beams[0].elements" = [4, 2]\n', "g.toml")
    assert run(grown, "--out", out, "--workers", "2") == cli.EXIT_FAILED
    report = capsys.readouterr().out
    assert "10 cases, 6 ok, 4 failed" in report and "(4 done before)" in report
    after = mtimes(out)
    assert {k: after[k] for k in before} == before  # the four finished cases were not touched
    assert f"{lost}.json" in after and len(after) == 10  # case 1 again, and 5 with 2 elements
    for name, mtime in folders.items():
        if name != lost:
            assert (out / "cases" / name / "summary.json").stat().st_mtime_ns == mtime
    header, rows = read_table(out)
    assert header[2] == "beams[0].elements"
    _, first = read_table(done)
    by_hash = {r["case_hash"]: r for r in rows}
    for want in first:  # beams[0].elements = 4 is the base value: the same scenes, same hashes
        assert by_hash[want["case_hash"]]["max_tip_deflection"] == want["max_tip_deflection"]
    assert run(grown, "--out", out, "--quiet") == cli.EXIT_FAILED
    assert mtimes(out) == after  # nothing left to run


def test_a_new_collector_is_read_from_the_result_folders(local, tmp_path) -> None:
    _, done, _ = local
    out = tmp_path / "more"
    shutil.copytree(done, out)
    summaries = {p: p.stat().st_mtime_ns for p in (out / "cases").glob("*/summary.json")}
    body = SMALL.replace('"wall_time"]', '"wall_time", "energy:kinetic:final"]')
    more = write_sweep(tmp_path, body, "more.toml")
    assert run(more, "--out", out, "--quiet") == cli.EXIT_FAILED
    assert {p: p.stat().st_mtime_ns for p in summaries} == summaries  # no case ran again
    _, rows = read_table(out)
    for row in rows[:3]:
        with np.load(out / "cases" / row["case_hash"][:16] / "result.npz") as arrays:
            assert float(row["energy:kinetic:final"]) == arrays["energy_kinetic"][-1]


INTERRUPTED_SWEEP = """
collect = ["max_tip_deflection"]
[set]
"beams[0].elements" = 32
[parameters]
beams.arm.youngs_modulus = { geomspace = [1e9, 1e11, 8] }
"""


def _sweep_with_two_cases_done(tmp_path, new_session: bool) -> tuple[subprocess.Popen, Path]:
    """An 8-case sweep on 2 workers, returned once two cases finished: both workers are up (a
    Ctrl-C while a spawned worker still imports kills it, the pool breaks, and its cases rerun
    alone: not what these tests are about)."""
    path, out = write_sweep(tmp_path, INTERRUPTED_SWEEP), tmp_path / "out"
    command = [sys.executable, "-m", "ancf_runtime.app.cli", "sweep", str(path), "--out", str(out)]
    process = subprocess.Popen(
        [*command, "--workers", "2"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=new_session,
    )
    deadline = time.monotonic() + 120
    while process.poll() is None and time.monotonic() < deadline:
        if len(list((out / "records").glob("*.json"))) >= 2:
            break
        time.sleep(0.05)
    return process, out


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the workers in /proc")
def test_a_ctrl_c_that_reaches_only_the_workers_still_interrupts_the_sweep(tmp_path) -> None:
    """A Ctrl-C sent to the worker processes alone (the sweep's own process ignores it or never
    gets it): the workers record nothing more, and the sweep says it was interrupted and marks
    the rest pending instead of ending quietly with pending cases."""
    process, _ = _sweep_with_two_cases_done(tmp_path, new_session=False)
    children = Path(f"/proc/{process.pid}/task/{process.pid}/children")
    workers = [int(pid) for pid in children.read_text().split()] if children.exists() else []
    for pid in workers:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGINT)
    printed, err = process.communicate(timeout=120)
    if not workers or "pending" not in printed:
        pytest.skip("the sweep finished before its workers were interrupted")
    assert process.returncode == cli.EXIT_FAILED, (printed, err)
    assert "sweep interrupted" in err and "Traceback" not in err, (printed, err)


@pytest.mark.skipif(not hasattr(os, "killpg"), reason="needs process groups")
def test_ctrl_c_keeps_every_finished_case(tmp_path) -> None:
    """Ctrl-C in a terminal reaches the sweep and its workers: finished cases stay, the
    running ones are not recorded as failed, the table marks the rest pending."""
    process, out = _sweep_with_two_cases_done(tmp_path, new_session=True)
    with contextlib.suppress(ProcessLookupError):  # (the sweep ended already: the asserts say)
        os.killpg(process.pid, signal.SIGINT)  # Ctrl-C in a terminal: the whole process group
    printed, err = process.communicate(timeout=120)
    assert process.returncode == cli.EXIT_FAILED, (printed, err)
    assert "sweep interrupted" in err and "Traceback" not in err, (printed, err)
    _, rows = read_table(out)
    records = [json.loads(p.read_text()) for p in (out / "records").glob("*.json")]
    assert records and all(r["status"] == "ok" for r in records)  # none interrupted -> failed
    assert sorted(r["case_hash"] for r in records) == sorted(
        row["case_hash"] for row in rows if row["status"] == "ok"
    )
    assert {row["status"] for row in rows} == {"ok", "pending"}


# ---------------------------------------------------------------------------- the sweep file
def test_grids_zips_and_random_samples_expand_reproducibly(tmp_path) -> None:
    body = """
[parameters]
beams.arm.youngs_modulus = { geomspace = [1e8, 1e10, 3] }
"solver.time_step" = [1e-3, 5e-4]
[[zip]]
beams.arm.elements = [2, 4]
solver.integrator = ["generalized-alpha", "energy-conserving"]
[random]
samples = 4
seed = 7
beams.arm.density = { uniform = [2000.0, 3000.0] }
beams.arm.area = { log_uniform = [1e-3, 1e-2] }
solver.spectral_radius = { choice = [0.5, 0.9] }
"""
    spec = sweep.load_sweep(write_sweep(tmp_path, body))
    cases = sweep.expand(spec)
    assert len(cases) == 3 * 2 * 2 * 4
    assert spec.parameters == (
        "beams.arm.youngs_modulus",
        "solver.time_step",
        "beams.arm.elements",
        "solver.integrator",
        "beams.arm.density",
        "beams.arm.area",
        "solver.spectral_radius",
    )
    values = np.array([[v for _, v in c.parameters] for c in cases], dtype=object)
    assert sorted(set(values[:, 0])) == pytest.approx([1e8, 1e9, 1e10])
    assert [tuple(r) for r in values[:4, 2:4]] == [
        (2, "generalized-alpha")
    ] * 4  # the first axis varies slowest
    assert set(map(tuple, values[:, 2:4])) == {(2, "generalized-alpha"), (4, "energy-conserving")}
    assert all(2000 <= d <= 3000 for d in values[:, 4]) and all(
        1e-3 <= a <= 1e-2 for a in values[:, 5]
    )
    assert set(values[:, 6]) <= {0.5, 0.9}
    assert len({c.digest for c in cases}) == len(cases) and not any(c.error for c in cases)
    again = sweep.expand(sweep.load_sweep(tmp_path / "sweep.toml"))
    assert [c.digest for c in again] == [c.digest for c in cases]  # the seed fixes the samples
    scene = load_scene(BASE, list(cases[5].overrides))  # each case is `ancf run BASE --set ...`
    assert scene.sha256 == cases[5].digest == sweep.data_hash(scene.data)
    assert scene.model.beams[0].youngs_modulus == values[5, 0]


def test_the_shipped_and_documented_sweeps_are_valid(tmp_path) -> None:
    shipped = sweep.load_sweep(REPO / "scenes" / "sweeps" / "paper_pendulum_E.toml")
    assert shipped.base == BASE  # "../paper_pendulum.toml", relative to the sweep file
    assert len(sweep.expand(shipped)) == 39
    text = (REPO / "docs" / "sweep-format.md").read_text()
    example = text.split("## Example\n\n```toml\n")[1].split("```")[0]
    documented = example.replace('base = "paper_pendulum.toml"', f'base = "{BASE}"')
    cases = sweep.expand(sweep.load_sweep(write_sweep(tmp_path, documented.split("\n", 1)[1])))
    assert len(cases) == 80 and not any(c.error for c in cases)


@pytest.mark.parametrize(
    "value",
    [
        1e-7,
        68.95e9,
        -0.0,
        3,
        True,
        "rk4",
        'a "quoted" \\ str\x7f',
        [0.0, -9.81],
        {"a": 1, "b": [1, 2]},
        math.inf,
    ],
)
def test_toml_value_round_trips_through_set(value) -> None:
    data: dict = {}
    apply_override(data, f"x={sweep.toml_value(value)}", "t")
    assert data["x"] == value and type(data["x"]) is type(value)
    assert tomllib.loads(f"x = {sweep.toml_value(value)}")["x"] == value


BAD = [
    ("colect = []", "colect", "did you mean 'collect'"),
    (
        "[parameters]\nbeams.arm.youngs_modulous = [1e9]",
        "parameters.beams.arm.youngs_modulous",
        "did you mean 'youngs_modulus'",
    ),
    (
        "[parameters]\nbeams.pole.area = [1e-3]",
        "parameters.beams.pole.area",
        "no entry named 'pole'",
    ),
    ("[parameters]\nsolver.time_step = []", "parameters.solver.time_step", "empty list"),
    (
        "[parameters]\nsolver.time_step = 1e-3",
        "parameters.solver.time_step",
        "expected a list of values",
    ),
    (
        "[parameters]\nsolver.time_step = { logspace = [1, 2, 3] }",
        "parameters.solver.time_step.logspace",
        "did you mean 'linspace'? allowed: linspace, geomspace",
    ),
    ("[[zip]]\nsolver.time_step = [1e-3, 2e-3]\nbeams.arm.elements = [2]", "zip[0]", "same length"),
    (
        "[random]\nsamples = 3\nsolver.time_step = { uniform = [1e-4, 1e-3] }",
        "random.seed",
        "missing",
    ),
    (
        "[random]\nsamples = 3\nseed = 1\nsolver.time_step = { log_uniform = [0, 1e-3] }",
        "random.solver.time_step.log_uniform",
        "0 < low < high",
    ),
    (
        "[random]\nsamples = 3\nseed = 1\nsolver.time_step = { unifrom = [0, 1e-3] }",
        "random.solver.time_step.unifrom",
        "did you mean 'uniform'?",
    ),
    ('collect = ["max_tip_deflexion"]', "collect[0]", "did you mean 'max_tip_deflection'"),
    ('collect = ["probe:tip:z:max"]', "collect[0]", "components x, y"),
    ('collect = ["probe:tipp:y:max"]', "collect[0]", "did you mean 'tip'"),
    ('collect = ["probe:tip:y:median"]', "collect[0]", "allowed: max, min, absmax, mean, final"),
    ('collect = ["first_frequency"]', "collect[0]", 'needs analysis = "modes"'),
    ('collect = ["steps", "steps"]', "collect[1]", "listed twice"),
    ("[set]\nsolver.end_time = -1.0", "set", "solver.end_time: must be >= 0"),
    (
        "[set]\nsolver.time_step = 1e-3\n[parameters]\nsolver.time_step = [1e-3]",
        "parameters.solver.time_step",
        "already set by set.solver.time_step",
    ),
    (
        "[parameters]\nsolver.time_step = { geomspace = [1e-6, 1e-3, 1000000] }",
        "parameters.solver.time_step.geomspace",
        "n = 1e+06 values; a sweep has at most 100000 cases",
    ),
    (
        "[parameters]\nsolver.time_step = { geomspace = [1e-6, 1e-3, 1000] }\n"
        "solver.end_time = { linspace = [1, 2, 1000] }",
        "parameters",
        "the limit is 100000",
    ),
    ("[parameters\nx = 1", "", "TOML syntax error"),
]


@pytest.mark.parametrize(("body", "key", "expected"), BAD, ids=[b[1] or "syntax" for b in BAD])
def test_bad_sweep_files_exit_2_with_one_line(
    tmp_path, capsys, body: str, key: str, expected: str
) -> None:
    path = write_sweep(tmp_path, body + "\n", "bad.toml")
    assert run(path, "--out", tmp_path / "out") == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"ancf: error: {path}"), err
    assert f": {key}: " in err if key else True
    assert expected in err, err
    assert not (tmp_path / "out").exists()  # nothing ran


@pytest.mark.parametrize(
    ("text", "args", "expected"),
    [
        ("", (), "base: expected the base scene's path"),
        ('base = "missing.toml"', (), "no such scene file"),
        ('base = "{base}"', ("--workers", "0"), "--workers: must be a whole number >= 1"),
        (
            'base = "{base}"',
            ("--workers", "2", "--scheduler", "tcp://x:1"),
            "--workers: is for the local pool",
        ),
    ],
)
def test_bad_base_and_arguments_exit_2(
    tmp_path, capsys, text: str, args: tuple, expected: str
) -> None:
    path = tmp_path / "s.toml"
    path.write_text(text.format(base=os.path.relpath(BASE, tmp_path)))
    assert run(path, "--out", tmp_path / "out", *args) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err, err


def test_progress_bar_only_on_a_terminal() -> None:
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    screen, log = Terminal(), io.StringIO()
    for stream in (screen, log):
        bar = SweepProgress(stream, total=5)
        bar.update(1, 0)  # one case done before: no rate yet
        bar.update(3, 1)
        bar.close()
    assert "1/5 cases  ETA ?" in screen.getvalue() and "3/5 cases, 1 failed" in screen.getvalue()
    assert log.getvalue() == ""


# ---------------------------------------------------------------------------- lost workers, lost writes
def _die(task):  # runs in a spawned worker: a crash that takes the process with it
    os._exit(3)


def test_a_case_that_kills_its_worker_is_failed_with_why() -> None:
    from ancf_runtime.app.sweep import runner

    spec = sweep.load_sweep(BASE.parent / "sweeps" / "paper_pendulum_E.toml")
    case = sweep.expand(spec)[0]
    task = sweep.CaseTask(case.digest, case.data, str(spec.base), (), spec.collectors, False)
    outcome = runner._alone(task, _die).result()
    assert outcome.record["status"] == "failed"
    assert "the worker process died while running this case" in outcome.record["message"]


def test_a_worker_killed_mid_sweep_loses_no_case(tmp_path, monkeypatch) -> None:
    """A worker dies under the pool (SIGKILL, as the out-of-memory killer does): the broken
    pool's unfinished cases run again one by one and all complete; none is marked failed.

    The worker is killed as soon as the cases are submitted, while it starts or computes its
    first case. Killed while it writes a result to the pool's pipe, it would leave a partial
    message that CPython's ProcessPoolExecutor waits on forever (the test hung that way under
    load when it killed a worker after the first finished case)."""
    from ancf_runtime.app.sweep import runner

    original = runner._LocalPool.finished

    def finished(self):
        os.kill(next(iter(self.pool._processes)), signal.SIGKILL)
        yield from original(self)

    monkeypatch.setattr(runner._LocalPool, "finished", finished)
    body = """
collect = ["steps"]
[set]
solver.end_time = 0.05
output.plots = false
[parameters]
beams.arm.youngs_modulus = [1e9, 2e9, 3e9, 4e9, 5e9, 6e9]
"""
    report = sweep.run_sweep(
        write_sweep(tmp_path, body), tmp_path / "out", workers=2, progress=False
    )
    assert report.cases == report.ok == 6 and report.failed == report.pending == 0


def test_a_case_whose_results_cannot_be_written_is_recorded_failed(tmp_path, monkeypatch) -> None:
    """A full disk or a name too long while a case's folder is written: the case gets a failed
    record saying so (a rerun does not retry it forever), the others are saved."""
    from ancf_runtime.app.sweep import runner

    original = runner.save_case
    calls = []

    def flaky(out, case, outcome):
        calls.append(case.index)
        if case.index == 1 and outcome.files:
            raise OSError(28, "No space left on device")
        return original(out, case, outcome)

    monkeypatch.setattr(runner, "save_case", flaky)
    body = """
collect = ["steps"]
[set]
solver.end_time = 0.05
output.plots = false
[parameters]
beams.arm.youngs_modulus = [1e9, 2e9, 3e9]
"""
    out = tmp_path / "out"
    report = sweep.run_sweep(write_sweep(tmp_path, body), out, workers=1, progress=False)
    assert report.ok == 2 and report.failed == 1
    assert any("No space left on device" in message for _, message in report.failures)
    rerun = sweep.run_sweep(write_sweep(tmp_path, body), out, workers=1, progress=False)
    assert rerun.skipped == 3  # the failed record counts as finished: no retry forever
