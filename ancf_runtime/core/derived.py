"""What analyses derive from a System alone, kept on it: built on first use, reused after.

The C engine's plan and packed model arrays, the energy floor, the reactions' joint matrix and
the like depend only on the System, so the second and later runs on one System skip that work
and run the same numbers. The Model is a mutable dataclass whose values some analyses read at
call time: :func:`model_state` is the key under which such values are kept, so that a changed
Model entry makes them derived anew.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from .model import Model

T = TypeVar("T")


def model_state(model: Model) -> tuple:
    """The Model's values that runs read at call time: gravity, mass damping, the initial
    angular velocity and the loads, motors, bodies, beams and joints (the objects)."""
    m = model
    return (
        m.gravity,
        m.mass_damping,
        m.initial_angular_velocity,
        tuple(m.loads),
        tuple(m.motors),
        tuple(m.bodies),
        tuple(m.beams),
        tuple(m.joints),
    )


class Derived:
    """Values by name, each kept with the key it was built under."""

    def __init__(self) -> None:
        self._values: dict[str, tuple[tuple, object]] = {}

    def __call__(self, name: str, key: tuple, build: Callable[[], T]) -> T:
        """The value `name`, built by build() unless it was built under an equal key."""
        kept = self._values.get(name)
        if kept is not None and _equal(kept[0], key):
            return kept[1]  # type: ignore[return-value]
        value = build()
        self._values[name] = (key, value)
        return value


def _equal(a: tuple, b: tuple) -> bool:
    """a == b of two keys: the same objects (the usual case) or equal values; values that do
    not compare (arrays) count as changed."""
    try:
        return bool(a == b)
    except (ValueError, TypeError):
        return False
