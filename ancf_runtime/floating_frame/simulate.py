"""Floating-frame (hybrid coordinate) beam: a rigid frame rotation plus n elastic modes.

The beam's root is pinned or clamped to the ground (a clamp may be driven by a prescribed
rotation). The beam is discretized by Hermite cubic elements (the generated
``element_<variant>`` kernels give their exact invariant matrices), reduced to its n lowest
elastic modes (mass-normalized) and integrated in x = [theta, q_1..q_n] with the generated
``modal_<n>`` kernels (mass matrix M(q), right-hand side, energies, Jacobians). A clamp uses
clamped-free modes in the tangent frame of the root (theta prescribed); a pin uses pinned-free
modes in the mean-axis frame, in which they decouple from the rotation (see reduce_beam).

Two variants (see codegen/floating_frame.py): ``linear`` (the classical hybrid model, which
softens under spin and diverges above its critical speed, the first frequency of its modes)
and ``stiffened`` (geometric stiffening from the foreshortening, Kane, Ryan & Banerjee 1987).

    result = simulate(model, "arm", modes=3, stiffening=True, options=DynamicOptions(end_time=2))

The result is a :class:`~.results.Result` whose ``system`` is an ANCF :class:`~.system.System`
of the same beam on the FE mesh: the states are mapped to absolute nodal coordinates
[r, r'] (``absolute_node_<variant>`` kernels), so probes, plots and output files work as for
ANCF; the energies are the floating-frame model's own. A divergence of the model (the
linear model above its critical speed) ends the run with status "failed" and a message.

The time loop is the one integration core: the model is a
:class:`~.problem.FloatingFrameProblem`, run by the C engine where a compiler exists
(generalized-alpha, energy-conserving, rk4; :mod:`.cstepper`) and by the Python driver
(:func:`~ancf_runtime.solvers.dynamics.driver.integrate`) otherwise, as ANCF models are.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..core.model import Model
from ..core.probes import Probe
from ..core.results import Result, SolverStats, build_result
from ..solvers.dynamics.driver import Trajectory, integrate
from ..solvers.settings import DynamicOptions
from .beam import FloatingFrameBeam
from .constants import INTEGRATORS, VALIDITY
from .problem import FloatingFrameProblem
from .reduction import check_supported, kernel_module


# --------------------------------------------------------------------------- the samples
@dataclass(frozen=True)
class SpinHistory:
    """What the stored samples say about the spin rate and the deflection of a run."""

    max_deflection: float
    first_supercritical: float | None  # first sample above the critical speed
    supercritical_since: float | None  # start of the supercritical stretch at the end

    @classmethod
    def of(cls, beam: FloatingFrameBeam, times: np.ndarray, xs: np.ndarray, vs: np.ndarray):
        deflection = np.abs(xs[:, 1:] @ beam.modal.tip_modes)
        above = np.abs(vs[:, 0]) > beam.critical_speed
        first = float(times[np.argmax(above)]) if above.any() else None
        since = None
        if above[-1]:
            below = np.flatnonzero(~above)
            since = float(times[below[-1] + 1 if len(below) else 0])
        return cls(float(deflection.max(initial=0.0)), first, since)

    def explain(self, beam: FloatingFrameBeam) -> str:
        """Why a linear model diverges: the spin rate passed its critical speed."""
        if self.first_supercritical is None:
            return ""
        return (
            f" The spin rate exceeded the critical speed {beam.critical_speed:.4g} rad/s "
            f"(the first {beam.mode_set} frequency) of the {beam.variant} model at "
            f"t = {self.first_supercritical:.4g} s: without geometric stiffening the "
            "centrifugal softening makes K - theta'^2 M indefinite. Use stiffening = true, or ANCF."
        )


# --------------------------------------------------------------------------- the run
def integrate_problem(
    problem: FloatingFrameProblem,
    options: DynamicOptions,
    progress: Callable[[float, float, int], None] | None = None,
) -> tuple[Trajectory, SolverStats, dict]:
    """The run on the C engine when it can take it (options.engine auto or c), else in the
    Python loop; (trajectory, statistics, the engine's entries of Result.extra)."""
    extra: dict = {"engine": "python"}
    if options.engine != "python":
        from . import cstepper

        fallback = cstepper.unsupported_reason(problem, options)
        if not fallback:
            return cstepper.run_c(problem, options, progress)
        if options.engine == "c":
            raise ValueError(f"engine 'c' cannot run this model: {fallback}")
        extra["engine_fallback"] = fallback
    stats = SolverStats()
    trajectory = integrate(problem, options, stats, progress)
    return trajectory, stats, extra


def simulate(
    model: Model,
    beam_name: str | None = None,
    *,
    modes: int = 3,
    stiffening: bool = False,
    options: DynamicOptions | None = None,
    probes: tuple[Probe, ...] = (),
    fe_elements: int | None = None,
    backend: str = "auto",
    divergence_limit: float = 1.0,
    progress: Callable[[float, float, int], None] | None = None,
) -> Result:
    """Integrate the floating-frame model of the model's beam; failures return a failed Result.

    options: the integrator (energy-conserving, generalized-alpha, rk4, adaptive-explicit or
    radau) and every setting of the dynamics core (time_step, end_time, adaptive,
    error_tolerance, tolerance, spectral_radius, max_iterations, every, max_step_cuts, the
    bounds, engine). The run stops with status "failed" when the tip deflection exceeds
    divergence_limit x the beam length, and a driven (clamped) linear model that ends above
    its critical speed is failed too.
    """
    options = options or DynamicOptions()
    if options.integrator not in INTEGRATORS:
        raise ValueError(
            f"the floating-frame model integrates with {', '.join(INTEGRATORS)}; "
            f"got {options.integrator!r}"
        )
    if not (math.isfinite(divergence_limit) and divergence_limit > 0):
        raise ValueError(f"divergence_limit must be a positive number, got {divergence_limit}")
    check_supported(model, beam_name, probes)
    beam = FloatingFrameBeam(model, beam_name, modes, stiffening, fe_elements, backend)
    problem = FloatingFrameProblem(beam, divergence_limit)
    trajectory, stats, engine = integrate_problem(problem, options, progress)
    times = np.array(trajectory.times)
    states = [
        beam.full_state(t, q, v)
        for t, q, v in zip(trajectory.times, trajectory.q, trajectory.v, strict=True)
    ]
    xs = np.array([x for x, _ in states]).reshape(len(times), beam.m)
    vs = np.array([v for _, v in states]).reshape(len(times), beam.m)
    history = SpinHistory.of(beam, times, xs, vs)
    status, message = trajectory.status, trajectory.message
    if status == "ok" and beam.driven and history.supercritical_since is not None:
        status = "failed"
        message = (
            f"the {beam.variant} floating-frame model ends above its critical speed "
            f"{beam.critical_speed:.4g} rad/s (since t = {history.supercritical_since:.4g} s): "
            "its deflection grows without bound, so the result is not physical."
        )
    if status == "failed" and beam.variant == "linear":
        message += history.explain(beam)
    notes = [trajectory.note] if trajectory.note else []
    if history.max_deflection > VALIDITY * beam.beam.length:
        notes.append(
            f"the tip deflection in the frame reached {history.max_deflection:.3g} m, "
            f"{100 * history.max_deflection / beam.beam.length:.0f} % of the beam length: the "
            "floating-frame models assume small deformation (ANCF does not)"
        )
    extra = {
        **beam.describe(),
        **engine,
        "integrator": options.integrator,
        "max_deflection": history.max_deflection,
        "first_supercritical_time": history.first_supercritical,
        **({"note": "; ".join(notes)} if notes else {}),
        "modal_state": xs,
        "modal_rate": vs,
    }
    work = np.array(trajectory.work)
    return _result(beam, options, probes, stats, times, xs, vs, work, status, message, extra)


def _absolute_coordinates(beam: FloatingFrameBeam, xs: np.ndarray, vs: np.ndarray):
    """ANCF nodal coordinates [r, r'] (and rates) of the FE nodes for every sample."""
    samples, nodes = len(xs), beam.fe_elements + 1
    shapes = beam.modal.shapes
    field, field_rate = xs[:, 1:] @ shapes.T, vs[:, 1:] @ shapes.T  # (samples, 2 nodes)
    local = np.stack([field[:, 2 * e : 2 * e + 4] for e in range(beam.fe_elements)], axis=1)
    local_rate = np.stack(
        [field_rate[:, 2 * e : 2 * e + 4] for e in range(beam.fe_elements)], axis=1
    )
    matrices = beam.modal.element_foreshortening
    du = -0.5 * np.einsum("sei,eij,sej->se", local, matrices, local)
    du_rate = -np.einsum("sei,eij,sej->se", local, matrices, local_rate)
    u = np.c_[np.zeros(samples), np.cumsum(du, axis=1)]
    u_rate = np.c_[np.zeros(samples), np.cumsum(du_rate, axis=1)]
    arc = np.linspace(0.0, beam.beam.length, nodes)
    frame = np.c_[
        np.cos(xs[:, 0]), np.sin(xs[:, 0]), vs[:, 0], np.tile(beam.beam.start, (samples, 1))
    ]
    rows = samples * nodes
    node = np.stack([np.tile(arc, (samples, 1)), u, field[:, 0::2], field[:, 1::2]], axis=-1)
    node_rate = np.stack([u_rate, field_rate[:, 0::2], field_rate[:, 1::2]], axis=-1)
    coordinates, rates = np.zeros((rows, 4)), np.zeros((rows, 4))
    kernel_module(beam.backend).kernels[f"absolute_node_{beam.variant}"](
        np.ascontiguousarray(np.repeat(frame, nodes, axis=0)),
        np.ascontiguousarray(node.reshape(rows, 4)),
        np.ascontiguousarray(node_rate.reshape(rows, 3)),
        coordinates,
        rates,
    )
    return coordinates.reshape(samples, 4 * nodes), rates.reshape(samples, 4 * nodes)


def ancf_system(beam: FloatingFrameBeam):
    """The ANCF System of the beam on the FE mesh: the frame of the absolute coordinates."""
    from ..core.system import System

    mesh = dataclasses.replace(beam.beam, elements=beam.fe_elements)
    model = dataclasses.replace(beam.model, beams=[mesh])
    return System(model, beam.backend)


def _result(beam, options, probes, stats, times, xs, vs, work, status, message, extra) -> Result:
    """The Result on the FE mesh's ANCF system, with the model's own energies; work: of the
    tip forces, summed step by step by the driver."""
    system = ancf_system(beam)
    q, qd = _absolute_coordinates(beam, xs, vs)
    out = beam.evaluate_samples(times, xs, vs)
    result = build_result(
        "dynamic",
        system,
        times,
        q,
        qd,
        stats,
        probes=probes,
        external_work=work,
        with_reactions=False,
        status=status,
        message=message,
        method=f"floating-frame {beam.variant} ({options.integrator})",
        extra=extra,
    )
    kinetic, elastic, gravity = out["energy"].T
    result.energy = {
        "kinetic": kinetic,
        "axial": np.zeros(len(times)),  # inextensible centre line
        "bending": elastic,
        "gravity": gravity,
        "external": work,
        "total": kinetic + elastic + gravity - work,
    }
    return result
