"""Scene tables of machines: beam damping, [[masses]] (point masses and rigid bodies) and
[[motors]] (torques and servos on slope angles).

The readers take the scene's point and name readers (build.parse_point, build.read_name), so
that this module does not import build, which imports it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ...core.bodies import Body
from ...core.damping import Damping
from ...core.model import Model
from ...core.motors import Motor
from .errors import SceneError
from .profiles import read_profile
from .tables import Table, type_name


def read_damping(table: Table) -> Damping | None:
    """`damping = { axial = tau_a, bending = tau_b }` of a beam (s), or None."""
    if not table.has("damping"):
        return None
    section = table.table("damping", "beams.damping")
    return Damping(
        section.number("axial", 0.0, minimum=0.0, unit="s"),
        section.number("bending", 0.0, minimum=0.0, unit="s"),
    )


PointReader = Callable[[Any, Model, str, str], Any]
NameReader = Callable[[Table, set, str], str]


def read_masses(
    root: Table, model: Model, names: set[str], point: PointReader, read_name: NameReader
) -> None:
    """Every [[masses]] table, added to the model."""
    for table in root.tables("masses", "masses"):
        name = read_name(table, names, "mass")
        at = point(table.raw("at"), model, table.file, table.key("at"))
        try:
            body = Body(
                name,
                at,
                table.number("mass", positive=True, unit="kg"),
                table.number("inertia", 0.0, minimum=0.0, unit="kg m^2"),
                table.vector("offset", [0.0, 0.0], unit="m"),
            )
        except ValueError as error:
            raise SceneError(table.file, table.path, str(error)) from None
        model.add_body(body)


def read_motors(
    root: Table, model: Model, names: set[str], point: PointReader, read_name: NameReader
) -> None:
    """Every [[motors]] table, added to the model."""
    for table in root.tables("motors", "motors"):
        name = read_name(table, names, "motor")
        if table.has("at") == table.has("between"):
            raise table.error(
                "at",
                'give at = "<point>" (a motor on the ground) or between = ["<point>", "<point>"]',
            )
        base = None
        if table.has("between"):
            pair = table.raw("between")
            if not isinstance(pair, list) or len(pair) != 2:
                raise table.error(
                    "between", f"expected an array of two points, got {type_name(pair)}"
                )
            base, at = (
                point(p, model, table.file, table.key(f"between[{i}]")) for i, p in enumerate(pair)
            )
        else:
            at = point(table.raw("at"), model, table.file, table.key("at"))
        if table.has("torque") == table.has("angle"):
            raise table.error(
                "torque", "give torque = <profile> (N m) or angle = <profile> (rad, a servo)"
            )
        servo = table.has("angle")
        for key in ("stiffness", "damping"):
            if table.has(key) and not servo:
                raise table.error(key, "stiffness and damping belong to a servo (angle = ...)")
        try:
            motor = Motor(
                name,
                at,
                base,
                torque=read_profile(table, "torque"),
                angle=read_profile(table, "angle"),
                stiffness=table.number("stiffness", positive=True, unit="N m/rad")
                if servo
                else 0.0,
                damping=table.number("damping", 0.0, minimum=0.0, unit="N m s/rad")
                if servo
                else 0.0,
            )
        except ValueError as error:
            raise SceneError(table.file, table.path, str(error)) from None
        model.add_motor(motor)


def check_static(file: str, model: Model) -> None:
    """A static analysis takes every profile at its settled value: refuse one that never settles."""
    for i, load in enumerate(model.loads):
        try:
            load.static_factor()
        except ValueError as error:
            raise SceneError(file, f"loads[{i}].time", str(error)) from None
    for i, motor in enumerate(model.motors):
        try:
            motor.reference(None, 1.0)
        except ValueError as error:
            key = "angle" if motor.servo else "torque"
            raise SceneError(file, f"motors[{i}].{key}", str(error)) from None
