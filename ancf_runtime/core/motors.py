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


def _per_sample(samples: int, *values: np.ndarray) -> list[np.ndarray]:
    """Per-servo values (count,) or (samples, count), as one row per sample and servo."""
    return [
        np.ascontiguousarray(np.broadcast_to(x, (samples, x.shape[-1]))).ravel() for x in values
    ]


class _Servos:
    """The servos of one kind (between two points, or on the ground), batched for one kernel call."""

    def __init__(self, motors: Motors, indices: list[int]) -> None:
        system = motors.system
        self.indices = indices
        self.points = len(motors.locations[indices[0]]) if indices else 0
        self.dofs = [
            system.element_dofs[[motors.locations[i][p].element for i in indices]]
            for p in range(self.points)
        ]
        self.elements = [
            np.array([motors.locations[i][p].element for i in indices], dtype=np.intp)
            for p in range(self.points)
        ]
        self.position = [
            np.array([motors.locations[i][p].position for i in indices]) for p in range(self.points)
        ]
        self.length = [system.length[k] for k in self.elements]
        self.stiffness = np.array([motors.motors[i].stiffness for i in indices])
        self.damping = np.array([motors.motors[i].damping for i in indices])
        self.reference = np.array([motors.reference_angle[i] for i in indices])
        self.kernel = motors.kernels.servo if self.points == 2 else motors.kernels.servo_ground

    def __call__(self, q, v, angle, rate, stiffness, damping, coefficients):
        """(force rows (count, size), [psi, torque] rows, matrix rows or None); sample rows of
        (q, v) with references (samples, count): rows (samples * count, ...), sample-major."""
        count, size = len(self.indices), N_DOF * self.points
        arguments = []
        for p in range(self.points):
            dofs = self.dofs[p]
            if q.ndim == 1:  # one state: the arrays as they are
                arguments += [q[dofs], v[dofs], self.position[p], self.length[p]]
            else:
                e, ed = (np.ascontiguousarray(x[:, dofs].reshape(-1, N_DOF)) for x in (q, v))
                arguments += [e, ed, *_per_sample(len(q), self.position[p], self.length[p])]
        if q.ndim == 2:
            stiffness, damping, angle, rate = _per_sample(len(q), stiffness, damping, angle, rate)
        rows = len(arguments[0])
        force, state = np.zeros((rows, size)), np.zeros((rows, 2))
        matrices = (None, None)
        if coefficients is not None:
            matrices = (np.zeros((count, size, size)), np.zeros((count, size, size)))
        self.kernel(
            *arguments,
            stiffness,
            damping,
            self.reference + angle if q.ndim == 1 else np.tile(self.reference, len(q)) + angle,
            rate,
            force,
            state,
            *matrices,
        )
        matrix = None
        if coefficients is not None:
            matrix = coefficients[0] * matrices[0] + coefficients[1] * matrices[1]
        return force, state, matrix


class Motors:
    """The motors of a model: torques as moments, servos through the generated kernels."""

    def __init__(self, system: Any, kernels: KernelModule) -> None:
        self.system, self.kernels = system, kernels
        self.motors = list(system.model.motors)
        self.names = [m.name for m in self.motors]
        self.locations = [[system.locate(p) for p in m.points] for m in self.motors]
        self.reference_angle = []
        for motor in self.motors:
            angles = [self._slope_angle(p, system.q_reference[None, :])[0] for p in motor.points]
            self.reference_angle.append(angles[-1] - (angles[0] if len(angles) == 2 else 0.0))
        servos = [i for i, m in enumerate(self.motors) if m.servo]
        self.pairs = _Servos(self, [i for i in servos if self.motors[i].base is not None])
        self.grounded = _Servos(self, [i for i in servos if self.motors[i].base is None])
        self.pair_dofs = (
            np.concatenate(self.pairs.dofs, axis=1).astype(np.intp) if self.pairs.indices else None
        )
        # torque motors: +tau at `at`, -tau at `base`, as concentrated moments
        torques = [i for i, m in enumerate(self.motors) if not m.servo]
        moments = [
            (i, loc, sign)
            for i in torques
            for loc, sign in zip(
                self.locations[i],
                (1.0,) if self.motors[i].base is None else (-1.0, 1.0),
                strict=True,
            )
        ]
        self.moment_motor = np.array([i for i, _, _ in moments], dtype=np.intp)
        self.moment_elements = np.array([loc.element for _, loc, _ in moments], dtype=np.intp)
        self.moment_positions = np.array([loc.position for _, loc, _ in moments])
        self.moment_signs = np.array([sign for _, _, sign in moments])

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

    def _references(self, indices, t, load_factor) -> tuple[np.ndarray, np.ndarray]:
        """(values, rates) of the motors' profiles, (count,) each; at an array of times t (and
        load factors, or None) (samples, count) each."""
        if not isinstance(t, np.ndarray) or t.ndim == 0:
            values = [self.motors[i].reference(t, load_factor) for i in indices]
            return np.array([v for v, _ in values]), np.array([r for _, r in values])
        factors = [None] * len(t) if load_factor is None else np.asarray(load_factor, float)
        values = np.array(
            [
                [self.motors[i].reference(float(x), f if f is None else float(f)) for i in indices]
                for x, f in zip(t, factors, strict=True)
            ],
            dtype=float,
        ).reshape(len(t), len(indices), 2)
        return values[..., 0], values[..., 1]

    # ------------------------------------------------------------------ forces
    def configuration(
        self, q: np.ndarray, t: float, load_factor: float | None, jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Contribution to f of the torque motors (minus their moments) and the servo springs:
        full vector, element blocks of its dq-derivative and the servos' pair blocks."""
        system = self.system
        total = np.zeros((*q.shape[:-1], system.n_full))
        blocks = np.zeros((system.n_elements, N_DOF, N_DOF)) if jacobian else None
        if len(self.moment_motor):
            values, _ = self._references(self.moment_motor, t, load_factor)
            dofs = system.element_dofs[self.moment_elements]
            e = np.ascontiguousarray(q[..., dofs].reshape(-1, N_DOF))
            out = np.zeros((len(e), N_DOF))
            matrix = np.zeros((len(e), N_DOF, N_DOF)) if jacobian else None
            repeat = len(e) // len(dofs)
            system.common.point_moment(
                e,
                np.tile(self.moment_positions, repeat),
                np.tile(system.length[self.moment_elements], repeat),
                (self.moment_signs * values).ravel(),
                out,
                matrix,
            )
            total -= system.scatter(out.reshape(*q.shape[:-1], len(dofs), N_DOF), dofs)
            if jacobian:
                np.add.at(blocks, self.moment_elements, -matrix)
        zero = np.zeros_like(q)
        pairs = self._servo_forces(
            q, zero, t, load_factor, "spring", (0.0, 1.0) if jacobian else None, total, blocks
        )
        return total, blocks, pairs

    def dampers(
        self, q: np.ndarray, v: np.ndarray, t: float, coefficients: tuple[float, float] | None
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Contribution to f of the servo dampers, with blocks c_v dF/dv + c_q dF/dq."""
        system = self.system
        total = np.zeros((*q.shape[:-1], system.n_full))
        blocks = np.zeros((system.n_elements, N_DOF, N_DOF)) if coefficients else None
        pairs = self._servo_forces(q, v, t, None, "damper", coefficients, total, blocks)
        return total, blocks, pairs

    def _servo_forces(self, q, v, t, load_factor, part, coefficients, total, blocks):
        """Adds the servos' spring (or damper) forces into total and blocks; the pair blocks."""
        pairs = None
        for servos in (self.pairs, self.grounded):
            if not servos.indices:
                continue
            angle, rate = self._references(servos.indices, t, load_factor)
            if part == "spring":
                stiffness, damping, rate = (
                    servos.stiffness,
                    np.zeros_like(rate),
                    np.zeros_like(rate),
                )
            else:
                stiffness, damping = np.zeros_like(rate), servos.damping
            force, _, matrix = servos(q, v, angle, rate, stiffness, damping, coefficients)
            dofs = np.concatenate(servos.dofs, axis=1)
            if q.ndim == 2:  # sample rows: a force row per sample
                force = force.reshape(len(q), *dofs.shape)
            total += self.system.scatter(force, dofs)
            if matrix is None:
                continue
            if servos is self.pairs:
                pairs = matrix
            else:
                np.add.at(blocks, servos.elements[0], matrix)
        return pairs

    # ------------------------------------------------------------------ probes
    def relative_angle(self, name: str, q: np.ndarray) -> np.ndarray:
        """phi = theta(at) - theta(base) - phi_0 of every sample row of q (unwrapped)."""
        i = self.names.index(name)
        motor = self.motors[i]
        angles = [np.unwrap(self._slope_angle(p, q)) for p in motor.points]
        relative = angles[-1] - (angles[0] if len(angles) == 2 else 0.0)
        return relative - self.reference_angle[i]

    def torque(
        self, name: str, times: np.ndarray, q: np.ndarray, v: np.ndarray | None
    ) -> np.ndarray:
        """The torque on `at` (N m) at every sample."""
        i = self.names.index(name)
        motor = self.motors[i]
        if not motor.servo:
            return np.array([motor.torque.evaluate(float(t))[0] for t in times])
        servos = self.pairs if motor.base is not None else self.grounded
        k = servos.indices.index(i)
        v = np.zeros_like(q) if v is None else v
        angle, rate = self._references(servos.indices, np.asarray(times, float), None)
        _, state, _ = servos(q, v, angle, rate, servos.stiffness, servos.damping, None)
        return state.reshape(len(q), len(servos.indices), 2)[:, k, 1]
