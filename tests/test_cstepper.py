"""The C engine (generated C stepper) against the Python reference loop of run_dynamic."""

from __future__ import annotations

import ctypes
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, needs_compiler, pulled_beam

from ancf_runtime import DynamicOptions, Joint, Load, Model, Probe, System, run_dynamic
from ancf_runtime.core.results import Result, SolverStats
from ancf_runtime.kernels import compiler as ccompile
from ancf_runtime.solvers.cengine import binding as cstepper
from ancf_runtime.solvers.cengine import library
from ancf_runtime.solvers.dynamics.explicit import RungeKutta4
from ancf_runtime.solvers.dynamics.machines import ancf_problem
from ancf_runtime.solvers.dynamics.problem import AncfProblem
from ancf_runtime.solvers.stability import RK4_STABILITY, StabilityGuard
from benchmarks import cases

pytestmark = needs_compiler
GENERATED = REPO / "generated"

COUNTS = (
    "steps",
    "rejected_steps",
    "newton_iterations",
    "factorizations",
    "jacobian_evaluations",
    "force_evaluations",
)


def both(system: System, probes: tuple[Probe, ...] = (), **options) -> tuple[Result, Result]:
    """(Python loop, C engine) runs of the same options."""
    python = run_dynamic(system, DynamicOptions(engine="python", **options), probes)
    c = run_dynamic(system, DynamicOptions(engine="c", **options), probes)
    assert python.extra["engine"] == "python" and c.extra["engine"] == "c"
    return python, c


def relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / np.abs(a).max())


def assert_same_run(
    python: Result, c: Result, bound: float = 1e-10, iterations: float = 0.0
) -> None:
    """Same samples, statistics and status; states within `bound` relative to max |q| (the
    runs of this file measure 1e-18 to 2.1e-11: round-off of a different order of summation,
    grown over their steps; modified Newton's iterates keep more of it than full Newton's).
    iterations: the fraction by which the Newton counts may differ (a kept factorization
    stops at an error left near 1e-13 of the state, where the engines' round-off differs)."""
    assert c.status == python.status and c.message == python.message
    exact = COUNTS[:2] if iterations else COUNTS
    assert [getattr(c.stats, k) for k in exact] == [getattr(python.stats, k) for k in exact]
    for k in COUNTS[2:] if iterations else ():
        assert getattr(c.stats, k) == pytest.approx(getattr(python.stats, k), rel=iterations)
    np.testing.assert_allclose(c.t, python.t, rtol=0, atol=1e-12)
    assert relative_difference(python.q, c.q) < bound
    assert np.all(np.isfinite(c.q))


@pytest.mark.parametrize(
    ("integrator", "newton"),
    [
        ("generalized-alpha", "full"),
        ("generalized-alpha", "modified"),
        ("generalized-alpha", "auto"),
        ("energy-conserving", "full"),
    ],
)
def test_c_engine_matches_the_python_loop_over_the_paper_pendulum(
    paper_pendulum, integrator, newton
):
    """2 s at h = 1 ms; measured: q within 1.5e-12, 1.4e-11 (modified Newton) and 5.8e-13 of
    max |q|, the tip within 1.5e-12 L and the energy balance within 2.1e-12 of max T; identical
    counts (with a kept factorization the iteration counts may differ by 0.2 %: measured
    equal, and within one iteration)."""
    system, arm = paper_pendulum
    probes = (Probe("tip", "position", arm.end_point),)
    python, c = both(
        system, probes, integrator=integrator, newton=newton, time_step=1e-3, end_time=2.0
    )
    assert python.ok and python.stats.steps == 2000
    assert_same_run(python, c, iterations=0.0 if newton == "full" else 2e-3)
    assert np.abs(c.probes["tip"] - python.probes["tip"]).max() < 1e-11 * 1.8
    kinetic = python.energy["kinetic"].max()
    assert np.abs(c.energy["total"] - python.energy["total"]).max() < 1e-11 * kinetic


def test_rk4_matches_on_the_paper_pendulum_below_its_stability_limit(paper_pendulum):
    """0.1 s at h = 20 us (the limit is 2.6e-5 s): 5,000 steps with 50 stability refreshes."""
    system, _ = paper_pendulum
    python, c = both(system, integrator="rk4", time_step=2e-5, end_time=0.1, every=50)
    assert python.ok and python.stats.steps == 5000
    assert_same_run(python, c)


def test_rk4_matches_over_2_s_of_a_soft_pendulum(monkeypatch) -> None:
    """Berzeri's soft pendulum is stable for RK4 at h = 1 ms (limit 7.9 ms). Its 18 unknowns
    are within DENSE_LIMIT, so the C stages multiply by a dense M^-1; with the LU's solves
    instead (DENSE_LIMIT = 0) the run is the same to round-off. Measured: q within 2.7e-12
    (dense) and 5.6e-12 (LU) of the Python loop's, 2.9e-12 of each other."""
    system, _ = cases.berzeri_pendulum(4)
    python, c = both(system, integrator="rk4", time_step=1e-3, end_time=2.0)
    assert python.ok and python.stats.steps == 2000
    assert_same_run(python, c)
    monkeypatch.setattr(cstepper, "DENSE_LIMIT", 0)
    lu = run_dynamic(
        system, DynamicOptions(engine="c", integrator="rk4", time_step=1e-3, end_time=2.0)
    )
    assert_same_run(python, lu)
    assert 0 < relative_difference(c.q, lu.q) < 1e-10  # another order of operations


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_double_pendulum_with_a_revolute_at_the_nodes_matches(integrator) -> None:
    """A revolute shares two coordinates: D is a 0/1 map, which the C stepper runs."""
    system, a, b = cases.double_pendulum()
    assert not system.selection  # shared coordinates, not only fixed ones
    probes = (Probe("B1", "position", a.end_point), Probe("B2", "position", b.start_point))
    python, c = both(system, probes, integrator=integrator, time_step=1e-3, end_time=1.0)
    assert_same_run(python, c)
    assert np.abs(c.probes["B1"] - c.probes["B2"]).max() < 1e-12


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_ramped_point_forces_and_their_work_match(integrator) -> None:
    """The external work is summed in C at every step, so it matches with every > 1 too."""
    model = Model()
    arm = model.add_beam(cases.PAPER.beam("arm", (0.0, 0.0), (1.0, 0.0), 6))
    model.add_joint(Joint("clamp", arm.start_point))
    model.add_load(Load("force", arm.end_point, (0.0, -500.0), ramp_time=0.05))
    model.add_load(Load("force", arm.at(0.5), (100.0, 50.0)))
    python, c = both(System(model), integrator=integrator, time_step=1e-3, end_time=0.2, every=3)
    assert_same_run(python, c)
    work = python.energy["external"]
    assert np.abs(work).max() > 0.1
    assert np.abs(c.energy["external"] - work).max() < 1e-11 * np.abs(work).max()  # 5.3e-13


def test_step_cuts_regrowth_and_newton_failure_keep_partial_states(paper_pendulum) -> None:
    """Large steps and 3 Newton iterations: 35 cuts with regrowth, then failure at 0.21 s."""
    system, _ = paper_pendulum
    python, c = both(
        system,
        time_step=0.01,
        end_time=2.0,
        max_iterations=3,
        tolerance=1e-10,
        max_step_cuts=3,
        adaptive=False,
    )
    assert python.status == "failed" and python.stats.rejected_steps > 10
    assert len(python.t) > 5  # the sound samples before the failure are kept
    assert "Newton did not converge in 3 iterations at the smallest allowed step" in c.message
    assert_same_run(python, c)


def test_diverging_rk4_with_a_huge_step_fails_with_the_initial_state(paper_pendulum) -> None:
    """The first step above the start's limit fails at once, worded alike: the limit in the
    C engine's message is the one its own start estimate found."""
    system, _ = paper_pendulum
    python, c = both(system, integrator="rk4", time_step=0.05, end_time=1.0)
    assert c.status == "failed" and "is too large: RK4 is stable only for h <" in c.message
    guard = python_guard(system)
    assert guard.unstable_reason(0.05) in c.message and "at t = 0 s)" in c.message
    assert_same_run(python, c)
    assert c.stats.steps == 0 and c.stats.rejected_steps == 1
    assert len(c.t) == 1 and np.array_equal(c.q[0], python.q[0])


def python_guard(system: System, start: int | None = None) -> StabilityGuard:
    """The Python RK4 stepper's guard after its start (RungeKutta4.initialize)."""
    stepper = RungeKutta4(ancf_problem(system), DynamicOptions(integrator="rk4"), SolverStats())
    stepper.initialize(0.0, *system.initial_state())
    return stepper.guard


def c_start(system: System) -> cstepper.CStepper:
    """A created C RK4 stepper whose stats are read without a step (run of 0 steps)."""
    options = DynamicOptions(integrator="rk4", engine="c", time_step=1e-6, end_time=1e-6)
    chosen, reason = library.plan(system, options)
    assert chosen is not None, reason
    stepper = cstepper.CStepper(system, options, chosen)
    assert stepper.advance(0) == "ok" and stepper.stat("steps") == 0
    return stepper


@pytest.mark.parametrize("model", ["paper pendulum", "clamped beam"])
def test_the_c_start_of_rk4_finds_the_python_guards_limit(model: str) -> None:
    """The 50 start iterations run in C (rk4_start) from the guard's seeded vector: the same
    stable_step, omega_max and t_estimate as the Python guard, to 1e-12 relative (measured:
    2.2e-16 and 1.2e-15), from the same 51 force evaluations; no force is evaluated in Python."""
    if model == "paper pendulum":
        system, _ = cases.paper_pendulum()
    else:
        system, _ = cases.clamped_beam(cases.PAPER, 1.2, 6)
    guard = python_guard(system)
    assert 1e3 < guard.omega_max < 1e7 and guard.t_estimate == 0.0
    stepper = c_start(system)
    assert stepper.stat("omega_max") == pytest.approx(guard.omega_max, rel=1e-12, abs=0)
    assert stepper.stat("stable_step") == pytest.approx(guard.stable_step, rel=1e-12, abs=0)
    assert stepper.stat("t_estimate") == guard.t_estimate
    assert stepper.stat("stable_step") * stepper.stat("omega_max") == pytest.approx(
        RK4_STABILITY, rel=1e-15
    )
    assert stepper.stat("force_evaluations") == 1 + StabilityGuard.START_ITERATIONS


def test_a_start_without_iterations_leaves_rk4_unlimited_in_both_engines(monkeypatch) -> None:
    """No estimate (a NaN Rayleigh quotient): the limit stays inf, t_estimate is the start
    time, as the Python guard does, and both engines run the same steps."""
    monkeypatch.setattr(StabilityGuard, "START_ITERATIONS", 0)
    system, _ = cases.berzeri_pendulum(4)
    guard = python_guard(system)
    assert guard.stable_step == math.inf and guard.t_estimate == 0.0
    stepper = c_start(system)
    assert stepper.stat("stable_step") == math.inf and math.isnan(stepper.stat("omega_max"))
    assert stepper.stat("t_estimate") == 0.0 and stepper.stat("force_evaluations") == 1
    python, c = both(system, integrator="rk4", time_step=1e-3, end_time=0.1)
    assert python.ok and python.stats.steps == 100
    assert_same_run(python, c)


def test_the_c_rk4_run_evaluates_no_force_in_python(monkeypatch) -> None:
    """The fixed cost of a C RK4 run is in C: Python's force evaluations (AncfProblem.forces)
    are 0 for the C run and 51 + 4 for the Python loop's single step, the count both report."""
    calls = []
    forces = AncfProblem.forces

    def counted(self, *args, **kwargs):
        calls.append(1)
        return forces(self, *args, **kwargs)

    monkeypatch.setattr(AncfProblem, "forces", counted)
    system, _ = cases.berzeri_pendulum(8)
    options = {"integrator": "rk4", "time_step": 2e-3, "end_time": 2e-3}
    python = run_dynamic(system, DynamicOptions(engine="python", **options))
    assert len(calls) == python.stats.force_evaluations == StabilityGuard.START_ITERATIONS + 5
    calls.clear()
    c = run_dynamic(system, DynamicOptions(engine="c", **options))
    assert c.extra["engine"] == "c" and c.ok and c.stats.steps == 1
    assert len(calls) == 0 and c.stats.force_evaluations == python.stats.force_evaluations


def test_end_time_between_steps_and_every(paper_pendulum) -> None:
    system, _ = paper_pendulum
    python, c = both(system, time_step=1e-3, end_time=0.0105, every=4)
    np.testing.assert_allclose(c.t, [0.0, 0.004, 0.008, 0.0105], atol=1e-15)
    assert_same_run(python, c)


def test_standard_variants_match(paper_pendulum) -> None:
    """Each formulation's stepper inlines that formulation's kernels."""
    from ancf_runtime import Formulation

    for formulation in (
        Formulation("green-lagrange", "average-strain", "full"),
        Formulation("engineering", "reissner", "reduced"),
        Formulation("green-lagrange", "linear", "full"),
    ):
        system, _ = cases.paper_pendulum(formulation=formulation)
        python, c = both(system, integrator="energy-conserving", time_step=1e-3, end_time=0.2)
        assert_same_run(python, c)


def _pin_between_nodes() -> System:
    return cases.paper_pendulum(settings=[cases.setting("joints[0].at", "arm@0.3")])[0]


def _callable_rotation() -> System:
    system, beam = cases.clamped_beam(cases.PAPER, 1.0, 4)
    model = system.model
    model.joints[0] = Joint("clamp", beam.start_point, rotation=lambda t: 0.5 * t * t)
    return System(model)


@pytest.mark.parametrize(
    ("build", "integrator", "reason"),
    [
        (_pin_between_nodes, "generalized-alpha", "linear combination"),
        (_callable_rotation, "energy-conserving", "angle is a Python callable"),
        (lambda: cases.paper_pendulum()[0], "adaptive-explicit", "has no C stepper"),
    ],
)
def test_unsupported_systems_raise_with_c_and_fall_back_with_auto(build, integrator, reason):
    system = build()
    options = {"integrator": integrator, "time_step": 1e-3, "end_time": 0.01}
    with pytest.raises(ValueError, match=f"engine 'c' cannot run this model: .*{reason}"):
        run_dynamic(system, DynamicOptions(engine="c", **options))
    result = run_dynamic(system, DynamicOptions(engine="auto", **options))
    assert result.extra["engine"] == "python"
    assert reason in result.extra["engine_fallback"]
    assert reason in library.unsupported_reason(system, DynamicOptions(**options))


def test_auto_uses_c_on_a_qualifying_system_and_the_engine_is_validated(paper_pendulum) -> None:
    system, _ = paper_pendulum
    assert library.unsupported_reason(system, DynamicOptions()) == ""
    result = run_dynamic(system, DynamicOptions(time_step=1e-3, end_time=0.01))
    assert result.extra["engine"] == "c"
    with pytest.raises(ValueError, match="unknown engine 'fortran'; allowed: auto, c, python"):
        DynamicOptions(engine="fortran")


def test_numpy_backend_falls_back_to_python() -> None:
    system, _ = cases.paper_pendulum(backend="numpy")
    result = run_dynamic(system, DynamicOptions(time_step=1e-3, end_time=0.005))
    assert result.extra["engine"] == "python"
    assert "NumPy backend" in result.extra["engine_fallback"]


def test_interrupt_between_chunks_keeps_the_states_so_far(paper_pendulum, monkeypatch) -> None:
    """Ctrl-C lands between C calls: the run ends as failed with every stored state kept."""
    system, _ = paper_pendulum
    advance = cstepper.CStepper.advance
    calls = []

    def interrupted(self, max_steps, t_stop=np.inf):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(max_steps)
        return advance(self, max_steps, t_stop)

    monkeypatch.setattr(cstepper.CStepper, "advance", interrupted)
    result = run_dynamic(system, DynamicOptions(engine="c", time_step=1e-3, end_time=2.0))
    assert result.status == "failed" and "interrupted by the user at t = " in result.message
    assert len(result.t) == 1 + sum(calls) and result.stats.steps == sum(calls)
    reference = run_dynamic(
        system, DynamicOptions(engine="python", time_step=1e-3, end_time=result.t[-1])
    )
    assert relative_difference(reference.q[-1], result.q[-1]) < 1e-12  # measured 6.4e-18


def test_progress_is_reported_between_chunks(paper_pendulum, monkeypatch) -> None:
    system, _ = paper_pendulum
    monkeypatch.setattr(cstepper, "PROGRESS_SECONDS", 0.0)
    reports = []
    result = run_dynamic(
        system,
        DynamicOptions(engine="c", time_step=1e-3, end_time=0.2),
        progress=lambda t, end, steps: reports.append((t, end, steps)),
    )
    assert result.ok and reports
    assert all(end == 0.2 for _, end, _ in reports)
    assert [s for _, _, s in reports] == sorted(s for _, _, s in reports)
    assert result.extra["engine_calls"] == len(reports)


def test_the_library_layout_names_what_the_binding_uses() -> None:
    """The names come from the X-macros of stepper_layout.h; the binding packs and reads by them."""
    system, _ = cases.paper_pendulum()
    plan, reason = library.plan(system, DynamicOptions())
    assert reason == "" and plan is not None
    layout = plan.library.layout
    assert set(layout) == {
        *("config", "params", "stats", "integrators", "reasons", "status"),
        *("kernels", "follower", "line", "body", "moment", "servo"),  # the machines
        *("profile", "profile_kinds"),
        "frame",  # the driven clamps' rotated nodes
    }
    assert all(name for names in layout.values() for name in names)
    assert all(len(set(names)) == len(names) for names in layout.values())
    assert layout["integrators"] == ("generalized-alpha", "energy-conserving", "rk4")
    assert set(cstepper.STAT_FIELDS) <= set(layout["stats"])
    assert layout["status"][0] == "ok" and layout["reasons"][0] == "none"


def test_rk4_mirror_takes_the_references_public_refresh_settings(
    paper_pendulum, monkeypatch
) -> None:
    """The C stepper's periodic estimate follows StabilityGuard.REFRESH and REFRESH_ITERATIONS."""
    from ancf_runtime.solvers.stability import StabilityGuard

    monkeypatch.setattr(StabilityGuard, "REFRESH", 7)
    monkeypatch.setattr(StabilityGuard, "REFRESH_ITERATIONS", 3)
    system, _ = paper_pendulum
    python, c = both(system, integrator="rk4", time_step=2e-5, end_time=0.005, every=25)
    assert python.ok and python.stats.steps == 250
    assert_same_run(python, c)  # force counts include the 35 estimates of 3 iterations each


def test_rk4_between_its_refreshes_is_stopped_by_the_energy_monitor() -> None:
    """A beam pulled stiffer: between the stability refreshes (every 100 steps) the steps are
    above the true limit, and RK4's state grows. The divergence monitor stops both engines at
    the same step, long before the refreshed limit would have refused the step at step 99, and
    the message says where the energy went."""
    system, _ = pulled_beam()
    python, c = both(system, integrator="rk4", time_step=2.59e-4, end_time=0.1, max_step_cuts=0)
    assert c.status == "failed"
    assert "step 64 (h = 0.000259 s): the total energy T + U + U_g - W grew by" in c.message
    assert "the integration diverged" in c.message and "smaller time_step" in c.message
    # Above the limit round-off grows: the engines part from 2e-16 at step 1 (measured).
    assert_same_run(python, c, bound=1e-4)


def _c_library(folder: Path, header_folder: Path, value: str) -> Path:
    """A source whose answer() comes from two nested headers in another folder."""
    header_folder.mkdir(parents=True, exist_ok=True)
    (header_folder / "outer.h").write_text(
        '#include "inner.h"\nstatic int answer(void) { return VALUE; }\n'
    )
    (header_folder / "inner.h").write_text(f"#define VALUE {value}\n")
    folder.mkdir(parents=True, exist_ok=True)
    source = folder / "uses_headers.c"
    source.write_text('#include "outer.h"\nint uses_headers_answer(void) { return answer(); }\n')
    return source


def test_the_kernel_cache_key_hashes_every_included_header(tmp_path) -> None:
    """A changed header compiles a new library; -I finds headers outside the source's folder."""
    include = tmp_path / "include"
    source = _c_library(tmp_path / "src", include, "41")
    headers = ccompile.included_headers(source, include)
    assert [name for name, _ in headers] == ["outer.h", "inner.h"]
    first = ccompile.compile_library(source, include_dir=include)
    assert first.parent.name == ccompile.cache_key(source.read_text(), headers=headers)
    assert ctypes.CDLL(str(first)).uses_headers_answer() == 41
    (include / "inner.h").write_text("#define VALUE 42\n")  # included by the included header
    second = ccompile.compile_library(source, include_dir=include)
    assert second.parent != first.parent
    assert ctypes.CDLL(str(second)).uses_headers_answer() == 42
    with pytest.raises(ccompile.CompilerUnavailable, match=r"includes 'outer\.h'"):
        ccompile.compile_library(source)  # not next to the source, and no include_dir


def test_a_source_without_includes_keeps_its_cache_key() -> None:
    """The element kernels include no header of ours: their key is the pre-header formula."""
    import hashlib
    import platform
    import sys

    source = (GENERATED / "elastic_gl_exact_full.c").read_text()
    assert ccompile.included_headers(GENERATED / "elastic_gl_exact_full.c", GENERATED) == []
    path, banner = ccompile.compiler()
    digest = hashlib.sha256()
    for part in (source, path, banner, " ".join(ccompile.CFLAGS), sys.implementation.cache_tag):
        digest.update(part.encode() + b"\0")
    digest.update(platform.machine().encode() + b"\0")
    assert ccompile.cache_key(source) == digest.hexdigest()[:24]
    stepper = GENERATED / "stepper_elastic_gl_exact_full.c"
    core, *others = ccompile.included_headers(stepper, library.CENGINE_DIR)
    assert core == ("stepper_core.h", (library.CENGINE_DIR / "stepper_core.h").read_text())
    assert {name for name, _ in others} == {
        "band.h",
        "dense.h",
        "integrators.h",
        "profiles.h",
        "stepper_driver.h",
        "stepper_engine.h",
        "stepper_frames.h",
        "stepper_frames_model.h",
        "stepper_layout.h",
        "stepper_machines.h",
        "stepper_machines_work.h",
        "stepper_model.h",
        "stepper_state.h",
    }
