"""The `ancf` command on the shipped scenes, run in subprocesses: exit codes, files, contents.

Long scenes run with a short end_time through --set; the paper's example 1 runs in full for its
energy check. Plot tests skip without matplotlib.
"""

from __future__ import annotations

import csv
import importlib.util
import io
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import scene_system

from ancf_runtime import __version__, kernels
from ancf_runtime.app import cli
from ancf_runtime.app.progress import Progress
from ancf_runtime.solvers.stability import CENTRAL_DIFFERENCE_STABILITY, reference_limit
from benchmarks.cases import PAPER, PAPER_LENGTH

REPO = Path(__file__).resolve().parent.parent
SCENES = sorted((REPO / "scenes").glob("*.toml"))
ENERGY_HEADER = [
    "t [s]",
    "kinetic [J]",
    "axial [J]",
    "bending [J]",
    "gravity [J]",
    "external [J]",
    "dissipated [J]",
    "total [J]",
]
SHORT = {  # --set overrides that keep every shipped scene's test run short
    "paper_pendulum": ["solver.end_time=0.2"],
    "paper_pendulum_soft": ["solver.end_time=0.2"],
    "paper_double_pendulum": ["solver.end_time=0.2"],
    "berzeri_pendulum": ["solver.end_time=0.2"],
    "spin_up_beam": ["solver.end_time=1.0"],
}
needs_matplotlib = pytest.mark.skipif(
    importlib.util.find_spec("matplotlib") is None, reason="matplotlib is not installed"
)


def ancf(*args: str, env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run `python -m ancf_runtime.app.cli ARGS` from the checkout, capturing its output."""
    return subprocess.run(
        [sys.executable, "-m", "ancf_runtime.app.cli", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


def run_scene(name: str, out: Path, *extra: str, short: bool = True) -> subprocess.CompletedProcess:
    overrides = [a for s in (SHORT.get(name, []) if short else []) for a in ("--set", s)]
    return ancf("run", f"scenes/{name}.toml", "--out", str(out), *overrides, *extra)


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(io.StringIO(path.read_text())))
    return rows[0], np.array(rows[1:], dtype=float)


def summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


# ---------------------------------------------------------------------------- example 1
@pytest.fixture(scope="module")
def pendulum(tmp_path_factory) -> tuple[subprocess.CompletedProcess, Path]:
    """The paper's example 1, run in full (2 s, 2000 steps of generalized-alpha)."""
    out = tmp_path_factory.mktemp("paper_pendulum")
    return run_scene("paper_pendulum", out, "--no-plots", short=False), out


def test_pendulum_exits_ok_and_writes_its_files(pendulum) -> None:
    done, out = pendulum
    assert done.returncode == 0, done.stderr
    # not a terminal, and shorter than a log line's interval: nothing but the first run's note
    assert all(line.startswith("ancf: compiling kernels") for line in done.stderr.splitlines())
    assert "ok" in done.stdout
    names = {p.name for p in out.iterdir()}
    expected = {"result.npz", "energy.csv", "summary.json"}
    expected |= {f"probe_{n}.csv" for n in ("tip", "tip_deflection", "tip_velocity", "root_moment")}
    assert expected <= names
    assert not any(n.endswith(".png") for n in names)
    assert not any(n.startswith(".") for n in names)  # no temporary files left


def test_pendulum_energy_is_conserved(pendulum) -> None:
    """Guo & Zhao example 1: the total energy stays at zero to 1e-3 of the kinetic energy."""
    _, out = pendulum
    data = np.load(out / "result.npz")
    assert data["t"][-1] == pytest.approx(2.0)
    ratio = np.max(np.abs(data["energy_total"])) / np.max(data["energy_kinetic"])
    assert ratio < 1e-3
    assert np.max(data["energy_kinetic"]) > 50.0  # the pendulum really swings (~110 J)


def test_pendulum_npz_content(pendulum) -> None:
    _, out = pendulum
    data = np.load(out / "result.npz")
    n = len(data["t"])
    assert n == 2001
    assert data["q"].shape == data["qd"].shape == (n, 20)
    for name in ("kinetic", "axial", "bending", "gravity", "external", "dissipated", "total"):
        assert data[f"energy_{name}"].shape == (n,)
    assert data["probe_tip"].shape == (n, 2)
    assert data["probe_tip_deflection"].shape == (n, 2)
    assert data["probe_root_moment"].shape == (n, 1)
    tip = data["probe_tip"]
    assert tip[0] == pytest.approx([1.8, 0.0])
    assert np.all(np.hypot(tip[:, 0], tip[:, 1]) < 1.8 * 1.001)  # hangs from the pin
    assert tip[:, 1].min() < -1.7  # swings through the bottom (Fig. 3)
    assert 0.05 < np.abs(data["probe_tip_deflection"][:, 1]).max() < 0.5  # Fig. 4


def test_pendulum_csv_files(pendulum) -> None:
    _, out = pendulum
    header, energy = read_csv(out / "energy.csv")
    assert header == ENERGY_HEADER
    data = np.load(out / "result.npz")
    assert energy.shape == (len(data["t"]), 8)
    np.testing.assert_allclose(energy[:, 7], data["energy_total"], rtol=1e-9, atol=1e-12)
    for name, columns in {
        "tip": ["x [m]", "y [m]"],
        "tip_deflection": ["u1 [m]", "u2 [m]"],
        "tip_velocity": ["vx [m/s]", "vy [m/s]"],
        "root_moment": ["M [N m]"],
    }.items():
        header, values = read_csv(out / f"probe_{name}.csv")
        assert header == ["t [s]", *columns]
        np.testing.assert_allclose(values[:, 1:], data[f"probe_{name}"], rtol=1e-9, atol=1e-12)


def test_pendulum_summary(pendulum) -> None:
    _, out = pendulum
    info = summary(out)
    assert info["status"] == "ok" and info["message"] == ""
    assert info["title"].startswith("Flexible pendulum")
    assert len(info["scene"]["sha256"]) == 64 and info["scene"]["path"].endswith(
        "paper_pendulum.toml"
    )
    assert info["versions"]["ancf_runtime"] == __version__
    assert (
        info["versions"]["kernels"]["generator_version"] == kernels.manifest()["generator_version"]
    )
    assert info["versions"]["kernels"]["abi"] == kernels.manifest()["abi_version"]
    assert info["model"]["formulation"] == {
        "axial": "green-lagrange",
        "bending": "exact",
        "quadrature": "full",
    }
    assert info["integrator"] == "generalized-alpha"
    assert info["backend"] in ("c", "numpy")
    assert info["dofs"] == 20 and 0 < info["independent_dofs"] < 20
    assert info["statistics"]["steps"] == 2000
    assert info["statistics"]["newton_iterations"] >= 2000
    assert info["wall_time"]["total"] > 0
    assert set(info["files"]) == {p.name for p in out.iterdir()}


# ---------------------------------------------------------------------------- every scene
@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_check_every_shipped_scene(path: Path, capsys) -> None:
    assert cli.main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    for phrase in (
        "degrees of freedom:",
        "independent",
        "kernel variant: elastic_",
        "linear solver:",
        "step limit",
        "scene ok",
    ):
        assert phrase in out, out


def test_check_in_a_subprocess() -> None:
    done = ancf("check", "scenes/paper_double_pendulum.toml", "--set", "beams.arm2.elements=8")
    assert done.returncode == 0, done.stderr
    assert "degrees of freedom: 56 full" in done.stdout
    assert "revolute" in done.stdout
    assert "2/omega_max" in done.stdout


def test_check_step_limit_matches_the_axial_wave() -> None:
    """The highest frequency of a bar element is of the order of its axial wave: h ~ l_e / c."""
    _, system = scene_system("paper_pendulum")
    limit = reference_limit(system)
    wave = PAPER_LENGTH / 4 / math.sqrt(PAPER.youngs_modulus / PAPER.density)  # l_e / c
    h_limit = limit.step_limit(CENTRAL_DIFFERENCE_STABILITY)
    assert 0.05 * wave < h_limit < wave
    # the element bound is safe
    assert limit.safe_step_limit(CENTRAL_DIFFERENCE_STABILITY) <= h_limit * (1 + 1e-9)


@pytest.mark.parametrize(
    "name", ["paper_pendulum_soft", "paper_double_pendulum", "berzeri_pendulum", "spin_up_beam"]
)
def test_run_dynamic_scenes(name: str, tmp_path: Path) -> None:
    done = run_scene(name, tmp_path, "--no-plots", "--quiet")
    assert done.returncode == 0, done.stderr
    assert done.stdout == "" and done.stderr == ""  # --quiet
    info = summary(tmp_path)
    assert info["status"] == "ok"
    data = np.load(tmp_path / "result.npz")
    assert data["t"][-1] == pytest.approx(float(SHORT[name][0].split("=")[1]))
    assert all(np.all(np.isfinite(data[k])) for k in data.files)
    # B keeps to the pin's circle up to arm1's bending (chord shortening), Fig. 6
    if name == "paper_double_pendulum":
        assert np.hypot(*data["probe_B"].T) == pytest.approx(1.8, rel=1e-2)
        assert np.all(np.hypot(*data["probe_tip"].T) < 3.6 * 1.001)
    # the clamp turns the beam; the tip lags behind by a small deflection
    if name == "spin_up_beam":
        assert np.abs(data["probe_tip_deflection"]).max() < 0.05


def _elastica_tip(k: float) -> tuple[float, float]:
    """Tip (x/L, y/L) of the inextensible cantilever under a downward tip load, P L^2/EI = k."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    def shoot(slope: float, dense: bool = False):
        def rhs(s, y):
            return [y[1], k * math.cos(y[0]), math.cos(y[0]), math.sin(y[0])]

        return solve_ivp(rhs, (0, 1), [0.0, slope, 0.0, 0.0], rtol=1e-11, atol=1e-12)

    slope = brentq(lambda c: shoot(c).y[1, -1], -k, 0.0, xtol=1e-12)
    end = shoot(slope).y[:, -1]
    return end[2], end[3]


def test_run_elastica_matches_the_elastica(tmp_path: Path) -> None:
    done = run_scene("cantilever_elastica", tmp_path, "--no-plots")
    assert done.returncode == 0, done.stderr
    data = np.load(tmp_path / "result.npz")
    assert data["load_factor"][0] == 0.0 and data["load_factor"][-1] == 1.0
    assert "t" not in data.files and "qd" not in data.files
    x, y = _elastica_tip(10.0)
    np.testing.assert_allclose(data["probe_tip"][-1], [x, y], atol=5e-3)
    header, _ = read_csv(tmp_path / "probe_tip.csv")
    assert header == ["load_factor [-]", "x [m]", "y [m]"]
    assert read_csv(tmp_path / "energy.csv")[0][0] == "load_factor [-]"
    assert summary(tmp_path)["integrator"] == "newton-load-stepping"


def test_run_rollup_closes_the_circle(tmp_path: Path) -> None:
    done = run_scene("cantilever_rollup", tmp_path, "--no-plots")
    assert done.returncode == 0, done.stderr
    data = np.load(tmp_path / "result.npz")
    assert np.hypot(*data["probe_tip"][-1]) < 0.01  # back at the clamp
    assert data["probe_tip_angle"][-1, 0] == pytest.approx(2 * math.pi, rel=1e-2)


def test_run_modes(tmp_path: Path) -> None:
    done = run_scene("cantilever_modes", tmp_path, "--no-plots")
    assert done.returncode == 0, done.stderr
    data = np.load(tmp_path / "result.npz")
    frequencies = data["frequencies_hz"]
    assert len(frequencies) == 6
    euler_bernoulli = 1.875104**2 / (2 * math.pi) * math.sqrt(2000.0 / 7.85)
    assert frequencies[0] == pytest.approx(euler_bernoulli, rel=1e-2)
    header, table = read_csv(tmp_path / "modes.csv")
    assert header[:2] == ["mode [-]", "frequency [Hz]"]
    np.testing.assert_allclose(table[:, 1], frequencies)
    assert summary(tmp_path)["frequencies_hz"] == pytest.approx(list(frequencies))


def test_set_overrides_change_the_hash_and_the_run(tmp_path: Path) -> None:
    first = run_scene("berzeri_pendulum", tmp_path / "a", "--no-plots", "--quiet")
    second = run_scene(
        "berzeri_pendulum",
        tmp_path / "b",
        "--no-plots",
        "--quiet",
        "--set",
        "solver.time_step=2e-3",
    )
    assert first.returncode == second.returncode == 0
    a, b = summary(tmp_path / "a"), summary(tmp_path / "b")
    assert a["scene"]["sha256"] != b["scene"]["sha256"]
    assert b["settings"]["time_step"] == 2e-3 and b["statistics"]["steps"] == 100


def test_a_new_run_replaces_the_files_of_an_earlier_one(tmp_path: Path) -> None:
    for name in ("trajectory.png", "probe_gone.csv", "result.npz"):
        (tmp_path / name).write_text("old")
    (tmp_path / "notes.txt").write_text("mine")
    done = run_scene("berzeri_pendulum", tmp_path, "--no-plots", "--set", "solver.end_time=0.01")
    assert done.returncode == 0, done.stderr
    names = {p.name for p in tmp_path.iterdir()}
    assert "trajectory.png" not in names and "probe_gone.csv" not in names
    assert (tmp_path / "notes.txt").read_text() == "mine"
    assert set(summary(tmp_path)["files"]) == names - {"notes.txt"}


def test_backend_option_reaches_the_summary(tmp_path: Path) -> None:
    done = run_scene(
        "berzeri_pendulum",
        tmp_path,
        "--no-plots",
        "--backend",
        "numpy",
        "--set",
        "solver.end_time=0.02",
    )
    assert done.returncode == 0, done.stderr
    assert summary(tmp_path)["backend"] == "numpy"


@pytest.mark.slow
def test_spin_up_beam_full_run(tmp_path: Path) -> None:
    """Kane, Ryan & Banerjee (1987): the tip lags by about 0.55 m near t = 7 s, then recovers."""
    done = run_scene("spin_up_beam", tmp_path, "--no-plots", short=False)
    assert done.returncode == 0, done.stderr
    data = np.load(tmp_path / "result.npz")
    u2 = data["probe_tip_deflection"][:, 1]
    assert -0.65 < u2.min() < -0.5
    assert 5.0 < data["t"][np.argmin(u2)] < 9.0
    assert np.abs(u2[data["t"] > 16.0]).max() < 0.05


# ---------------------------------------------------------------------------- failures
def test_failed_run_exits_3_with_partial_results(tmp_path: Path) -> None:
    """Newton limited to 2 iterations and no step cuts gives up mid-run on the soft pendulum."""
    done = run_scene(
        "berzeri_pendulum",
        tmp_path,
        "--no-plots",
        "--set",
        "solver.max_iterations=2",
        "--set",
        "solver.max_step_cuts=0",
        "--set",
        "solver.adaptive=false",
        short=False,
    )
    assert done.returncode == 3, done.stderr
    assert "Traceback" not in done.stderr
    assert "simulation failed" in done.stderr and "partial results" in done.stderr
    info = summary(tmp_path)
    assert info["status"] == "failed"
    assert "Newton did not converge" in info["message"]
    data = np.load(tmp_path / "result.npz")
    assert 0.0 < data["t"][-1] < 1.0 and len(data["t"]) == info["samples"] > 10
    header, rows = read_csv(tmp_path / "probe_tip.csv")
    assert header == ["t [s]", "x [m]", "y [m]"] and len(rows) == len(data["t"])
    assert read_csv(tmp_path / "energy.csv")[1].shape == (len(data["t"]), 8)


def test_rk4_above_the_step_limit_fails(tmp_path: Path) -> None:
    done = run_scene(
        "paper_pendulum",
        tmp_path,
        "--no-plots",
        "--set",
        "solver.integrator=rk4",
        "--set",
        "solver.time_step=0.05",
        short=False,
    )
    assert done.returncode == 3, done.stderr
    info = summary(tmp_path)
    assert info["status"] == "failed" and "rk4" in info["message"]
    assert info["integrator"] == "rk4"
    assert np.load(tmp_path / "result.npz")["t"][0] == 0.0


# ---------------------------------------------------------------------------- plots
@needs_matplotlib
def test_dynamic_plots_and_animation(tmp_path: Path) -> None:
    done = run_scene("paper_double_pendulum", tmp_path, "--animate", "--set", "output.frames=10")
    assert done.returncode == 0, done.stderr
    for name in ("trajectory.png", "probes.png", "energy.png", "shapes.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert (tmp_path / "animation.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert {"trajectory.png", "animation.gif"} <= set(summary(tmp_path)["files"])


@needs_matplotlib
@pytest.mark.parametrize(
    ("name", "pictures"),
    [
        ("cantilever_elastica", ["load_displacement.png", "shapes.png"]),
        ("cantilever_modes", ["modes.png"]),
    ],
)
def test_static_and_modal_plots(name: str, pictures: list[str], tmp_path: Path) -> None:
    done = run_scene(name, tmp_path)
    assert done.returncode == 0, done.stderr
    for picture in pictures:
        assert (tmp_path / picture).read_bytes()[:4] == b"\x89PNG"


def test_missing_matplotlib_warns_and_skips_plots(tmp_path: Path) -> None:
    """A stand-in `matplotlib` that fails to import: the run warns once, skips plots, exits 0."""
    fake = tmp_path / "fake"
    (fake / "matplotlib").mkdir(parents=True)
    (fake / "matplotlib" / "__init__.py").write_text("raise ImportError('no matplotlib here')\n")
    paths = [str(fake), str(REPO), os.environ.get("PYTHONPATH", "")]
    out = tmp_path / "out"
    done = ancf(
        "run",
        "scenes/berzeri_pendulum.toml",
        "--out",
        str(out),
        "--set",
        "solver.end_time=0.01",
        env={"PYTHONPATH": os.pathsep.join(p for p in paths if p)},
    )
    assert done.returncode == 0, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install 'ancf[plot]'" in lines[0] and "--no-plots" in lines[0]
    assert not list(out.glob("*.png")) and (out / "result.npz").exists()


# ---------------------------------------------------------------------------- terminal, imports
class _FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_only_on_a_terminal_and_after_a_second() -> None:
    now = [0.0]
    terminal = _FakeTerminal()
    bar = Progress(terminal, clock=lambda: now[0])
    bar(0.1, 2.0, 100)  # before a second: silent
    assert terminal.getvalue() == ""
    now[0] = 2.0
    bar(1.0, 2.0, 1000)
    text = terminal.getvalue()
    assert (
        text.startswith("\r[")
        and "50.0%" in text
        and "t = 1/2 s" in text
        and "500 steps/s" in text
        and "ETA 2 s" in text
    )
    bar.close()
    assert terminal.getvalue().endswith("\r\x1b[K")
    log = io.StringIO()  # a log file: never a carriage return
    quiet = Progress(log, clock=lambda: now[0] + 10)
    quiet(1.0, 2.0, 10)
    quiet.close()
    assert log.getvalue() == ""
    assert Progress(_FakeTerminal(), enabled=False, clock=lambda: 99.0).enabled is False


def test_runs_do_not_import_matplotlib_or_sympy(tmp_path: Path) -> None:
    code = (
        "import sys; from ancf_runtime.app.cli import main; "
        f"rc = main(['run', 'scenes/berzeri_pendulum.toml', '--out', {str(tmp_path)!r}, '--no-plots', '--quiet', "
        "'--set', 'solver.end_time=0.01']); "
        "print(rc, 'matplotlib' in sys.modules, 'sympy' in sys.modules)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120
    )
    assert done.stdout.split() == ["0", "False", "False"], done.stderr
