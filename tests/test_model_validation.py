"""Invalid models are rejected with ValueErrors that say what is wrong and where."""

from __future__ import annotations

import math

import pytest

from ancf_runtime import Beam, DynamicOptions, Joint, Load, Model, Point, Probe, Rotation, System
from benchmarks.cases import PAPER

GOOD = PAPER.params()


def beam(**overrides) -> Beam:
    args = {
        "name": "arm",
        "start": (0.0, 0.0),
        "end": (1.8, 0.0),
        "elements": 4,
        **GOOD,
        **overrides,
    }
    return Beam(**args)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"end": (0.0, 0.0)}, "zero length"),
        ({"elements": 0}, "elements must be a whole number in 1..10000"),
        ({"elements": 2.5}, "elements must be a whole number"),
        ({"elements": True}, "elements must be a whole number"),
        ({"youngs_modulus": 0.0}, "youngs_modulus must be positive"),
        ({"youngs_modulus": -1.0}, "youngs_modulus must be positive"),
        ({"area": -1e-3}, "area must be positive"),
        ({"second_moment": 0.0}, "second_moment must be positive"),
        ({"density": 0.0}, "density must be positive"),
        ({"density": math.nan}, "density must be a finite number"),
        ({"youngs_modulus": math.inf}, "youngs_modulus must be a finite number"),
        ({"start": (0.0,)}, "start must be a pair"),
        ({"name": ""}, "non-empty name"),
    ],
)
def test_bad_beams(overrides, message) -> None:
    with pytest.raises(ValueError, match=message) as error:
        beam(**overrides)
    if overrides.get("name", "arm"):
        assert "arm" in str(error.value) or "name" in str(error.value)


def test_joint_naming_a_missing_beam() -> None:
    model = Model()
    model.add_beam(beam())
    with pytest.raises(ValueError, match=r"no beam named 'arn' \(beams: arm\)"):
        model.add_joint(Joint("pin", Point("arn", 0.0)))


def test_point_off_the_beam() -> None:
    model = Model()
    arm = model.add_beam(beam())
    with pytest.raises(ValueError, match=r"off beam 'arm'; arc length must be in \[0, 1.8\] m"):
        model.add_joint(Joint("pin", arm.at(2.0)))
    with pytest.raises(ValueError, match="off beam"):
        model.add_load(Load("force", arm.at(-0.1), (0.0, 1.0)))


def test_model_without_beams_and_duplicate_names() -> None:
    with pytest.raises(ValueError, match="no beams"):
        System(Model())
    model = Model()
    model.add_beam(beam())
    with pytest.raises(ValueError, match="duplicate beam name 'arm'"):
        model.add_beam(beam())


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda a: Joint("hinge", a.start_point),
            "unknown joint type 'hinge'; allowed: pin, clamp, revolute, weld",
        ),
        (lambda a: Joint("revolute", a.start_point), "revolute joint connects two points"),
        (lambda a: Joint("pin", a.start_point, a.end_point), "takes no second point"),
        (lambda a: Joint("pin", a.start_point, rotation=Rotation("constant", 1.0)), "only a clamp"),
        (lambda a: Rotation("wobble", 1.0), "unknown rotation profile 'wobble'"),
        (lambda a: Rotation("spin-up", 1.0, 0.0), "ramp_time"),
        (lambda a: Load("torque", a.end_point, 1.0), "unknown load type 'torque'"),
        (lambda a: Load("force", a.end_point, 1.0), "must be a pair"),
        (lambda a: Load("moment", a.end_point, (1.0, 2.0)), "value is a number"),
        (
            lambda a: Load("force", a.end_point, (0.0, 1.0), ramp_time=-1.0),
            "ramp_time must be >= 0",
        ),
        (lambda a: Probe("p", "speed", a.end_point), "unknown type 'speed'"),
        (
            lambda a: Probe("p", "position", a.end_point, frame=a.start_point),
            "only a deflection probe",
        ),
    ],
)
def test_bad_joints_loads_and_probes(make, message) -> None:
    arm = beam()
    with pytest.raises(ValueError, match=message):
        make(arm)


def test_joint_between_points_that_do_not_meet() -> None:
    model = Model()
    a = model.add_beam(beam())
    b = model.add_beam(beam(name="other", start=(0.0, 1.0), end=(1.0, 1.0)))
    model.add_joint(Joint("revolute", a.end_point, b.start_point))
    with pytest.raises(ValueError, match="apart in the reference shape"):
        System(model)


def test_redundant_joint_is_named() -> None:
    model = Model()
    a = model.add_beam(beam())
    model.add_joint(Joint("pin", a.start_point))
    model.add_joint(Joint("pin", a.start_point))
    with pytest.raises(ValueError, match=r"joint 1 \(pin at arm@0\) repeats a constraint"):
        System(model)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"integrator": "euler"}, "unknown integrator 'euler'"),
        ({"time_step": 0.0}, "time_step must be a positive number"),
        ({"time_step": math.nan}, "time_step must be a positive number"),
        ({"end_time": -1.0}, "end_time must be a number >= 0"),
        ({"spectral_radius": 1.5}, r"spectral_radius must be a number in \[0, 1\]"),
        ({"every": 0}, "every must be a whole number >= 1"),
        ({"newton": "quasi"}, "unknown newton mode 'quasi'"),
    ],
)
def test_bad_dynamic_options(options, message) -> None:
    with pytest.raises(ValueError, match=message):
        DynamicOptions(**options)


def test_limits_are_the_same_in_python_as_in_scenes() -> None:
    """What a scene refuses, the API refuses before anything is built."""
    with pytest.raises(ValueError, match=r"elements must be a whole number in 1\.\.10000"):
        Beam("arm", (0, 0), (1, 0), 10**9, 1000.0, 1e9, 1e-3, 1e-8)
    with pytest.raises(ValueError, match=r"length 1\.4e\+308 m is above 1e\+06 m"):
        Beam("arm", (0, 0), (1.4e308, 0), 4, 1000.0, 1e9, 1e-3, 1e-8)
    with pytest.raises(ValueError, match=r"is 100 characters long; at most 64"):
        Beam("a" * 100, (0, 0), (1, 0), 4, 1000.0, 1e9, 1e-3, 1e-8)
    with pytest.raises(ValueError, match="must have 1 to 64 characters"):
        Probe("p" * 65, "position", Point("arm", 0.0))


def test_duplicate_probe_names_are_refused_before_the_run() -> None:
    model = Model()
    arm = model.add_beam(Beam("arm", (0, 0), (1, 0), 2, 1000.0, 1e9, 1e-3, 1e-8))
    model.add_joint(Joint("clamp", arm.start_point))
    probes = (Probe("tip", "position", arm.end_point), Probe("tip", "slope_angle", arm.end_point))
    from ancf_runtime import run_dynamic, run_static

    for run in (
        lambda: run_static(System(model), probes=probes),
        lambda: run_dynamic(System(model), DynamicOptions(end_time=0.01), probes),
    ):
        with pytest.raises(ValueError, match="duplicate probe name 'tip'"):
            run()
