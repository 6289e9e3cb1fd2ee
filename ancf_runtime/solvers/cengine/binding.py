"""The C engine: the dynamics core's loop in generated C, called chunk by chunk.

The C stepper (stepper_core.h and the headers it includes) mirrors the Python loop of
:mod:`..dynamics` decision for decision: the same steppers, error estimate, step-size rules
and divergence monitor, with the constants of :mod:`..dynamics.control` and
:mod:`..dynamics.monitor` passed in. On the same run both give the same trajectory up to
round-off.

Python calls it once per chunk of about CHUNK_SECONDS of wall time, so the progress callback,
Ctrl-C and max_wall_time keep working, and a failed or interrupted run keeps the states stored
so far. The C loop stores the reduced (q, v), t and the external work at the sample times;
energies, probes and reactions come afterwards from those states (results.build_result).
"""

from __future__ import annotations

import ctypes
import math
import time as clock
import weakref
from collections.abc import Callable

import numpy as np

from ...core.initial_state import InitialState
from ...core.linalg import DENSE_LIMIT
from ...core.results import SolverStats
from ...core.system import System
from ..dynamics import control, monitor
from ..dynamics.driver import Trajectory
from ..dynamics.implicit import generalized_alpha_parameters
from ..dynamics.machines import ancf_problem
from ..dynamics.problem import NOT_FINITE, STRETCH_LIMIT, DynamicProblem, stretch_reason
from ..dynamics.registry import stepper_class
from ..dynamics.stepper import (
    CONTRACTION,
    KEEP_BELOW,
    SAME_STEP,
    error_target,
    kept_tolerance,
    refresh_cost,
    reuses_factorization,
)
from ..failures import AT_SMALLEST_STEP, failure_message, newton_failure
from ..settings import DynamicOptions
from ..stability import DIVERGENCE, RK4_STABILITY, StabilityGuard
from .library import STEPPER_ABI_VERSION, CArrays, Library, Plan, StepperUnavailable
from .model_arrays import packed_model

__all__ = ["STEPPER_ABI_VERSION", "CStepper", "run_chunks", "run_segment_c"]

CHUNK_SECONDS = 0.05  # wall time per C call: progress reports and Ctrl-C stay responsive
PROGRESS_SECONDS = 0.2  # at most one progress report per this much wall time, as in dynamics
MAX_CHUNK_STEPS = 100_000
OUTPUTS = ("_t", "_q", "_v", "_work", "_dissipated")  # the stored rows, in run()'s order
STAT_FIELDS = (
    "steps",
    "rejected_steps",
    "rejected_newton",
    "rejected_error",
    "rejected_monitor",
    "newton_iterations",
    "factorizations",
    "jacobian_evaluations",
    "force_evaluations",
)


class CStepper:
    """One running C stepper: the C state, the stored output rows and the statistics.

    This one runs the ANCF beams of a System. Everything but the model's arrays is
    model-independent (:meth:`start` and the rest), and other models' steppers subclass it
    (the floating frame's: :mod:`ancf_runtime.floating_frame.cstepper`).
    """

    def __init__(
        self,
        system: System,
        options: DynamicOptions,
        plan: Plan,
        start: InitialState | None = None,
    ) -> None:
        self.system, self.plan = system, plan
        model = packed_model(system, plan)
        self.start(
            ancf_problem(system, start),
            options,
            plan.library,
            model.config,
            model.arrays,
            model.params,
            model.trailing,
        )

    def start(
        self,
        problem: DynamicProblem,
        options: DynamicOptions,
        library: Library,
        model_config: dict[str, int],
        model_arrays: CArrays | dict[str, np.ndarray],
        model_params: dict[str, float] | None = None,
        trailing_arrays: CArrays | dict[str, np.ndarray] | None = None,
    ) -> None:
        """Create the C stepper of a problem: the config and params of the integrator, the
        step-size rules and the monitor, RK4's stability guard (its start runs in C), then
        create(config, params, *model_arrays, q0, v0, mode, error_scale, *trailing_arrays);
        the model's own params (model_params) are set over the integrator's."""
        self.problem, self.options, self.library = problem, options, library
        self._guard: StabilityGuard | None = None
        stepper = stepper_class(options.integrator)
        self.fixed = control.is_fixed(options.adaptive, False, stepper.estimates_error)
        q0, v0 = problem.initial_state()
        # a restart continues its clock (AncfProblem.start_time); other models start at 0
        self.q0, self.v0, self.t0 = q0, v0, float(getattr(problem, "start_time", 0.0))
        params = {name: 0.0 for name in library.layout["params"]}
        params.update(
            t0=self.t0,
            time_step=options.time_step,
            end_time=options.end_time,
            sample_interval=options.every * options.time_step,
            min_step=control.min_step(options.time_step, options.max_step_cuts, self.fixed),
            max_steps=float(options.max_steps),
            tolerance=options.tolerance * stepper.tightening,
            error_tolerance=options.error_tolerance,
            safety=control.SAFETY,
            factor_min=control.FACTOR_MIN,
            factor_max=control.FACTOR_MAX,
            hysteresis=control.HYSTERESIS,
            hysteresis_low=control.HYSTERESIS_LOW,
            pi_proportional=control.PI_PROPORTIONAL,
            pi_integral=control.PI_INTEGRAL,
            first_error=control.FIRST_ERROR,
            cut_adaptive=control.CUT_ADAPTIVE,
            cut_fixed=control.CUT_FIXED,
            sliver=control.SLIVER,
            contraction=CONTRACTION,
            kept_tolerance=kept_tolerance(options.tolerance * stepper.tightening),
            newton_error=error_target(options, stepper.error_scaled_newton),
            refresh_cost=refresh_cost(options.newton),
            keep_below=KEEP_BELOW,
            same_step=SAME_STEP,
            stretch_limit=STRETCH_LIMIT,
            step_growth=monitor.STEP_GROWTH,
            total_growth=monitor.TOTAL_GROWTH,
            energy_floor=problem.energy_floor,
            energy_gain=math.inf if self.fixed else options.error_tolerance,
            stable_step=math.inf,
        )
        if options.integrator == "generalized-alpha":
            alpha = generalized_alpha_parameters(options.spectral_radius)
            params.update(zip(("alpha_m", "alpha_f", "gamma", "beta"), alpha, strict=True))
            params["error_coefficient"] = abs(alpha[3] - 1.0 / 6.0)
        elif options.integrator == "energy-conserving":
            params["error_coefficient"] = abs(0.25 - 1.0 / 6.0)
        mode, refresh, refresh_iterations, start_iterations = np.zeros(problem.n), 0, 0, 0
        if options.integrator == "rk4":
            # The C stepper starts as the Python RK4 stepper does: START_ITERATIONS power
            # iterations from the guard's seeded vector at the initial state, before the first
            # step (rk4_start); its limit comes back in the stats (reason). Python evaluates no
            # force here, it passes the divergence scales and the guard before any estimate.
            q_scale, v_scale = problem.state_scales(q0, v0)
            mode, refresh = self.guard.mode, StabilityGuard.REFRESH
            refresh_iterations = StabilityGuard.REFRESH_ITERATIONS
            start_iterations = StabilityGuard.START_ITERATIONS
            params.update(
                stability=RK4_STABILITY,
                stable_step=self.guard.stable_step,
                omega_max=self.guard.omega_max,
                t_estimate=self.guard.t_estimate,
                q_scale=q_scale,
                v_scale=v_scale,
                divergence=DIVERGENCE,
            )
        config = {
            "n": problem.n,
            "integrator": library.index("integrators", options.integrator),
            "modified_newton": int(reuses_factorization(options.newton, stepper.auto_reuse)),
            "max_iterations": options.max_iterations,
            "fixed": int(self.fixed),
            "refresh": refresh,
            "refresh_iterations": refresh_iterations,
            "start_iterations": start_iterations,
            # RK4 solves with the constant mass at every stage: a dense M^-1 on small models
            "dense_mass": int(options.integrator == "rk4" and problem.n <= DENSE_LIMIT),
            "watch_energy": int(problem.balanced),
            "order": stepper.order,
            "regrow_after": control.REGROW_AFTER,
            "even_split": control.EVEN_SPLIT,
            "midpoint_work": int(stepper.work_rule == "midpoint"),
            **model_config,
        }
        params.update(model_params or {})
        head = (
            np.array([config[k] for k in library.layout["config"]], dtype=np.int64),
            np.array([params[k] for k in library.layout["params"]], dtype=float),
        )
        state = tuple(np.ascontiguousarray(a, dtype=float) for a in (q0, v0, mode))
        scale = np.ascontiguousarray(problem.error_scale, dtype=float)
        model, trailing = CArrays.of(model_arrays), CArrays.of(trailing_arrays)
        handle = ctypes.c_void_p()
        code = library.create(
            *(a.ctypes.data for a in head),
            *model.addresses,
            *(a.ctypes.data for a in (*state, scale)),
            *trailing.addresses,
            ctypes.byref(handle),
        )
        if code == 1:
            raise MemoryError("the C stepper could not allocate its workspace")
        if code == 2:
            raise StepperUnavailable("the reduced mass matrix is singular")
        if code != 0:
            raise StepperUnavailable(f"the C stepper refused the model's arrays (code {code})")
        self._handle = handle
        self._finalizer = weakref.finalize(self, library.destroy, handle)
        self.stats = np.zeros(len(library.layout["stats"]))
        self.filled = np.zeros(1, dtype=np.int64)
        self._stats_address, self._filled_address = self.stats.ctypes.data, self.filled.ctypes.data
        self._t = np.empty(0)
        self._work = np.empty(0)
        self._dissipated = np.empty(0)
        self._q = np.empty((0, problem.n))
        self._v = np.empty((0, problem.n))
        self.calls = 0

    @property
    def guard(self) -> StabilityGuard:
        """RK4's stability guard (made on first use: only RK4 asks for it)."""
        if self._guard is None:
            self._guard = StabilityGuard.start(self.problem.n)
        return self._guard

    def stat(self, name: str) -> float:
        return float(self.stats[self.library.index("stats", name)])

    @property
    def t(self) -> float:
        return self.stat("t")

    @property
    def finished(self) -> bool:
        return self.t >= self.options.end_time

    def _reserve(self, rows: int) -> None:
        """Room for `rows` more output rows after the filled ones."""
        filled = int(self.filled[0])
        if len(self._t) - filled >= rows:
            return
        capacity = max(2 * len(self._t), filled + rows, 16)
        for name in OUTPUTS:
            old = getattr(self, name)
            new = np.empty((capacity, *old.shape[1:]))
            new[:filled] = old[:filled]
            setattr(self, name, new)
        self._outputs = tuple(getattr(self, name).ctypes.data for name in OUTPUTS)

    def advance(self, max_steps: int, t_stop: float = math.inf) -> str:
        """Run up to max_steps steps (or to t_stop); returns the status name."""
        self._reserve(max_steps + 2)
        capacity = len(self._t)
        status = self.library.run(
            self._handle,
            t_stop,
            max_steps,
            capacity - int(self.filled[0]),
            self._filled_address,
            *self._outputs,
            self._stats_address,
        )
        self.calls += 1
        return self.library.layout["status"][status]

    def solver_stats(self, wall_time: float) -> SolverStats:
        """The run's counts, all from the C stepper (it evaluates every force, RK4's start
        included), and its wall time."""
        return SolverStats(**{k: int(self.stat(k)) for k in STAT_FIELDS}, wall_time=wall_time)

    def reason_code(self) -> str:
        """The layout's name of the last rejection's or the failure's reason ("energy_gain", ...)."""
        return self.library.layout["reasons"][int(self.stat("reason"))]

    def reason(self) -> str:
        """The Python loop's words for the reason of the last rejection or the failure."""
        code = self.reason_code()
        if code in ("unstable_step", "diverged"):  # the guard words the RK4 limit
            self.guard.stable_step = self.stat("stable_step")
            self.guard.omega_max = self.stat("omega_max")
            self.guard.t_estimate = self.stat("t_estimate")
            h = self.stat("fail_h")
            return (
                self.guard.unstable_reason(h)
                if code == "unstable_step"
                else self.guard.divergence_reason(h)
            )
        if code == "error_too_large":
            return f"the local error estimate is {self.stat('error'):.3g} times the tolerance"
        if code == "not_finite_state":
            return NOT_FINITE
        if code == "stretch":
            where = self.problem.describe_end(
                int(self.stat("fail_element")), int(self.stat("fail_end"))
            )
            return stretch_reason(where, self.stat("fail_value"))
        if code == "energy_growth":
            return monitor.energy_reason(
                self.stat("fail_growth"), self.stat("fail_step_growth"), self.stat("fail_scale")
            )
        if code == "energy_gain":
            return monitor.gain_reason(
                self.stat("fail_step_growth"), self.stat("fail_scale"), self.options.error_tolerance
            )
        if code == "max_steps":
            return f"the run reached max_steps = {self.options.max_steps} step attempts"
        detail = f"singular matrix (zero pivot at {int(self.stat('detail'))})"
        return newton_failure(code, self.options, detail)

    def current_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The last accepted reduced state (q, v)."""
        q, v = np.empty(self.problem.n), np.empty(self.problem.n)
        self.library.state(self._handle, q.ctypes.data, v.ctypes.data)
        return q, v

    def failure_message(self) -> str:
        """The Python loop's message for a failed run."""
        reason = self.reason()
        if not self.stat("fail_final"):
            reason += AT_SMALLEST_STEP
        return failure_message(
            self.options,
            self.stat("fail_t"),
            int(self.stat("fail_step")),
            self.stat("fail_h"),
            reason,
            self.t,
            self.diagnosis(),
        )

    def diagnosis(self) -> str:
        """The problem's words for the last accepted state ("" if it has none)."""
        diagnose = getattr(self.problem, "diagnose", None)
        return diagnose(*self.current_state(), self.t) if diagnose else ""

    def trajectory(self) -> Trajectory:
        """The stored samples, initial state first, in reduced coordinates."""
        filled = int(self.filled[0])
        return Trajectory(
            times=[self.t0, *self._t[:filled]],
            q=[self.q0, *self._q[:filled]],
            v=[self.v0, *self._v[:filled]],
            work=[0.0, *self._work[:filled]],
            dissipated=[0.0, *self._dissipated[:filled]],
        )


def run_chunks(
    stepper: CStepper,
    options: DynamicOptions,
    progress: Callable[[float, float, int], None] | None = None,
    start_wall: float | None = None,
) -> tuple[Trajectory, SolverStats]:
    """Run a created C stepper to the end, chunk by chunk (progress, Ctrl-C, max_wall_time);
    the stored samples with the run's status and message, and the statistics."""
    start_wall = clock.perf_counter() if start_wall is None else start_wall
    status, message, stalled_on = "ok", "", ""
    max_steps, last_report = 1, start_wall
    try:
        while not stepper.finished:
            call_start, steps_before = clock.perf_counter(), stepper.stat("steps")
            outcome = stepper.advance(max_steps)
            if outcome != "ok":
                status, message = "failed", stepper.failure_message()
                if not stepper.stat("fail_final"):
                    stalled_on = stepper.reason_code()
                break
            if clock.perf_counter() - start_wall > options.max_wall_time:
                status = "failed"
                message = failure_message(
                    options,
                    stepper.t,
                    int(stepper.stat("steps")),
                    stepper.stat("h"),
                    f"the run reached max_wall_time = {options.max_wall_time:g} s",
                    stepper.t,
                    stepper.diagnosis(),
                )
                break
            # Size the next chunk to about CHUNK_SECONDS of wall time.
            per_step = (clock.perf_counter() - call_start) / max(
                stepper.stat("steps") - steps_before, 1
            )
            max_steps = int(min(CHUNK_SECONDS / max(per_step, 1e-9), 4 * max_steps))
            max_steps = min(max(max_steps, 1), MAX_CHUNK_STEPS)
            if progress is not None and clock.perf_counter() - last_report > PROGRESS_SECONDS:
                last_report = clock.perf_counter()
                progress(stepper.t, options.end_time, int(stepper.stat("steps")))
    except KeyboardInterrupt:
        status, message = (
            "failed",
            f"interrupted by the user at t = {stepper.t:.6g} s, step {int(stepper.stat('steps'))}; "
            "results so far are kept",
        )
    trajectory = stepper.trajectory()
    trajectory.status, trajectory.message, trajectory.stalled_on = status, message, stalled_on
    return trajectory, stepper.solver_stats(clock.perf_counter() - start_wall)


def run_segment_c(
    system: System,
    options: DynamicOptions,
    chosen: Plan,
    progress: Callable[[float, float, int], None] | None = None,
    start: InitialState | None = None,
) -> tuple[Trajectory, SolverStats, int]:
    """One run of the C engine (from the reference, or from `start`): the stored samples, the
    statistics (wall time from the creation of the C stepper) and the number of C calls."""
    start_wall = clock.perf_counter()
    stepper = CStepper(system, options, chosen, start)
    trajectory, stats = run_chunks(stepper, options, progress, start_wall)
    return trajectory, stats, stepper.calls
