"""Time profiles: how a load magnitude, a motor torque, a servo angle or a driven clamp's angle
changes with time.

Every profile is a scalar function p(t) with its first two derivatives, ``evaluate(t) ->
(p, dp/dt, d2p/dt2)``. Where it is used says what p means: a load's value is multiplied by
it, a motor's torque (N m) or a servo's angle (rad) is p itself, and a driven clamp turns its
slope by p (rad). Static analyses take every profile at its settled value (``settled``: the
value after its transient), scaled by the load factor, as they always ignored ``ramp_time``.

    Constant(2.0)                      p = 2
    Ramp(0.5)                          p = min(t / 0.5, 1)
    SpinUp(rate=6.0, duration=15.0)    the spin-up angle of Kane, Ryan & Banerjee (1987)
    Harmonic(frequency=2.0)            p = mean + amplitude sin(2 pi f t + phase)
    RestToRest(size=1.57, duration=1)  a cycloidal move from 0 to size: rest at both ends
    Table(((0, 0), (1, 5), (2, 5)))    piecewise linear, constant beyond its ends
    Function(lambda t: ...)            any callable of t (Python only: the C engine refuses it)
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

PROFILE_KINDS = ("constant", "ramp", "spin-up", "harmonic", "rest-to-rest", "table")
#: Relative step of the central differences that give a Function's rates.
DIFFERENCE_STEP = 1e-5


def _finite(value: float, what: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{what} must be a finite number, got {value}")
    return value


def _positive(value: float, what: str) -> float:
    if _finite(value, what) <= 0:
        raise ValueError(f"{what} must be positive, got {value}")
    return float(value)


class Profile:
    """Base of the profiles: p(t) with its rates, and the value it settles at."""

    kind = ""

    def evaluate(self, t: float) -> tuple[float, float, float]:
        """(p, dp/dt, d2p/dt2) at time t."""
        raise NotImplementedError

    def __call__(self, t: float) -> float:
        return self.evaluate(t)[0]

    def angle(self, t: float) -> tuple[float, float, float]:
        """(theta, rate, acceleration): a driven clamp's rotation (the same as evaluate)."""
        return self.evaluate(t)

    @property
    def settled(self) -> float | None:
        """The value after the transient (static analyses), None when it never settles."""
        return None

    def describe(self) -> str:
        return self.kind


@dataclass(frozen=True)
class Constant(Profile):
    """p = value."""

    value: float = 1.0
    kind = "constant"

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _finite(self.value, "constant profile: value"))

    def evaluate(self, t: float) -> tuple[float, float, float]:
        return self.value, 0.0, 0.0

    @property
    def settled(self) -> float:
        return self.value

    def describe(self) -> str:
        return f"constant {self.value:g}"


@dataclass(frozen=True)
class Ramp(Profile):
    """p = value min(t / duration, 1): linear from zero, then constant (duration 0: a step)."""

    duration: float
    value: float = 1.0
    kind = "ramp"

    def __post_init__(self) -> None:
        if _finite(self.duration, "ramp profile: duration") < 0:
            raise ValueError(f"ramp profile: duration must be >= 0, got {self.duration}")
        object.__setattr__(self, "value", _finite(self.value, "ramp profile: value"))

    def evaluate(self, t: float) -> tuple[float, float, float]:
        if self.duration <= 0.0 or t >= self.duration:
            return self.value, 0.0, 0.0
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        return self.value * t / self.duration, self.value / self.duration, 0.0

    @property
    def settled(self) -> float:
        return self.value

    def describe(self) -> str:
        return f"ramp to {self.value:g} in {self.duration:g} s"


@dataclass(frozen=True)
class SpinUp(Profile):
    """The spin-up angle of Kane, Ryan & Banerjee (1987): its rate rises smoothly from 0 to
    `rate` over `duration` T, p = (w/T)[t^2/2 + (T/2 pi)^2 (cos(2 pi t/T) - 1)] for t < T,
    then w (t - T/2). duration 0: p = w t."""

    rate: float
    duration: float = 0.0
    kind = "spin-up"

    def __post_init__(self) -> None:
        _finite(self.rate, "spin-up profile: rate")
        if _finite(self.duration, "spin-up profile: duration") < 0:
            raise ValueError(f"spin-up profile: duration must be >= 0, got {self.duration}")

    def evaluate(self, t: float) -> tuple[float, float, float]:
        w, T = self.rate, self.duration
        if T <= 0.0 or t >= T:
            return w * (t - T / 2), w, 0.0
        c = 2 * math.pi / T
        theta = (w / T) * (t * t / 2 + (math.cos(c * t) - 1) / c**2)
        return theta, (w / T) * (t - math.sin(c * t) / c), (w / T) * (1 - math.cos(c * t))

    def describe(self) -> str:
        return f"spin-up to {self.rate:g}/s in {self.duration:g} s"


@dataclass(frozen=True)
class Harmonic(Profile):
    """p = mean + amplitude sin(2 pi frequency t + phase); frequency in Hz, phase in rad."""

    frequency: float
    amplitude: float = 1.0
    phase: float = 0.0
    mean: float = 0.0
    kind = "harmonic"

    def __post_init__(self) -> None:
        _positive(self.frequency, "harmonic profile: frequency")
        for key in ("amplitude", "phase", "mean"):
            _finite(getattr(self, key), f"harmonic profile: {key}")

    def evaluate(self, t: float) -> tuple[float, float, float]:
        omega = 2 * math.pi * self.frequency
        s, c = math.sin(omega * t + self.phase), math.cos(omega * t + self.phase)
        a = self.amplitude
        return self.mean + a * s, a * omega * c, -a * omega * omega * s

    @property
    def settled(self) -> float:
        return self.mean

    def describe(self) -> str:
        return f"harmonic {self.amplitude:g} at {self.frequency:g} Hz"


@dataclass(frozen=True)
class RestToRest(Profile):
    """A cycloidal move of `size` over `duration` T from `start` on: with u = (t - start)/T,
    p = size (u - sin(2 pi u) / 2 pi); rate and acceleration are zero at both ends."""

    size: float
    duration: float
    start: float = 0.0
    kind = "rest-to-rest"

    def __post_init__(self) -> None:
        _finite(self.size, "rest-to-rest profile: size")
        _positive(self.duration, "rest-to-rest profile: duration")
        _finite(self.start, "rest-to-rest profile: start")

    def evaluate(self, t: float) -> tuple[float, float, float]:
        u = (t - self.start) / self.duration
        if u <= 0.0:
            return 0.0, 0.0, 0.0
        if u >= 1.0:
            return self.size, 0.0, 0.0
        c = 2 * math.pi
        rate = self.size / self.duration * (1 - math.cos(c * u))
        acceleration = self.size * c / self.duration**2 * math.sin(c * u)
        return self.size * (u - math.sin(c * u) / c), rate, acceleration

    @property
    def settled(self) -> float:
        return self.size

    def describe(self) -> str:
        return f"rest-to-rest {self.size:g} in {self.duration:g} s"


@dataclass(frozen=True)
class Table(Profile):
    """Piecewise linear through (t, value) points with increasing t, constant beyond its ends
    (rates: the slope of each piece; the acceleration is zero)."""

    points: tuple[tuple[float, float], ...]
    kind = "table"

    def __post_init__(self) -> None:
        try:
            points = tuple((float(t), float(v)) for t, v in self.points)
        except (TypeError, ValueError):
            raise ValueError(
                f"table profile: points must be pairs [t, value], got {self.points!r}"
            ) from None
        if not points:
            raise ValueError("table profile: needs at least one point [t, value]")
        for i, (t, v) in enumerate(points):
            _finite(t, f"table profile: point {i} time")
            _finite(v, f"table profile: point {i} value")
            if i and t <= points[i - 1][0]:
                raise ValueError(
                    f"table profile: times must increase; point {i} has t = {t:g} after {points[i - 1][0]:g}"
                )
        object.__setattr__(self, "points", points)

    @property
    def times(self) -> list[float]:
        return [t for t, _ in self.points]

    def evaluate(self, t: float) -> tuple[float, float, float]:
        points = self.points
        if t <= points[0][0]:
            return points[0][1], 0.0, 0.0
        if t >= points[-1][0]:
            return points[-1][1], 0.0, 0.0
        k = bisect.bisect_right(self.times, t) - 1
        (t0, v0), (t1, v1) = points[k], points[k + 1]
        slope = (v1 - v0) / (t1 - t0)
        return v0 + slope * (t - t0), slope, 0.0

    @property
    def settled(self) -> float:
        return self.points[-1][1]

    def describe(self) -> str:
        return f"table of {len(self.points)} points"


@dataclass(frozen=True)
class Function(Profile):
    """Any callable of t. It may return p, or (p, dp/dt, d2p/dt2); rates it does not give come
    from central differences. Static analyses take p at `settle_time` (default: none)."""

    function: Callable[[float], float | Sequence[float]]
    settle_time: float | None = None
    kind = "function"

    def __post_init__(self) -> None:
        if not callable(self.function):
            raise ValueError(f"a function profile needs a callable of t, got {self.function!r}")

    def _value(self, t: float) -> float | tuple[float, float, float]:
        out = self.function(t)
        if isinstance(out, (tuple, list)):
            if len(out) != 3:
                raise ValueError("a profile function returns p or (p, dp/dt, d2p/dt2)")
            return tuple(_finite(x, "profile function value") for x in out)
        return _finite(out, "profile function value")

    def evaluate(self, t: float) -> tuple[float, float, float]:
        out = self._value(t)
        if isinstance(out, tuple):
            return out
        h = DIFFERENCE_STEP * max(1.0, abs(t))
        before, after = self._value(t - h), self._value(t + h)
        before = before[0] if isinstance(before, tuple) else before
        after = after[0] if isinstance(after, tuple) else after
        return out, (after - before) / (2 * h), (after - 2 * out + before) / (h * h)

    @property
    def settled(self) -> float | None:
        return None if self.settle_time is None else self.evaluate(self.settle_time)[0]

    def describe(self) -> str:
        return f"function {getattr(self.function, '__name__', 'of t')}"


def as_profile(value: Profile | Callable | float | None, default: Profile | None = None):
    """A Profile from a Profile, a callable of t or a number (a constant); None -> default."""
    if value is None:
        return default
    if isinstance(value, Profile):
        return value
    if callable(value):
        return Function(value)
    if isinstance(value, bool):
        raise ValueError(f"a time profile is a number, a profile or a callable, got {value!r}")
    try:
        return Constant(float(value))
    except (TypeError, ValueError):
        raise ValueError(
            f"a time profile is a number, a profile or a callable of t, got {value!r}"
        ) from None


def make_profile(kind: str, **parameters: float) -> Profile:
    """A profile by its scene name and parameters, e.g. make_profile("ramp", duration=0.5)."""
    classes = {
        "constant": Constant,
        "ramp": Ramp,
        "spin-up": SpinUp,
        "harmonic": Harmonic,
        "rest-to-rest": RestToRest,
        "table": Table,
    }
    if kind not in classes:
        raise ValueError(f"unknown profile {kind!r}; allowed: {', '.join(PROFILE_KINDS)}")
    return classes[kind](**parameters)


def read_table_file(path: Path) -> tuple[tuple[float, float], ...]:
    """(t, value) rows of a CSV file of two columns; a first row that is not numbers is a header."""
    rows = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        cells = [c.strip() for c in text.replace(";", ",").split(",")]
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if not rows and number == 1:
                continue  # a header
            raise ValueError(f"{path.name}:{number}: expected two numbers t, value") from None
        if len(values) != 2:
            raise ValueError(f"{path.name}:{number}: expected two columns t, value")
        rows.append((values[0], values[1]))
    return tuple(rows)
