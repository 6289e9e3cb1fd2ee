"""The floating-frame model on the C engine: the one C loop around the generated modal kernels.

``generated/stepper_floating_frame.c`` holds the modal and hamiltonian kernels of every mode
count and includes ``solvers/cengine/floating_frame_core.h``, whose model
(``floating_frame_model.h``) mirrors :class:`~.problem.FloatingFrameProblem` operation by
operation; the driver, integrators and entry points are the ANCF engine's. This module packs
the model's arrays and words the model's own rejection (a tip deflection beyond the limit);
everything else is :class:`~ancf_runtime.solvers.cengine.binding.CStepper`'s.

It runs generalized-alpha, energy-conserving and rk4 when the kernels are compiled (a C
compiler exists); adaptive-explicit, radau, the NumPy backend and a missing compiler run the
Python loop (:func:`unsupported_reason` says why).
"""

from __future__ import annotations

import time as clock
from collections.abc import Callable

import numpy as np

from ..core.results import SolverStats
from ..solvers.cengine.binding import CStepper, run_chunks
from ..solvers.cengine.library import Library, StepperUnavailable, load, stepper_source
from ..solvers.cengine.machines import MACHINE_CONFIG
from ..solvers.dynamics.driver import Trajectory
from ..solvers.settings import DynamicOptions
from .problem import FloatingFrameProblem
from .reduction import kernel_module

C_INTEGRATORS = ("generalized-alpha", "energy-conserving", "rk4")
#: create(config, params, constants, model, forces, metric, mass0, q0, v0, mode, error_scale)
CREATE_ARGUMENTS = 11
#: The drive profiles of floating_frame_model.h: no rotation (a fixed clamp), then by name.
PROFILES = {None: 0, "constant": 1, "spin-up": 2}


def _library(problem: FloatingFrameProblem, options: DynamicOptions) -> Library | str:
    """The compiled floating-frame stepper, or why the C engine cannot run this problem."""
    if options.integrator not in C_INTEGRATORS:
        return f"integrator {options.integrator!r} has no C stepper"
    if any(load.time is not None for load in problem.beam.model.loads):
        return "a load's time profile is not in the floating frame's C model (ramps are)"
    module = kernel_module(problem.beam.backend)
    if module.backend != "c":
        return "the floating-frame kernels run on the NumPy backend (no C compiler)"
    source = stepper_source(module.name, module.folder)
    if not source.exists():
        return f"no generated C stepper for {module.name} ({source.name} is missing)"
    try:
        return load(source, CREATE_ARGUMENTS)
    except StepperUnavailable as error:
        return str(error)


def unsupported_reason(problem: FloatingFrameProblem, options: DynamicOptions) -> str:
    """Why the C engine cannot run this problem with these options; "" when it can."""
    library = _library(problem, options)
    return library if isinstance(library, str) else ""


class FloatingFrameCStepper(CStepper):
    """A running C stepper of the floating-frame model."""

    def __init__(
        self, problem: FloatingFrameProblem, options: DynamicOptions, library: Library
    ) -> None:
        beam = problem.beam
        rotation = beam.joint.rotation
        loads = beam.model.loads
        model = [
            beam.n,
            float(beam.driven),
            PROFILES[None if rotation is None else rotation.profile],
            beam.beam.angle,
            0.0 if rotation is None else rotation.angular_velocity,
            0.0 if rotation is None else rotation.ramp_time,
            problem.limit,
            *beam.model.gravity,
        ]
        forces = [x for ld in loads for x in (*ld.value, ld.ramp_time)] or [0.0]
        # the kernels' constant inputs, in the order of their signature
        constants = [name for name, *_ in beam.kernel.signature if name in beam.constants]
        arrays = {
            "constants": np.concatenate([np.ravel(beam.constants[k]) for k in constants]),
            "model": np.array(model, dtype=float),
            "forces": np.array(forces, dtype=float),
            "metric": np.ascontiguousarray(problem.metric, dtype=float),
            "mass0": np.ascontiguousarray(problem.mass, dtype=float),
        }
        config = {"elements": 0, "kl": problem.n - 1, "ku": problem.n - 1, "loads": len(loads)}
        # ANCF's layout entries: no per-element kernel inputs, time profiles or machines
        config.update(extras=0, profile_values=0, frames=0, **dict.fromkeys(MACHINE_CONFIG, 0))
        self.start(problem, options, library, config, arrays)

    def reason(self) -> str:
        code = self.library.layout["reasons"][int(self.stat("reason"))]
        if code == "deflection":
            return self.problem.deflection_reason(self.stat("fail_value"), self.stat("fail_rate"))
        return super().reason()


def run_c(
    problem: FloatingFrameProblem,
    options: DynamicOptions,
    progress: Callable[[float, float, int], None] | None = None,
) -> tuple[Trajectory, SolverStats, dict]:
    """The run on the C engine: (trajectory, statistics, the engine's entries of extra); the
    wall time counts the creation of the C stepper, as ANCF's run_segment_c does."""
    start_wall = clock.perf_counter()
    library = _library(problem, options)
    if isinstance(library, str):
        raise ValueError(f"engine 'c' cannot run this model: {library}")
    stepper = FloatingFrameCStepper(problem, options, library)
    trajectory, stats = run_chunks(stepper, options, progress, start_wall)
    return trajectory, stats, {"engine": "c", "engine_calls": stepper.calls}
