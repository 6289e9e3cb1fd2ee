"""Motors on slope angles: a torque between two beam points (or a point and the ground), or a
servo that drives their relative angle to a profile.

The relative angle is phi = theta(at) - theta(base) - phi_0 (theta: the slope angle, phi_0 its
reference value; without a base, theta(base) = 0), counter-clockwise positive. A torque motor
applies tau(t) to `at` and -tau(t) to `base`, as two concentrated moments (the common
point_moment kernel). A servo applies tau = -(k psi + c psi') with the error psi = phi -
angle(t) and psi' its rate: the generated servo kernels, whose spring and damper parts are
evaluated apart (the spring with the configuration forces, the damper with the damping).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .profiles import Profile, as_profile

if TYPE_CHECKING:
    from ..kernels import KernelModule
    from .model import Point

N_DOF = 8


@dataclass(frozen=True)
class Motor:
    """A torque motor (`torque`, N m) or a servo (`angle`, rad, with `stiffness` N m/rad and
    `damping` N m s/rad) between the slopes at `base` and `at`; base None: the ground.
    torque and angle are time profiles (a Profile, a number or a callable of t)."""

    name: str
    at: Point
    base: Point | None = None
    torque: Profile | None = None
    angle: Profile | None = None
    stiffness: float = 0.0
    damping: float = 0.0

    def __post_init__(self) -> None:
        where = f"motor {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("a motor needs a non-empty name")
        if (self.torque is None) == (self.angle is None):
            raise ValueError(
                f"{where}: give a torque profile or an angle profile (a servo), one of them"
            )
        for key in ("stiffness", "damping"):
            value = float(getattr(self, key))
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"{where}: {key} must be a finite number >= 0, got {value}")
            object.__setattr__(self, key, value)
        if self.torque is not None:
            if self.stiffness or self.damping:
                raise ValueError(
                    f"{where}: stiffness and damping belong to a servo (an angle profile)"
                )
            object.__setattr__(self, "torque", as_profile(self.torque))
        else:
            if self.stiffness <= 0:
                raise ValueError(f"{where}: a servo needs a stiffness > 0 (N m/rad)")
            object.__setattr__(self, "angle", as_profile(self.angle))

    @property
    def servo(self) -> bool:
        return self.angle is not None

    @property
    def points(self) -> tuple[Point, ...]:
        return (self.at,) if self.base is None else (self.base, self.at)

    def reference(self, t: float | None, load_factor: float | None) -> tuple[float, float]:
        """(value, rate) of its profile: at time t, or (static) load_factor x its settled value."""
        profile = self.angle if self.servo else self.torque
        if load_factor is None:
            value, rate, _ = profile.evaluate(t)
            return value, rate
        if profile.settled is None:
            raise ValueError(
                f"motor {self.name!r}: its {profile.describe()} profile never settles, so a "
                "static analysis has no value for it"
            )
        return load_factor * profile.settled, 0.0


class Motors:
    """The motors of a model: torques as moments, servos through the generated kernels."""

    def __init__(self, system: Any, kernels: KernelModule) -> None:
        self.system, self.kernels = system, kernels
        self.motors = list(system.model.motors)
        self.locations = [[system.locate(p) for p in m.points] for m in self.motors]
        self.reference_angle = []
        for motor in self.motors:
            angles = [self._slope_angle(p, system.q_reference[None, :])[0] for p in motor.points]
            self.reference_angle.append(angles[-1] - (angles[0] if len(angles) == 2 else 0.0))
        self.pairs = [i for i, m in enumerate(self.motors) if m.servo and m.base is not None]
        self.pair_dofs = (
            np.array(
                [np.r_[tuple(self._dofs(loc) for loc in self.locations[i])] for i in self.pairs],
                dtype=np.intp,
            )
            if self.pairs
            else None
        )

    def _dofs(self, location) -> np.ndarray:
        return self.system.element_dofs[location.element]

    def _slope_angle(self, point, q: np.ndarray) -> np.ndarray:
        """Slope angle at a point for every sample row of full coordinates q."""
        system = self.system
        location = system.locate(point)
        rows = np.ascontiguousarray(q[:, system.element_dofs[location.element]])
        n = len(rows)
        state = np.zeros((n, 4))
        system.common.point_state(
            rows, np.full(n, location.position), np.full(n, system.length[location.element]), state
        )
        return np.arctan2(state[:, 3], state[:, 2])

    # ------------------------------------------------------------------ forces
    def configuration(
        self, q: np.ndarray, t: float, load_factor: float | None, jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Contribution to f of the torque motors (minus their moments) and the servo springs:
        full vector, element blocks of its dq-derivative and the servos' pair blocks."""
        return self._forces(q, None, t, load_factor, (0.0, 1.0) if jacobian else None, "spring")

    def dampers(
        self, q: np.ndarray, v: np.ndarray, t: float, coefficients: tuple[float, float] | None
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Contribution to f of the servo dampers, with blocks c_v dF/dv + c_q dF/dq."""
        return self._forces(q, v, t, None, coefficients, "damper")

    def _forces(self, q, v, t, load_factor, coefficients, part):
        system = self.system
        total = np.zeros(system.n_full)
        blocks = np.zeros((system.n_elements, N_DOF, N_DOF)) if coefficients else None
        pairs = (
            np.zeros((len(self.pairs), 2 * N_DOF, 2 * N_DOF))
            if coefficients and self.pairs
            else None
        )
        for i, motor in enumerate(self.motors):
            value, rate = motor.reference(t, load_factor)
            if not motor.servo:
                if part == "spring":
                    self._torque(i, q, value, total, blocks)
                continue
            stiffness, damping = (
                (motor.stiffness, 0.0) if part == "spring" else (0.0, motor.damping)
            )
            if part == "spring":
                rate = 0.0
            if stiffness == 0.0 and damping == 0.0:
                continue
            force, matrix = self._servo(i, q, v, value, rate, stiffness, damping, coefficients)
            dofs = np.r_[tuple(self._dofs(loc) for loc in self.locations[i])]
            np.add.at(total, dofs, force)
            if matrix is not None:
                if motor.base is None:
                    blocks[self.locations[i][0].element] += matrix
                else:
                    pairs[self.pairs.index(i)] += matrix
        return total, blocks, pairs

    def _torque(self, i: int, q: np.ndarray, torque: float, total: np.ndarray, blocks) -> None:
        """-Q of +torque at `at` and -torque at `base` (point moments), into total and blocks."""
        system = self.system
        motor = self.motors[i]
        signs = (1.0,) if motor.base is None else (-1.0, 1.0)
        for location, sign in zip(self.locations[i], signs, strict=True):
            k = location.element
            e = np.ascontiguousarray(q[system.element_dofs[[k]]])
            out = np.zeros((1, N_DOF))
            matrix = np.zeros((1, N_DOF, N_DOF)) if blocks is not None else None
            system.common.point_moment(
                e,
                np.array([location.position]),
                system.length[[k]],
                np.array([sign * torque]),
                out,
                matrix,
            )
            np.add.at(total, system.element_dofs[k], -out[0])
            if blocks is not None:
                blocks[k] -= matrix[0]

    def _servo_call(self, i, q, v, angle, rate, stiffness, damping, matrices=(None, None)):
        """The servo kernel of motor i at full (q, v): (force, [psi, torque])."""
        system = self.system
        arguments = []
        for location in self.locations[i]:
            dofs = self._dofs(location)
            arguments += [
                np.ascontiguousarray(q[dofs][None, :]),
                np.ascontiguousarray(v[dofs][None, :]),
                np.array([location.position]),
                system.length[[location.element]],
            ]
        size = N_DOF * len(self.locations[i])
        force, state = np.zeros((1, size)), np.zeros((1, 2))
        kernel = self.kernels.servo if len(self.locations[i]) == 2 else self.kernels.servo_ground
        kernel(
            *arguments,
            np.array([stiffness]),
            np.array([damping]),
            np.array([self.reference_angle[i] + angle]),
            np.array([rate]),
            force,
            state,
            *matrices,
        )
        return force[0], state[0]

    def _servo(self, i, q, v, value, rate, stiffness, damping, coefficients):
        v = np.zeros(self.system.n_full) if v is None else v
        size = N_DOF * len(self.locations[i])
        matrices = (None, None)
        if coefficients is not None:
            matrices = (np.zeros((1, size, size)), np.zeros((1, size, size)))
        force, _ = self._servo_call(i, q, v, value, rate, stiffness, damping, matrices)
        matrix = None
        if coefficients is not None:
            c_v, c_q = coefficients
            matrix = c_v * matrices[0][0] + c_q * matrices[1][0]
        return force, matrix

    # ------------------------------------------------------------------ probes
    def relative_angle(self, name: str, q: np.ndarray) -> np.ndarray:
        """phi = theta(at) - theta(base) - phi_0 of every sample row of q (unwrapped)."""
        i = [m.name for m in self.motors].index(name)
        motor = self.motors[i]
        angles = [np.unwrap(self._slope_angle(p, q)) for p in motor.points]
        relative = angles[-1] - (angles[0] if len(angles) == 2 else 0.0)
        return relative - self.reference_angle[i]

    def torque(
        self, name: str, times: np.ndarray, q: np.ndarray, v: np.ndarray | None
    ) -> np.ndarray:
        """The torque on `at` (N m) at every sample."""
        i = [m.name for m in self.motors].index(name)
        motor = self.motors[i]
        if not motor.servo:
            return np.array([motor.torque.evaluate(t)[0] for t in times])
        if v is None:
            v = np.zeros_like(q)
        out = np.empty(len(times))
        for s, t in enumerate(times):
            value, rate = motor.reference(float(t), None)
            _, state = self._servo_call(i, q[s], v[s], value, rate, motor.stiffness, motor.damping)
            out[s] = state[1]
        return out
