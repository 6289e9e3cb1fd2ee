"""The floating frame has no stepper of its own: its Python loop is the shared driver with the
registry's steppers, and its C engine is the shared C driver and integrators around a model
header that holds only the model.

The structural checks name what would be duplicated; the run checks compare numbers: a
floating-frame run equals, to the last bit, the driver's run of the same problem.
"""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import numpy as np
import pytest
from test_floating_frame import pendulum, tip_deflection

from ancf_runtime import DynamicOptions
from ancf_runtime import floating_frame as ff
from ancf_runtime.core.results import SolverStats
from ancf_runtime.floating_frame import cstepper
from ancf_runtime.floating_frame.problem import FloatingFrameProblem
from ancf_runtime.solvers.cengine.binding import CStepper
from ancf_runtime.solvers.cengine.library import CENGINE_DIR
from ancf_runtime.solvers.dynamics import driver
from ancf_runtime.solvers.dynamics.registry import stepper_class
from ancf_runtime.solvers.dynamics.stepper import Stepper

simulate_module = importlib.import_module("ancf_runtime.floating_frame.simulate")
FLOATING_FRAME = Path(ff.__file__).resolve().parent
#: The C engine's model-independent headers: the driver, the integrators, the entry points.
ENGINE_HEADERS = ("integrators.h", "stepper_driver.h", "stepper_engine.h")
MODEL_HEADERS = ("stepper_model.h", "floating_frame_model.h")  # ANCF's, the floating frame's
_DEFINITION = re.compile(r"^(?:static\s+)?[A-Za-z_][\w\s\*]*?\b(\w+)\(", re.M)


def c_functions(header: str) -> set[str]:
    """Names of the functions a C engine header defines (or declares) at file level."""
    text = (CENGINE_DIR / header).read_text()
    return {name for name in _DEFINITION.findall(text) if name not in ("if", "for", "while")}


def test_the_floating_frame_package_defines_no_stepper_and_no_time_loop() -> None:
    """No Stepper subclass, no attempt() and no while loop in ancf_runtime/floating_frame;
    its C stepper class adds only its arrays (__init__) and its own rejection's wording."""
    for path in FLOATING_FRAME.glob("*.py"):
        tree = ast.parse(path.read_text())
        loops = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.While)]
        assert not loops, f"{path.name}: while loops at lines {loops}"
        methods = [n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]
        assert not {"attempt", "step", "newton", "initialize"} & set(methods), path.name
    assert not [c for c in Stepper.__subclasses__() if c.__module__.startswith(ff.__name__)]
    own = set(vars(cstepper.FloatingFrameCStepper)) - {"__module__", "__doc__", "__qualname__"}
    assert own - {"__firstlineno__", "__static_attributes__"} == {"__init__", "reason"}
    assert issubclass(cstepper.FloatingFrameCStepper, CStepper)


def test_the_c_model_headers_hold_no_engine_function_and_the_same_interface() -> None:
    """Each engine function is defined in one header only; the two model headers define none
    of them, read no integrator or controller parameter, and define the same model_* entry
    points (the interface the shared driver and integrators call)."""
    engine = {h: c_functions(h) for h in ENGINE_HEADERS}
    names = [n for functions in engine.values() for n in functions]
    assert len(names) == len(set(names)), "an engine function is defined twice"
    assert {"newton", "alpha_attempt", "midpoint_attempt", "rk4_attempt", "stepper_run"} <= set(
        names
    )
    interfaces = []
    for header in MODEL_HEADERS:
        functions = c_functions(header)
        assert not functions & set(names), f"{header} defines {functions & set(names)}"
        assert not re.findall(r"\bPARAM_(?!STRETCH_LIMIT)\w+", (CENGINE_DIR / header).read_text())
        interfaces.append({n for n in functions if n.startswith("model_")})
    assert interfaces[0] == interfaces[1] and len(interfaces[0]) >= 10
    for core in ("stepper_core.h", "floating_frame_core.h"):
        assert '#include "stepper_engine.h"' in (CENGINE_DIR / core).read_text()


@pytest.mark.parametrize(
    ("integrator", "time_step", "end_time"),
    [
        ("generalized-alpha", 1e-3, 0.2),
        ("energy-conserving", 1e-3, 0.2),
        ("rk4", 1e-4, 0.05),
        ("adaptive-explicit", 1e-3, 0.05),
        ("radau", 1e-3, 0.05),
    ],
)
def test_the_python_loop_is_the_shared_driver_with_the_registrys_stepper(
    monkeypatch, integrator, time_step, end_time
) -> None:
    """simulate(engine="python") calls driver.integrate once, on a FloatingFrameProblem, with
    the registry's stepper of the integrator; its samples equal those of driver.integrate run
    by hand on the same problem, to the last bit, and its early swing is the rigid pendulum's
    (measured within 0.05 %)."""
    model, arm = pendulum()
    options = DynamicOptions(
        integrator=integrator, time_step=time_step, end_time=end_time, engine="python"
    )
    calls, classes = [], []

    def spy_integrate(problem, *args, **kwargs):
        calls.append(type(problem))
        return driver.integrate(problem, *args, **kwargs)

    def spy_class(name):
        classes.append(stepper_class(name))
        return classes[-1]

    monkeypatch.setattr(simulate_module, "integrate", spy_integrate)
    monkeypatch.setattr(driver, "stepper_class", spy_class)
    result = ff.simulate(
        model, modes=2, stiffening=True, options=options, probes=tip_deflection(arm)
    )
    assert result.ok and result.extra["engine"] == "python"
    assert calls == [FloatingFrameProblem] and classes == [stepper_class(integrator)]
    assert classes[0].__module__.startswith("ancf_runtime.solvers.dynamics.")

    problem = FloatingFrameProblem(ff.FloatingFrameBeam(model, modes=2, stiffening=True))
    by_hand = driver.integrate(problem, options, SolverStats())
    samples = zip(by_hand.times, by_hand.q, by_hand.v, strict=True)
    states = [problem.beam.full_state(*sample) for sample in samples]
    assert np.array_equal(result.t, np.asarray(by_hand.times))
    assert np.array_equal(result.extra["modal_state"], np.array([x for x, _ in states]))
    assert np.array_equal(result.extra["modal_rate"], np.array([v for _, v in states]))
    # and it is the pendulum: released from horizontal, theta = -(3 g / 2 L) t^2 / 2 at first
    rigid = 0.75 * 9.81 / arm.length * end_time**2
    assert result.extra["modal_state"][-1, 0] == pytest.approx(-rigid, rel=2e-3)
