"""The Exudyn side of the work-precision benchmark: the same scenes as ObjectANCFCable2D models.

Exudyn (https://github.com/jgerstmayr/EXUDYN, ``pip install exudyn``) is a peer to compare
against, used only here in benchmarks/, never by the runtime. What its ANCFCable2D element
computes (from ``help(exudyn.itemInterface.ObjectANCFCable2D)`` of the installed package):

- axial force  N = EA (eps - eps0), eps = |r'| - 1 (engineering strain, r' = dr/dx with x the
  reference arc length), virtual work  int N d(eps) dx;
- bending moment  M = EI (kappa - kappa0), kappa the "material measure of curvature": the
  derivative of the tangent angle by the reference arc length, (r' x r'') / (r' . r');
- useReducedOrderIntegration = 0: Gauss order 9 (5 points) for the axial work, order 5
  (3 points) for the bending work; strainIsRelativeToReference = 0 with eps0 = kappa0 = 0 (the
  straight reference is stress free); consistent mass matrix rho A int S^T S dx;
- gravity as LoadMassProportional on a MarkerBodyMass of each element (rho A int S^T dx g).

That is our Formulation(axial="engineering", bending="reissner", quadrature="full"). The joints
differ in kind, not in physics: Exudyn keeps the constrained coordinates and adds Lagrange
multipliers (index-3 CoordinateConstraint), we eliminate the coordinates. A pin fixes x and y of
the first node (the slope stays free); a revolute joint ties x and y of the last node of one
beam to the first node of the next (each beam keeps its own slope there).
"""

from __future__ import annotations

import contextlib
import io
import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    import exudyn as exu
    from exudyn import itemInterface as items


@dataclass(frozen=True)
class CableBeam:
    """A straight beam of equal ANCF cable elements."""

    start: tuple[float, float]
    end: tuple[float, float]
    elements: int
    density: float
    youngs_modulus: float
    area: float
    second_moment: float


@dataclass(frozen=True)
class ExudynSettings:
    """Exudyn's generalized-alpha and Newton settings used for every run of the benchmark.

    The Newton test of Exudyn is on the residual (a force, N): it stops when the residual
    has dropped by relative_tolerance from its value at the start of the step (or is below
    absolute_tolerance). On a stiff beam (EA = 1.7e8 N) the round-off floor of the residual is
    above 1e-8 of a small initial residual, so the default relativeTolerance = 1e-8 stalls,
    Exudyn reports a failed step and silently halves the step (adaptiveStep); 1e-6 does not
    stall on any scene here and moves the tip by < 1e-7 m (see the report).
    """

    spectral_radius: float = 0.9
    relative_tolerance: float = 1e-6
    absolute_tolerance: float = 1e-6
    modified_newton: bool = True  # Exudyn's default for time integration
    max_iterations: int = 25  # Exudyn's default
    residual_mode: int = 0  # 0: residual test (Exudyn's default); 1: Newton increment test
    adaptive_step: bool = True  # Exudyn's default: a failed step is halved (and counted here)
    linear_solver: str = "EXUdense"  # Exudyn's default
    threads: int = 1

    def describe(self) -> str:
        return (
            f"generalizedAlpha spectralRadius={self.spectral_radius}, "
            f"newton.relativeTolerance={self.relative_tolerance:g}, "
            f"newton.absoluteTolerance={self.absolute_tolerance:g}, "
            f"newton.useModifiedNewton={self.modified_newton}, "
            f"newton.maxIterations={self.max_iterations}, newton.residualMode={self.residual_mode}, "
            f"adaptiveStep={self.adaptive_step}, "
            f"linearSolverType={self.linear_solver}, parallel.numberOfThreads={self.threads}, "
            "no solution file, one tip sensor stored internally"
        )


EXUDYN_DEFAULT_NEWTON = ExudynSettings(relative_tolerance=1e-8, absolute_tolerance=1e-10)


@dataclass
class ExudynModel:
    """An assembled Exudyn system with its tip sensor (the container must stay alive), and with
    `states`, a sensor pair (coordinates, their rates) per node and the pin's reaction sensor."""

    container: Any
    mbs: Any
    tip_sensor: int
    coordinates: int
    node_sensors: tuple[tuple[int, int], ...] = ()
    pin_sensors: tuple[int, ...] = ()


@dataclass
class ExudynRun:
    """Outcome of one SolveDynamic: wall time of the solve only, statistics and the tip."""

    wall: float
    ok: bool
    steps: int  # accepted steps (currentStepIndex - 1)
    nominal_steps: int
    newton_iterations: int
    jacobians: int
    time: np.ndarray
    tip: np.ndarray
    message: str = ""
    displacements: np.ndarray | None = None  # (samples, coordinates): q - q_reference
    rates: np.ndarray | None = None  # (samples, coordinates)
    pin_force: np.ndarray | None = None  # (samples, 2): the pin's constraint forces (N)


def version() -> str:
    """Exudyn's version string."""
    config = getattr(exu, "config", None)
    if config is not None and hasattr(config, "Version"):
        return str(config.Version())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return str(exu.GetVersionString())


def build(
    beams: tuple[CableBeam, ...],
    gravity: tuple[float, float],
    revolutes: tuple[tuple[int, int], ...] = (),
    *,
    initial_rates: np.ndarray | None = None,
    states: bool = False,
) -> ExudynModel:
    """Beams of ANCFCable2D elements; beam 0 pinned at its start; revolute (a, b) joins the
    end of beam a to the start of beam b; the tip sensor is the end of the last beam.
    initial_rates: (nodes, 4) initial [x', y', slope x', slope y'] of every node, beams in
    order (default: at rest). states: also store every node's coordinates and rates and the
    pin's reaction forces at the output times (for energies and pin forces)."""
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    ground = mbs.AddNode(items.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    ends: list[tuple[int, int]] = []
    for beam in beams:
        start, end = np.asarray(beam.start, float), np.asarray(beam.end, float)
        length = float(np.linalg.norm(end - start))
        tangent = (end - start) / length
        le = length / beam.elements
        first = sum(b.elements + 1 for b in beams[: len(ends)])
        nodes = [
            mbs.AddNode(
                items.NodePoint2DSlope1(
                    referenceCoordinates=[*(start + i * le * tangent), *tangent],
                    initialVelocities=[0.0] * 4
                    if initial_rates is None
                    else [float(v) for v in initial_rates[first + i]],
                )
            )
            for i in range(beam.elements + 1)
        ]
        for k in range(beam.elements):
            element = mbs.AddObject(
                items.ObjectANCFCable2D(
                    length=le,
                    massPerLength=beam.density * beam.area,
                    bendingStiffness=beam.youngs_modulus * beam.second_moment,
                    axialStiffness=beam.youngs_modulus * beam.area,
                    nodeNumbers=[nodes[k], nodes[k + 1]],
                    useReducedOrderIntegration=0,
                    strainIsRelativeToReference=0.0,
                )
            )
            marker = mbs.AddMarker(items.MarkerBodyMass(bodyNumber=element))
            mbs.AddLoad(items.LoadMassProportional(markerNumber=marker, loadVector=[*gravity, 0.0]))
        ends.append((nodes[0], nodes[-1]))

    def tie(node_a: int, node_b: int) -> list[int]:
        constraints = []
        for c in (0, 1):
            markers = [
                mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=n, coordinate=c))
                for n in (node_a, node_b)
            ]
            constraints.append(mbs.AddObject(items.CoordinateConstraint(markerNumbers=markers)))
        return constraints

    pin = tie(ground, ends[0][0])  # pin: x, y of the first node fixed, slope free
    for a, b in revolutes:
        tie(ends[a][1], ends[b][0])
    node_sensors, pin_sensors = [], []
    if states:

        def stored(**what: Any) -> int:
            return mbs.AddSensor(items.SensorNode(storeInternal=True, writeToFile=False, **what))

        for start, end in ends:
            for node in range(start, end + 1):
                node_sensors.append(
                    tuple(
                        stored(nodeNumber=node, outputVariableType=kind)
                        for kind in (
                            exu.OutputVariableType.Coordinates,
                            exu.OutputVariableType.Coordinates_t,
                        )
                    )
                )
        pin_sensors = [
            mbs.AddSensor(
                items.SensorObject(
                    objectNumber=c,
                    outputVariableType=exu.OutputVariableType.Force,
                    storeInternal=True,
                    writeToFile=False,
                )
            )
            for c in pin
        ]
    sensor = mbs.AddSensor(
        items.SensorNode(
            nodeNumber=ends[-1][1],
            outputVariableType=exu.OutputVariableType.Position,
            storeInternal=True,
            writeToFile=False,
        )
    )
    mbs.Assemble()
    coordinates = sum(4 * (b.elements + 1) for b in beams)
    return ExudynModel(container, mbs, sensor, coordinates, tuple(node_sensors), tuple(pin_sensors))


def simulation_settings(
    settings: ExudynSettings, time_step: float, end_time: float, output_interval: float
) -> Any:
    """exu.SimulationSettings for a fixed-step generalized-alpha run."""
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.solverType = exu.DynamicSolverType.GeneralizedAlpha
    ti.endTime = end_time
    ti.numberOfSteps = round(end_time / time_step)
    ti.adaptiveStep = settings.adaptive_step
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = settings.spectral_radius
    ti.generalizedAlpha.useNewmark = False
    ti.generalizedAlpha.useIndex2Constraints = False
    ti.newton.relativeTolerance = settings.relative_tolerance
    ti.newton.absoluteTolerance = settings.absolute_tolerance
    ti.newton.useModifiedNewton = settings.modified_newton
    ti.newton.maxIterations = settings.max_iterations
    ti.newton.residualMode = settings.residual_mode
    s.linearSolver.solverType = getattr(exu.LinearSolverType, settings.linear_solver)
    s.parallel.numberOfThreads = settings.threads
    s.solution.file.write = False
    s.solution.sensors.writePeriod = output_interval
    s.show.statistics = False
    s.show.computationTime = False
    return s


def solve(
    model: ExudynModel,
    settings: ExudynSettings,
    time_step: float,
    end_time: float,
    output_interval: float,
) -> ExudynRun:
    """One SolveDynamic; the wall time covers SolveDynamic only (the model is assembled)."""
    mbs = model.mbs
    s = simulation_settings(settings, time_step, end_time, output_interval)
    console = io.StringIO()
    ok, message = True, ""
    with contextlib.redirect_stdout(console):
        start = time.perf_counter()
        try:
            mbs.SolveDynamic(s, showHints=False, showCausingItems=False)
        except Exception as error:  # exu.SolverError and friends: a failed run is a result
            ok, message = False, f"{type(error).__name__}: {error}"
        wall = time.perf_counter() - start
    solver = mbs.sys["dynamicSolver"]
    it = solver.it
    data = np.asarray(mbs.GetSensorStoredData(model.tip_sensor))
    if data.ndim != 2 or len(data) == 0:
        data = np.zeros((0, 4))
    reached = float(it.currentTime)
    if ok and reached < end_time * (1 - 1e-9):
        ok, message = False, f"stopped at t = {reached:g} s"
    displacements = rates = pin_force = None
    if model.node_sensors:
        samples = len(data)

        def series(sensor: int) -> np.ndarray:
            values = np.asarray(mbs.GetSensorStoredData(sensor))
            return values[:samples, 1:] if values.ndim == 2 else np.zeros((samples, 0))

        displacements = np.hstack([series(a) for a, _ in model.node_sensors])
        rates = np.hstack([series(b) for _, b in model.node_sensors])
        pin_force = np.hstack([series(p)[:, :1] for p in model.pin_sensors])
    return ExudynRun(
        wall=wall,
        ok=ok,
        steps=int(it.currentStepIndex) - 1,
        nominal_steps=int(s.timeIntegration.numberOfSteps),
        newton_iterations=int(it.newtonStepsCount),
        jacobians=int(it.newtonJacobiCount),
        time=data[:, 0].copy(),
        tip=data[:, 1:3].copy(),
        message=message or console.getvalue().strip()[-300:],
        displacements=displacements,
        rates=rates,
        pin_force=pin_force,
    )
