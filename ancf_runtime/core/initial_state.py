"""The state a dynamic run starts from, when it is not the reference at rest.

An :class:`InitialState` holds full coordinates q, their rates qd and the start time t0. It
comes from a stored result (a restart: :func:`from_result`), from a static equilibrium, or from
Python fields: a displacement u(x, y) and a velocity v(x, y) of the reference positions
(:func:`from_fields`). It must satisfy the joints; its independent part starts the run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .system import System

#: Joint equations may be violated by this much (relative to the state's scale) in a start state.
JOINT_TOLERANCE = 1e-8
#: The slope of a field is its central difference over this fraction of the element length.
FIELD_STEP = 1e-4

Field = Callable[[np.ndarray, np.ndarray], np.ndarray]  # (x, y) -> (n, 2)


@dataclass(frozen=True)
class InitialState:
    """Full coordinates q (m, -), rates qd (m/s, 1/s) and the start time t0 (s)."""

    q: np.ndarray
    qd: np.ndarray
    time: float = 0.0

    def reduced(self, system: System) -> tuple[np.ndarray, np.ndarray]:
        """(qbar, vbar) for `system`; ValueError when the state does not fit its model or joints."""
        q, qd = np.asarray(self.q, float), np.asarray(self.qd, float)
        for name, vector in (("q", q), ("qd", qd)):
            if vector.shape != (system.n_full,):
                raise ValueError(
                    f"the initial {name} has {vector.size} coordinates; this model has "
                    f"{system.n_full} (another model's result?)"
                )
            if not np.all(np.isfinite(vector)):
                raise ValueError(f"the initial {name} is not finite")
        gap = system.constraint_residual(q, self.time)
        scale = max(1.0, float(np.max(np.abs(q))))
        if len(gap) and float(np.max(np.abs(gap))) > JOINT_TOLERANCE * scale:
            raise ValueError(
                f"the initial state violates the joints by {np.max(np.abs(gap)):.3g} "
                "(it must satisfy every joint of this model)"
            )
        return system.reduce_state(q, qd, self.time)

    @classmethod
    def from_result(cls, path: str | Path, at: float | None = None) -> InitialState:
        """A stored sample of a result.npz (a restart); see :func:`from_result`."""
        return from_result(path, at)

    @classmethod
    def from_fields(
        cls,
        system: System,
        displacement: Field | None = None,
        velocity: Field | None = None,
        time: float = 0.0,
    ) -> InitialState:
        """The reference moved by u(x, y), moving at v(x, y); see :func:`from_fields`."""
        return from_fields(system, displacement, velocity, time)


def from_result(path: str | Path, at: float | None = None) -> InitialState:
    """The stored sample at time (or load factor) `at` of a result.npz (default: the last one);
    ValueError naming what is wrong with the file."""
    path = Path(path)
    try:
        with np.load(path) as data:
            arrays = {key: data[key] for key in data.files}
    except (OSError, ValueError) as error:
        raise ValueError(f"cannot read {path}: {error}") from None
    times = arrays.get("t", arrays.get("load_factor"))
    if times is None or "q" not in arrays:
        raise ValueError(f"{path} is not a result.npz of ancf (it has no t or load_factor and q)")
    times = np.ravel(times)
    if at is None:
        index = len(times) - 1
    else:
        index = int(np.argmin(np.abs(times - at)))
        if abs(times[index] - at) > 1e-9 * max(1.0, abs(at)):
            raise ValueError(
                f"{path} has no sample at {at:g}: its samples run from {times[0]:g} to "
                f"{times[-1]:g} (the nearest is {times[index]:.9g})"
            )
    q = np.asarray(arrays["q"], float)[index]
    qd = np.asarray(arrays["qd"], float)[index] if "qd" in arrays else np.zeros_like(q)
    dynamic = "t" in arrays
    return InitialState(q, qd, float(times[index]) if dynamic else 0.0)


def from_fields(
    system: System,
    displacement: Field | None = None,
    velocity: Field | None = None,
    time: float = 0.0,
) -> InitialState:
    """The reference shape moved by u(x, y) and moving at v(x, y), functions of the reference
    positions (arrays x, y -> an (n, 2) array). Slopes and their rates follow by central
    differences along the reference tangent; the fields must respect the joints."""
    nodes = system.q_reference.reshape(-1, 4)
    position, tangent = nodes[:, :2], nodes[:, 2:]
    step = FIELD_STEP * float(np.min(system.length))

    def nodal(field: Field | None) -> np.ndarray:
        out = np.zeros_like(nodes)
        if field is None:
            return out
        value = np.asarray(field(position[:, 0], position[:, 1]), float).reshape(-1, 2)
        ahead = position + step * tangent
        behind = position - step * tangent
        slope = (
            np.asarray(field(ahead[:, 0], ahead[:, 1]), float).reshape(-1, 2)
            - np.asarray(field(behind[:, 0], behind[:, 1]), float).reshape(-1, 2)
        ) / (2 * step)
        out[:, :2], out[:, 2:] = value, slope
        return out

    q = system.q_reference + nodal(displacement).ravel()
    return InitialState(q, nodal(velocity).ravel(), time)
