"""Point masses and rigid bodies attached at a beam point: the model object and its forces.

A body's centre of mass sits at `offset` from its point, in the frame of the slope there
(tangent, normal), and the body turns with that slope. Its inertia force, mass matrix, gravity
force and energies come from the generated element_machines kernels (SymPy derived the
Lagrange equations of T = m/2 |x_c'|^2 + J/2 theta'^2 with every Jacobian). A body without
offset and inertia is a point mass: its mass matrix m S^T S is constant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..kernels import KernelModule
    from .model import Point

N_DOF = 8


@dataclass(frozen=True)
class Body:
    """A rigid body of `mass` (kg) and `inertia` (kg m^2, about its centre of mass) attached
    rigidly at a beam point; offset (m): its centre of mass from the point, along the tangent
    and the normal of the slope there."""

    name: str
    at: Point
    mass: float
    inertia: float = 0.0
    offset: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        where = f"body {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("a body needs a non-empty name")
        for key, positive in (("mass", True), ("inertia", False)):
            value = float(getattr(self, key))
            if not math.isfinite(value) or value < 0 or (positive and value == 0):
                relation = "> 0" if positive else ">= 0"
                raise ValueError(f"{where}: {key} must be a finite number {relation}, got {value}")
            object.__setattr__(self, key, value)
        try:
            offset = tuple(float(x) for x in self.offset)
        except (TypeError, ValueError):
            offset = ()
        if len(offset) != 2 or not all(math.isfinite(x) for x in offset):
            raise ValueError(
                f"{where}: offset must be a pair [along, across] in m, got {self.offset!r}"
            )
        object.__setattr__(self, "offset", offset)

    @property
    def rigid(self) -> bool:
        """True when its inertia depends on the configuration (an offset or a rotary inertia)."""
        return self.inertia > 0 or self.offset != (0.0, 0.0)


class Bodies:
    """The bodies of a model, evaluated by the generated kernels element by element."""

    def __init__(self, system: Any, kernels: KernelModule) -> None:
        self.system, self.kernels = system, kernels
        bodies = system.model.bodies
        locations = [system.locate(b.at) for b in bodies]
        self.elements = np.array([loc.element for loc in locations], dtype=np.intp)
        self.dofs = system.element_dofs[self.elements]
        self.position = np.array([loc.position for loc in locations])
        self.length = system.length[self.elements]
        self.mass = np.array([b.mass for b in bodies])
        self.inertia = np.array([b.inertia for b in bodies])
        self.offset_t = np.array([b.offset[0] for b in bodies])
        self.offset_n = np.array([b.offset[1] for b in bodies])
        self.rigid = any(b.rigid for b in bodies)
        self.count = len(bodies)

    def _rows(self, x: np.ndarray) -> np.ndarray:
        """The bodies' element rows of a full vector, or of sample rows (samples, n_full)
        stacked sample-major (samples * bodies, 8)."""
        if x.ndim == 1:
            return np.ascontiguousarray(x[self.dofs])
        return np.ascontiguousarray(x[:, self.dofs].reshape(-1, N_DOF))

    def _per_body(self, q: np.ndarray, *values: np.ndarray) -> list[np.ndarray]:
        """Per-body inputs, repeated for every sample row of q (as they are for one state)."""
        if q.ndim == 1:
            return list(values)
        return [np.tile(x, len(q)) for x in values]

    def _full(self, rows: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Full force(s) of the bodies' rows, one per sample row of q."""
        if q.ndim == 2:
            rows = rows.reshape(len(q), self.count, N_DOF)
        return self.system.scatter(rows, self.dofs)

    def inertia_forces(
        self,
        q: np.ndarray,
        v: np.ndarray,
        a: np.ndarray,
        alpha: float,
        coefficients: tuple[float, float, float] | None,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Full inertia (and mass-damping) force of the bodies and, with (c_a, c_v, c_q), their
        blocks c_a M_b + c_v dF/dv + c_q dF/dq (one per body, on its element). Sample rows of
        (q, v, a) give a force per sample (no blocks)."""
        rows = self._rows(q)
        n = len(rows)
        force = np.empty((n, N_DOF))
        mats = [np.empty((n, N_DOF, N_DOF)) for _ in range(3)] if coefficients else [None] * 3
        self.kernels.body_inertia(
            rows,
            self._rows(v),
            self._rows(a),
            *self._inertia_inputs(q, alpha),
            force,
            *mats,
        )
        blocks = None
        if coefficients is not None:
            blocks = sum(c * m for c, m in zip(coefficients, mats, strict=True))
        return self._full(force, q), blocks

    def _inertia_inputs(self, q: np.ndarray, alpha: float) -> tuple:
        """The per-body inputs of the body_inertia kernel at q (alpha: the mass damping, 1/s)."""
        return self._per_body(
            q,
            self.position,
            self.length,
            self.mass,
            self.inertia,
            self.offset_t,
            self.offset_n,
            np.full(self.count, alpha),
        )

    def mass_blocks(self, q: np.ndarray) -> np.ndarray:
        """The bodies' mass matrices (n_bodies, 8, 8) at full coordinates q ((samples,
        n_bodies, 8, 8) of sample rows)."""
        rows = self._rows(q)
        zero = np.zeros_like(rows)
        n = len(rows)
        mass = np.empty((n, N_DOF, N_DOF))
        self.kernels.body_inertia(
            rows,
            zero,
            zero,
            *self._inertia_inputs(q, 0.0),
            np.empty((n, N_DOF)),
            mass,
            None,
            None,
        )
        return mass.reshape(*q.shape[:-1], self.count, N_DOF, N_DOF)

    def gravity_forces(
        self, q: np.ndarray, gravity: tuple[float, float], jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Full generalized gravity force of the bodies and its blocks dQ/dq; sample rows of
        q with gravity components per sample (arrays) give a force per sample (no blocks)."""
        rows = self._rows(q)
        n = len(rows)
        force = np.empty((n, N_DOF))
        matrix = np.empty((n, N_DOF, N_DOF)) if jacobian else None
        if q.ndim == 1:
            gx, gy = np.full(n, gravity[0]), np.full(n, gravity[1])
        else:  # a gravity per sample
            gx, gy = (np.repeat(np.asarray(g, float), self.count) for g in gravity)
        self.kernels.body_gravity(
            rows,
            *self._per_body(q, self.position, self.length, self.mass, self.offset_t, self.offset_n),
            gx,
            gy,
            force,
            matrix,
        )
        return self._full(force, q), matrix

    def states(self, q: np.ndarray, v: np.ndarray | None) -> np.ndarray:
        """[kinetic, gravity potential, x_c, y_c, angle] of every body for sample rows of full
        coordinates q (and rates v): shaped (samples, bodies, 5)."""
        samples, n = len(q), self.count
        rows = np.ascontiguousarray(q[:, self.dofs].reshape(samples * n, N_DOF))
        rates = np.zeros_like(rows) if v is None else v[:, self.dofs].reshape(samples * n, N_DOF)
        gx, gy = self.system.model.gravity
        out = np.empty((samples * n, 5))
        self.kernels.body_energy(
            rows,
            np.ascontiguousarray(rates),
            *(np.tile(x, samples) for x in (self.position, self.length, self.mass, self.inertia)),
            np.tile(self.offset_t, samples),
            np.tile(self.offset_n, samples),
            np.full(samples * n, gx),
            np.full(samples * n, gy),
            out,
        )
        return out.reshape(samples, n, 5)
