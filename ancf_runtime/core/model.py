"""The model a user builds: beams, joints, loads, gravity and the element formulation.

Plain frozen dataclasses with validation. Scene files and Python users build the same objects:

    model = Model(gravity=(0.0, -9.81))
    arm = model.add_beam(Beam("arm", (0, 0), (1.8, 0), elements=4, density=2766.67,
                              youngs_modulus=68.95e9, area=0.0025, second_moment=1.3e-9))
    model.add_joint(Joint("pin", arm.start_point))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..kernels import curved_bending, model_options
from .damping import Damping
from .errors import ModelError
from .profiles import Profile, Ramp, as_profile
from .reference_shape import Arc, ArcGeometry

# The element options come from the generated manifest, so the generator stays their one source.
_OPTIONS = model_options()
AXIAL_MODELS = tuple(_OPTIONS["axial"])
BENDING_MODELS = tuple(_OPTIONS["bending"])
QUADRATURES = tuple(_OPTIONS["quadrature"])
CURVED_BENDING = curved_bending()  # the bending models of curved beams
N_DOF = 8  # coordinates of an element: [r, r'] at both ends
MAX_ELEMENTS = 10_000  # per beam: a sanity limit against typos such as elements = 40000000
MAX_NAME_LENGTH = 64  # beam and probe names become file names (probe_<name>.csv)
MAX_LENGTH = 1e6  # m: a beam longer than 1000 km is a typo, and its floats lose the element scale
JOINT_TYPES = ("pin", "clamp", "revolute", "weld", "slider")
LOAD_TYPES = ("force", "moment", "follower", "distributed")
LOAD_FRAMES = ("global", "local")  # of a distributed load's components
ROTATION_PROFILES = ("constant", "spin-up")


def _finite(value: float, what: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{what} must be a finite number, got {value}")
    return value


def _positive(value: float, what: str) -> float:
    value = _finite(value, what)
    if value <= 0:
        raise ValueError(f"{what} must be positive, got {value}")
    return value


def _vector(value, what: str) -> tuple[float, float]:
    try:
        x, y = value
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a pair [x, y], got {value!r}") from None
    return (_finite(x, f"{what}[0]"), _finite(y, f"{what}[1]"))


def _parameters(values, where: str) -> tuple[tuple[str, float], ...]:
    """{name: value} or (name, value) pairs as sorted pairs of finite numbers."""
    pairs = dict(values)
    for name in pairs:
        if not isinstance(name, str) or not name:
            raise ValueError(f"{where}: parameter names are non-empty strings, got {name!r}")
    return tuple((k, _finite(pairs[k], f"{where}: parameter {k!r}")) for k in sorted(pairs))


@dataclass(frozen=True)
class Formulation:
    """Element model choice: the key of a generated kernel module."""

    axial: str = "green-lagrange"
    bending: str = "exact"
    quadrature: str = "full"
    #: A user formulation (docs/formulations.md): the path of its Python file, whose energies
    #: replace axial and bending; its kernels are generated on first use.
    file: str | None = None

    def __post_init__(self) -> None:
        if self.file is not None:
            object.__setattr__(self, "file", str(Path(self.file).resolve()))
        for value, allowed, key in (
            (self.axial, AXIAL_MODELS, "axial"),
            (self.bending, BENDING_MODELS, "bending"),
            (self.quadrature, QUADRATURES, "quadrature"),
        ):
            if value not in allowed:
                raise ValueError(f"unknown {key} model {value!r}; allowed: {', '.join(allowed)}")

    def describe(self) -> str:
        if self.file is not None:
            return f"user formulation {Path(self.file).name} ({self.quadrature} quadrature)"
        return f"{self.axial} + {self.bending} ({self.quadrature} quadrature)"


@dataclass(frozen=True)
class Point:
    """A point of a beam at arc length s (m) from its start, in the reference configuration."""

    beam: str
    arc_length: float

    def __str__(self) -> str:
        return f"{self.beam}@{self.arc_length:g}"


@dataclass(frozen=True)
class Beam:
    """A stress-free beam from `start` to `end`, split into equal elements: straight, or along
    the circular `arc` (Arc(radius=R) or Arc(through=(x, y))), which is then its stress-free
    shape (strain and curvature are measured from it)."""

    name: str
    start: tuple[float, float]
    end: tuple[float, float]
    elements: int
    density: float
    youngs_modulus: float
    area: float
    second_moment: float
    formulation: Formulation | None = None  # None: the model's formulation
    damping: Damping | None = None  # Kelvin-Voigt retardation times (core.damping)
    #: The parameters of a user formulation, {name: value} (stored as sorted (name, value) pairs).
    parameters: tuple[tuple[str, float], ...] = ()
    arc: Arc | None = None  # None: straight
    _geometry: ArcGeometry | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("a beam needs a non-empty name")
        if len(self.name) > MAX_NAME_LENGTH:
            raise ValueError(
                f"beam name {self.name[:20]!r}... is {len(self.name)} characters long; "
                f"at most {MAX_NAME_LENGTH}"
            )
        where = f"beam {self.name!r}"
        object.__setattr__(self, "parameters", _parameters(self.parameters, where))
        object.__setattr__(self, "start", _vector(self.start, f"{where}: start"))
        object.__setattr__(self, "end", _vector(self.end, f"{where}: end"))
        if self.arc is not None:
            if not isinstance(self.arc, Arc):
                raise ModelError(
                    f"{where}: arc must be an Arc(radius=...) or Arc(through=...), got {self.arc!r}",
                    ("beams", str(self.name), "arc"),
                )
            try:
                geometry = self.arc.resolve(self.start, self.end)
            except ValueError as error:
                raise ModelError(
                    f"{where}: arc: {error}", ("beams", str(self.name), "arc")
                ) from None
            object.__setattr__(self, "_geometry", geometry)
        if (
            isinstance(self.elements, bool)
            or not isinstance(self.elements, (int, np.integer))
            or not 1 <= self.elements <= MAX_ELEMENTS
        ):
            raise ValueError(
                f"{where}: elements must be a whole number in 1..{MAX_ELEMENTS}, "
                f"got {self.elements!r}"
            )
        for key in ("density", "youngs_modulus", "area", "second_moment"):
            object.__setattr__(self, key, _positive(getattr(self, key), f"{where}: {key}"))
        if self.length <= 0:
            raise ValueError(f"{where}: start and end coincide (zero length)")
        if not self.length <= MAX_LENGTH:
            raise ValueError(f"{where}: length {self.length:g} m is above {MAX_LENGTH:g} m")
        if self.damping is not None and not isinstance(self.damping, Damping):
            raise ValueError(
                f"{where}: damping is Damping(axial=..., bending=...) (retardation times in s), got {self.damping!r}"
            )

    @property
    def length(self) -> float:
        """Length of the reference shape (m): the arc length of a curved beam."""
        if self._geometry is not None:
            return self._geometry.length
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def curved(self) -> bool:
        return self._geometry is not None

    @property
    def geometry(self) -> ArcGeometry | None:
        """The resolved arc of a curved beam (centre, radius, angles); None when straight."""
        return self._geometry

    def position_at(self, arc_length: float) -> np.ndarray:
        """Reference position of the point at arc length s (m)."""
        if self._geometry is not None:
            return self._geometry.position_at(arc_length)
        return np.asarray(self.start) + arc_length * self.direction

    def tangent_at(self, arc_length: float) -> np.ndarray:
        """Unit tangent of the reference shape at arc length s."""
        if self._geometry is not None:
            return self._geometry.tangent_at(arc_length)
        return self.direction

    def angle_at(self, arc_length: float) -> float:
        """Angle of the reference tangent at arc length s (rad)."""
        if self._geometry is not None:
            t = self._geometry.tangent_at(arc_length)
            return math.atan2(t[1], t[0])
        return self.angle

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from start to end (the tangent of a straight beam)."""
        return (np.asarray(self.end) - np.asarray(self.start)) / self.length

    @property
    def angle(self) -> float:
        return math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])

    def reference_nodes(self) -> np.ndarray:
        """The stress-free nodal coordinates [r, r'] of the beam's elements + 1 equal nodes
        (elements + 1, 4): on a curved beam the nodes sit on the arc and the slopes are its
        unit tangents (s is the arc length)."""
        s = self.length / self.elements * np.arange(self.elements + 1)
        if self._geometry is not None:
            return np.c_[self.position_at(s), self.tangent_at(s)]
        d = self.direction
        return np.c_[np.asarray(self.start) + s[:, None] * d, np.tile(d, (len(s), 1))]

    @property
    def start_point(self) -> Point:
        return Point(self.name, 0.0)

    @property
    def end_point(self) -> Point:
        return Point(self.name, self.length)

    def at(self, arc_length: float) -> Point:
        return Point(self.name, float(arc_length))


@dataclass(frozen=True)
class Rotation(Profile):
    """Prescribed rotation theta(t) of a clamp (rad), relative to its reference angle.

    `constant`: theta = w t. `spin-up` (Kane, Ryan & Banerjee 1987):
    theta = (w/T)[t^2/2 + (T/2pi)^2 (cos(2 pi t/T) - 1)] for t < T, then w (t - T/2).
    """

    profile: str
    angular_velocity: float
    ramp_time: float = 0.0

    def __post_init__(self) -> None:
        if self.profile not in ROTATION_PROFILES:
            raise ValueError(
                f"unknown rotation profile {self.profile!r}; allowed: {', '.join(ROTATION_PROFILES)}"
            )
        _finite(self.angular_velocity, "rotation angular_velocity")
        if self.profile == "spin-up":
            _positive(self.ramp_time, "rotation ramp_time (spin-up)")

    def angle(self, t: float) -> tuple[float, float, float]:
        """(theta, dtheta/dt, d2theta/dt2) at time t."""
        w, T = self.angular_velocity, self.ramp_time
        if self.profile == "constant" or t >= T:
            offset = 0.0 if self.profile == "constant" else T / 2
            return w * (t - offset), w, 0.0
        c = 2 * math.pi / T
        theta = (w / T) * (t * t / 2 + (math.cos(c * t) - 1) / c**2)
        rate = (w / T) * (t - math.sin(c * t) / c)
        acceleration = (w / T) * (1 - math.cos(c * t))
        return theta, rate, acceleration

    def evaluate(self, t: float) -> tuple[float, float, float]:
        return self.angle(t)

    @property
    def kind(self) -> str:
        return self.profile


@dataclass(frozen=True)
class Joint:
    """A linear joint. `pin` and `clamp` fix a beam point to the ground; `revolute` and
    `weld` connect two beam points (position; weld also the slope, at its reference angle);
    `slider` keeps a point on the line through its reference position along `direction`.
    A clamp's `rotation` (a Rotation, any time profile or a callable of t) turns its slope; it
    must sit at a node. A driven clamp holds the direction of the slope, and the root stretches
    as at a plain clamp; `stretch = False` prescribes the whole slope r' = R(theta(t)) t0 instead.
    name: labels its reactions (default: joint<i>, i its index in the model)."""

    type: str
    at: Point
    other: Point | None = None
    rotation: Profile | None = None
    direction: tuple[float, float] | None = None  # slider only: the line's direction
    name: str | None = None
    stretch: bool = True  # driven clamp only: False holds the root's stretch |r'| at 1

    def __post_init__(self) -> None:
        if self.type not in JOINT_TYPES:
            raise ValueError(f"unknown joint type {self.type!r}; allowed: {', '.join(JOINT_TYPES)}")
        for point in (self.at, self.other):
            if point is not None and not isinstance(point, Point):
                raise ValueError(
                    f"{self.type} joint: points are Point(beam, arc_length) (e.g. beam.start_point), got {point!r}"
                )
        two_point = self.type in ("revolute", "weld")
        if two_point and self.other is None:
            raise ValueError(f"a {self.type} joint connects two points; give the second point")
        if not two_point and self.other is not None:
            raise ValueError(
                f"a {self.type} joint holds one point to the ground; it takes no second point"
            )
        if self.rotation is not None and self.type != "clamp":
            raise ValueError(f"only a clamp can have a prescribed rotation, not a {self.type}")
        if self.rotation is not None:
            object.__setattr__(self, "rotation", as_profile(self.rotation))
        if not self.stretch and self.rotation is None:
            raise ValueError(
                "stretch = false is for a driven clamp (a clamp with a rotation) only; a plain "
                "clamp lets the root stretch"
            )
        if self.type == "slider":
            if self.direction is None:
                raise ValueError("a slider needs a direction [dx, dy] of its line")
            dx, dy = _vector(self.direction, "slider direction")
            if math.hypot(dx, dy) == 0:
                raise ValueError("slider direction must not be zero")
            object.__setattr__(self, "direction", (dx, dy))
        elif self.direction is not None:
            raise ValueError(f"only a slider takes a direction, not a {self.type}")

    @property
    def grounded(self) -> bool:
        """Held by the ground (reactions are reported): pin, clamp and slider."""
        return self.type in ("pin", "clamp", "slider")

    @property
    def pivot(self) -> bool:
        """A fixed point of the ground (pin or clamp), which a rigid rotation can turn about."""
        return self.type in ("pin", "clamp")

    @property
    def holds_slope(self) -> bool:
        return self.type in ("clamp", "weld")

    def describe(self) -> str:
        return f"{self.type} at {self.at}" + (f" and {self.other}" if self.other else "")


@dataclass(frozen=True)
class Load:
    """A load on the beams, its value multiplied by a time profile (dynamic runs).

    `force` [Fx, Fy] (N, fixed direction) and `moment` M (N m, counter-clockwise) at a beam
    point; `follower` [Ft, Fn] (N) at a point, along the unit tangent and normal of the slope
    there, so it turns with the beam; `distributed` [qx, qy] (frame "global") or [qt, qn]
    (frame "local": along the tangent and normal, per unit deformed length, like a pressure)
    in N/m over the whole beam `beam`. `time`: a profile, a callable of t or None (constant);
    `ramp_time` > 0 is the same as time = Ramp(ramp_time).
    """

    type: str
    at: Point | None
    value: tuple[float, float] | float
    ramp_time: float = 0.0
    time: Profile | None = None
    beam: str | None = None  # distributed loads: the loaded beam
    frame: str = "global"  # distributed loads: "global" or "local" components

    def __post_init__(self) -> None:
        if self.type not in LOAD_TYPES:
            raise ValueError(f"unknown load type {self.type!r}; allowed: {', '.join(LOAD_TYPES)}")
        where = self.where
        if self.type == "distributed":
            if not isinstance(self.beam, str) or not self.beam:
                raise ValueError("a distributed load needs the name of its beam (beam=...)")
            if self.at is not None:
                raise ValueError(f"{where}: loads the whole beam; it takes no point")
            if self.frame not in LOAD_FRAMES:
                raise ValueError(
                    f"{where}: unknown frame {self.frame!r}; allowed: {', '.join(LOAD_FRAMES)}"
                )
        else:
            if self.beam is not None:
                raise ValueError(f"{where}: only a distributed load takes a beam")
            if self.frame != "global":
                raise ValueError(f"{where}: only a distributed load takes a frame")
        if self.type == "moment":
            if isinstance(self.value, (list, tuple)):
                raise ValueError(f"{where}: value is a number (N m), got {self.value!r}")
            object.__setattr__(self, "value", _finite(self.value, f"{where}: value"))
        else:
            object.__setattr__(self, "value", _vector(self.value, f"{where}: value"))
        if _finite(self.ramp_time, f"load at {self.at}: ramp_time") < 0:
            raise ValueError(f"load at {self.at}: ramp_time must be >= 0, got {self.ramp_time}")
        if self.time is not None and self.ramp_time > 0:
            raise ValueError(f"{where}: give ramp_time or a time profile, not both")
        object.__setattr__(self, "time", as_profile(self.time))

    @property
    def where(self) -> str:
        if self.type == "distributed":
            return f"distributed load on {self.beam}"
        return f"{self.type} at {self.at}"

    @property
    def profile(self) -> Profile | None:
        """The time profile of the value (None: constant)."""
        if self.time is not None:
            return self.time
        return Ramp(self.ramp_time) if self.ramp_time > 0 else None

    def factor(self, t: float) -> float:
        """Factor of the value at time t (dynamic runs)."""
        profile = self.profile
        return 1.0 if profile is None else profile.evaluate(t)[0]

    def static_factor(self) -> float:
        """Factor of the value in static runs: the profile's settled value (1: constant)."""
        profile = self.profile
        if profile is None:
            return 1.0
        if profile.settled is None:
            raise ValueError(
                f"{self.where}: its {profile.describe()} profile never settles, so a static "
                "analysis has no value for it; use a profile that settles"
            )
        return profile.settled


@dataclass
class Model:
    """Beams, joints and loads with gravity and a default element formulation."""

    formulation: Formulation = field(default_factory=Formulation)
    gravity: tuple[float, float] = (0.0, 0.0)
    beams: list[Beam] = field(default_factory=list)
    joints: list[Joint] = field(default_factory=list)
    loads: list[Load] = field(default_factory=list)
    initial_angular_velocity: float = 0.0
    mass_damping: float = 0.0  # alpha (1/s): the damping force alpha M v
    bodies: list = field(default_factory=list)  # core.bodies.Body
    motors: list = field(default_factory=list)  # core.motors.Motor

    def add_beam(self, beam: Beam) -> Beam:
        if any(b.name == beam.name for b in self.beams):
            raise ValueError(f"duplicate beam name {beam.name!r}")
        self.beams.append(beam)
        return beam

    def add_joint(self, joint: Joint) -> Joint:
        for point in (joint.at, joint.other):
            if point is not None:
                self.check_point(point, f"{joint.type} joint")
        if joint.name is not None and joint.name in self.joint_names():
            raise ValueError(f"duplicate joint name {joint.name!r}")
        self.joints.append(joint)
        return joint

    def joint_names(self) -> list[str]:
        """The label of every joint in model order: its name, else joint<i>."""
        return [j.name or f"joint{i}" for i, j in enumerate(self.joints)]

    def add_load(self, load: Load) -> Load:
        self.check_load(load)
        self.loads.append(load)
        return load

    def check_load(self, load: Load) -> None:
        if load.type == "distributed":
            self.beam(load.beam)
        else:
            self.check_point(load.at, f"{load.type} load")

    def add_body(self, body):
        """A point mass or rigid body (core.bodies.Body) at a beam point."""
        if any(b.name == body.name for b in self.bodies):
            raise ValueError(f"duplicate body name {body.name!r}")
        self.check_point(body.at, f"body {body.name!r}")
        self.bodies.append(body)
        return body

    def add_motor(self, motor):
        """A motor or servo (core.motors.Motor) on beam slopes."""
        if any(m.name == motor.name for m in self.motors):
            raise ValueError(f"duplicate motor name {motor.name!r}")
        for point in motor.points:
            self.check_point(point, f"motor {motor.name!r}")
        self.motors.append(motor)
        return motor

    def motor(self, name: str):
        for m in self.motors:
            if m.name == name:
                return m
        known = ", ".join(m.name for m in self.motors) or "none"
        raise ValueError(f"no motor named {name!r} (motors: {known})")

    @property
    def has_machines(self) -> bool:
        """True when the model uses damping, bodies, motors, follower or distributed loads."""
        return bool(
            self.mass_damping
            or self.bodies
            or self.motors
            or any(b.damping is not None and b.damping.active for b in self.beams)
            or any(ld.type in ("follower", "distributed") for ld in self.loads)
        )

    def beam(self, name: str) -> Beam:
        for b in self.beams:
            if b.name == name:
                return b
        known = ", ".join(b.name for b in self.beams) or "none"
        raise ValueError(f"no beam named {name!r} (beams: {known})")

    def check_point(self, point: Point, what: str) -> None:
        beam = self.beam(point.beam)
        s = _finite(point.arc_length, f"{what} at {point}: arc length")
        tolerance = 1e-12 * beam.length
        if s < -tolerance or s > beam.length + tolerance:
            raise ValueError(
                f"{what}: point {point} is off beam {beam.name!r}; arc length must be in [0, {beam.length:g}] m"
            )

    def validate(self) -> None:
        """Check the whole model; raises ValueError naming what is wrong."""
        if not self.beams:
            raise ValueError("the model has no beams")
        object.__setattr__(self, "gravity", _vector(self.gravity, "gravity"))
        _finite(self.initial_angular_velocity, "initial angular_velocity")
        for beam in self.beams:
            bending = self.formulation_of(beam).bending
            if beam.curved and bending not in CURVED_BENDING:
                raise ModelError(
                    f"beam {beam.name!r} is curved: its bending model must be one of "
                    f"{', '.join(CURVED_BENDING)} (their curvature is measured from the arc's), "
                    f"not {bending!r}",
                    ("beams", beam.name, "arc"),
                )
            if beam.curved and self.formulation_of(beam).file is not None:
                raise ModelError(
                    f"beam {beam.name!r} is curved: user formulations take straight beams only "
                    "(their measures are those of a straight reference); use a shipped formulation",
                    ("beams", beam.name, "arc"),
                )
        for joint in self.joints:
            for point in (joint.at, joint.other):
                if point is not None:
                    self.check_point(point, f"{joint.type} joint")
        for load in self.loads:
            self.check_load(load)
        if _finite(self.mass_damping, "mass_damping") < 0:
            raise ValueError(f"mass_damping must be >= 0 (1/s), got {self.mass_damping}")
        for beam in self.beams:
            if beam.damping is not None and self.formulation_of(beam).file is not None:
                raise ValueError(
                    f"beam {beam.name!r}: Kelvin-Voigt damping is derived for the shipped strain "
                    "measures, not for a user formulation; use [model] mass_damping instead"
                )
            if beam.damping is not None and beam.damping.active and beam.curved:
                raise ModelError(
                    f"beam {beam.name!r} is curved: Kelvin-Voigt damping is derived for straight "
                    "references; use [model] mass_damping instead",
                    ("beams", beam.name, "damping"),
                )
        for body in self.bodies:
            self.check_point(body.at, f"body {body.name!r}")
        for motor in self.motors:
            for point in motor.points:
                self.check_point(point, f"motor {motor.name!r}")

    def formulation_of(self, beam: Beam) -> Formulation:
        return beam.formulation or self.formulation
