"""No run grows without bound: what a run stores is estimated before it starts, stated, and
limited (solver.max_stored_mb), in the API as in scenes; limits are checked before anything
big is built. Memory is measured as the peak resident size of a subprocess, never as time."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from ancf_runtime import DynamicOptions
from ancf_runtime.app.scene import load_scene
from ancf_runtime.app.sweep import SweepError, load_sweep
from ancf_runtime.core.errors import OptionError
from ancf_runtime.solvers.dynamics import run_dynamic
from ancf_runtime.solvers.dynamics.budget import stored_samples, system_budget

SCENE = REPO / "scenes" / "paper_pendulum.toml"
MB = 1e6

# Runs the command line in this process and prints its exit code and peak resident size (bytes).
PEAK = """
import resource, sys
from ancf_runtime.app.cli import main
code = main(sys.argv[1:])
print(code, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def peak_run(*args: str) -> tuple[int, float, str]:
    """(exit code, peak resident bytes, stderr) of `ancf ARGS` in a fresh process."""
    done = subprocess.run(
        [sys.executable, "-c", PEAK, *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=600,
    )
    code, peak = done.stdout.split()[-2:]
    return int(code), float(peak), done.stderr


@pytest.fixture(scope="module")
def baseline(tmp_path_factory) -> float:
    """Peak resident bytes of a 10-step run: the runtime itself."""
    out = tmp_path_factory.mktemp("baseline")
    code, peak, err = peak_run(
        "run", str(SCENE), "--out", str(out), "--no-plots", "--set", "solver.end_time=0.01"
    )
    assert code == 0, err
    return peak


def test_a_long_run_stays_within_its_stated_estimate(baseline, tmp_path) -> None:
    """30,000 stored samples (the estimate: about 43 MB): the run's peak memory above the
    runtime stays within 4 x the estimate, and the estimate is stated before the run starts."""
    args = ("--set", "solver.end_time=30")
    scene = load_scene(SCENE, ["solver.end_time=30"])
    code, peak, err = peak_run("run", str(SCENE), "--out", str(tmp_path), "--no-plots", *args)
    assert code == 0, err
    (stated,) = [line for line in err.splitlines() if line.startswith("ancf: storing")]
    assert stated.startswith("ancf: storing 30002 samples, about 4")
    assert stored_samples(scene.dynamic) == 30002
    estimate = float(stated.split("about ")[1].split(" MB")[0]) * MB
    assert peak - baseline < 4 * estimate, (peak, baseline, estimate)
    stored = np.load(tmp_path / "result.npz")
    assert len(stored["t"]) == 30001  # the initial state, 30,000 grid points (the end is one)
    assert (tmp_path / "result.npz").stat().st_size < estimate


def test_a_run_too_big_to_store_is_refused_before_it_grows(baseline, tmp_path) -> None:
    """time_step = 1e-7 without error control: 2e7 samples, about 29 GB, refused at once."""
    args = ("--set", "solver.time_step=1e-7", "--set", "solver.adaptive=false")
    for command in (("check", str(SCENE)), ("run", str(SCENE), "--out", str(tmp_path))):
        code, peak, err = peak_run(*command, *args)
        assert code == 2 and len(err.splitlines()) == 1, err
        assert "output.every: the run would store 2e+07 samples" in err
        assert "solver.max_stored_mb = 2000 MB" in err
        assert peak < baseline + 50 * MB
    assert list(tmp_path.iterdir()) == []  # refused before --out was touched


def test_a_time_step_that_cannot_reach_the_end_is_refused(tmp_path) -> None:
    """time_step = 1e-12 (2e12 steps) passed `check` and grew by 250 MB/s in `run`."""
    code, _, err = peak_run("check", str(SCENE), "--set", "solver.time_step=1e-12")
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "solver.time_step: time_step = 1e-12 s with end_time = 2 s needs at least 2e+12" in err
    with pytest.raises(OptionError, match="needs at least 2e\\+12 steps, more than max_steps"):
        DynamicOptions(time_step=1e-12, end_time=2.0)


def test_the_api_refuses_what_scenes_refuse(paper_pendulum) -> None:
    """run_dynamic checks the same budget, in argument words, before anything runs."""
    system, _ = paper_pendulum
    options = DynamicOptions(time_step=1e-6, end_time=100.0, adaptive=False, max_steps=10**9)
    with pytest.raises(OptionError, match=r"more than max_stored_mb = 2000 MB.*larger every") as e:
        run_dynamic(system, options)
    assert e.value.field == "every" and "solver." not in str(e.value)
    budget = system_budget(system, DynamicOptions(every=1000, **_kw(options)))
    assert budget.samples == stored_samples(DynamicOptions(every=1000, **_kw(options)))
    assert budget.bytes < 2000 * MB  # every = 1000 fits


def _kw(options: DynamicOptions) -> dict:
    return {k: getattr(options, k) for k in ("time_step", "end_time", "adaptive", "max_steps")}


def test_the_estimate_covers_what_result_npz_holds(tmp_path) -> None:
    """The estimate is of the samples in memory: at least the stored arrays, within 2x."""
    from ancf_runtime.app.pipeline import run_scene

    result = run_scene(SCENE, ["solver.end_time=0.2"], out=tmp_path, backend="numpy")
    scene = load_scene(SCENE, ["solver.end_time=0.2"])
    budget = system_budget(result.system, scene.dynamic, scene.probes)
    arrays = sum(a.nbytes for a in np.load(tmp_path / "result.npz").values())
    assert arrays < budget.bytes < 2 * arrays
    info = json.loads((tmp_path / "summary.json").read_text())
    assert info["samples"] == budget.samples - 1  # the last grid point is the end


def test_a_sweep_range_is_checked_before_its_values_are_built(tmp_path: Path) -> None:
    """geomspace with 1e9 values ran out of memory after 100 s before the case limit."""
    for leaf, key in (
        ("{ geomspace = [1e-3, 2e-3, 1000000000] }", "parameters.solver.time_step.geomspace"),
        ("{ linspace = [1e-3, 2e-3, 1e12] }", "parameters.solver.time_step.linspace"),
    ):
        sweep = tmp_path / "sweep.toml"
        sweep.write_text(f'base = "{SCENE}"\n[parameters]\nsolver.time_step = {leaf}\n')
        with pytest.raises(
            SweepError, match=f"{key}: n = 1e\\+(09|12) values; a sweep has at most"
        ):
            load_sweep(sweep)
    sweep.write_text(
        f'base = "{SCENE}"\n[random]\nsamples = 1000000000\nseed = 1\n'
        "solver.time_step = { uniform = [1e-4, 1e-3] }\n"
    )
    with pytest.raises(SweepError, match=r"random\.samples: 1000000000 samples"):
        load_sweep(sweep)
