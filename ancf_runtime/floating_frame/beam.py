"""The floating-frame beam: frame rotation plus modal coordinates, evaluated by the generated
modal kernels."""

from __future__ import annotations

import math

import numpy as np

from .. import kernels
from ..core.model import Model
from .constants import MIN_FE_ELEMENTS
from .reduction import check_supported, kernel_module, reduce_beam, root_joint


class _Row:
    """One-row calls of a kernel with preallocated arrays (the stepping loop's fast path)."""

    def __init__(self, kernel: kernels.Kernel, constants: dict[str, np.ndarray]) -> None:
        self.arrays: dict[str, np.ndarray] = {}
        for name, _, shape, _ in kernel.signature:
            array = np.zeros((1, *shape))
            if name in constants:
                array[...] = np.reshape(constants[name], (1, *shape))
            self.arrays[name] = array
        self.names = [s[0] for s in kernel.signature]
        self.optional = {s[0] for s in kernel.signature if s[3]}
        self._impl, self._c = kernel.impl, kernel.backend == "c"
        self._pointers = [a.ctypes.data for a in self.arrays.values()]
        self._without = [
            None if name in self.optional else p
            for name, p in zip(self.names, self._pointers, strict=True)
        ]
        self.view = {name: a[0] for name, a in self.arrays.items()}

    def __call__(self, optional: bool = False) -> None:
        if self._c:
            self._impl(1, *(self._pointers if optional else self._without))
        else:
            self._impl(
                *(
                    None if (name in self.optional and not optional) else self.arrays[name]
                    for name in self.names
                )
            )


class FloatingFrameBeam:
    """A model's beam as a floating frame plus modes: what the integrators evaluate."""

    def __init__(
        self,
        model: Model,
        beam_name: str | None = None,
        modes: int = 3,
        stiffening: bool = False,
        fe_elements: int | None = None,
        backend: str = "auto",
    ) -> None:
        self.model = model
        self.beam = check_supported(model, beam_name)
        self.joint = root_joint(model, self.beam)
        self.variant = "stiffened" if stiffening else "linear"
        self.fe_elements = int(fe_elements or max(self.beam.elements, MIN_FE_ELEMENTS))
        if self.fe_elements < 1:
            raise ValueError(f"fe_elements must be >= 1, got {fe_elements}")
        self.backend = backend
        self.modal = reduce_beam(
            self.beam, modes, self.variant, self.fe_elements, self.joint.type, backend
        )
        self.n = int(modes)
        self.m = self.n + 1
        self.driven = self.joint.type == "clamp"  # theta prescribed (constant or a rotation)
        self.mode_set = "clamped-free" if self.driven else "pinned-free"
        self.free = slice(0, self.m) if not self.driven else slice(1, self.m)
        self._driven_columns = np.r_[1 : self.m, self.m + 1 : 2 * self.m]  # q and q' in [x, x']
        self.kernel = kernel_module(backend).kernels[f"modal_{modes}"]
        self.constants = {
            "root": np.asarray(self.beam.start, float),
            "beam_length": np.array(self.beam.length),
            "rigid": self.modal.rigid,
            "frequencies_squared": self.modal.frequencies**2,
            "coupling": self.modal.coupling,
            "gravity_modes": self.modal.gravity_modes,
            "tip_modes": self.modal.tip_modes,
            "spin": self.modal.spin.ravel(),
            "gravity_stiffness": self.modal.gravity_stiffness.ravel(),
            "foreshortening": self.modal.foreshortening.ravel(),
        }
        self.row = _Row(self.kernel, self.constants)
        self.row.view["loads"][:2] = model.gravity
        hamiltonian = kernel_module(backend).kernels[f"hamiltonian_{modes}"]
        self.energy_row = _Row(hamiltonian, self.constants)
        self.energy_row.view["loads"][:2] = model.gravity
        self.critical_speed = self.modal.critical_speed

    # ----------------------------------------------------------------- time functions
    def drive(self, t: float) -> tuple[float, float, float]:
        """(theta, theta', theta'') of a clamped root; theta is absolute (reference + rotation)."""
        rotation = self.joint.rotation
        if rotation is None:
            return self.beam.angle, 0.0, 0.0
        theta, rate, acceleration = rotation.angle(t)
        return self.beam.angle + theta, rate, acceleration

    def tip_force(self, t: float) -> np.ndarray:
        total = np.zeros(2)
        for load in self.model.loads:
            total += load.factor(t) * np.asarray(load.value)
        return total

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Undeformed, at the reference angle, rotating at the initial angular velocity."""
        x, v = np.zeros(self.m), np.zeros(self.m)
        if self.driven:
            x[0], v[0], _ = self.drive(0.0)
        else:
            x[0], v[0] = self.beam.angle, self.model.initial_angular_velocity
        return x, v

    # ----------------------------------------------------------------- kernel evaluation
    def evaluate(self, t: float, x: np.ndarray, v: np.ndarray, jacobian: bool = False) -> dict:
        """Outputs of the modal kernel at one state (views into preallocated arrays)."""
        return self._call(self.row, t, x, v, jacobian)

    def energy_terms(
        self, t: float, x: np.ndarray, v: np.ndarray, derivatives: bool = False
    ) -> dict:
        """Outputs of the hamiltonian kernel at one state: E = T + U + U_g - F.r_tip, p = M x',
        dp/dt and, with derivatives, their derivatives in [x, x'] (views, as evaluate)."""
        return self._call(self.energy_row, t, x, v, derivatives)

    def _call(self, row: _Row, t: float, x: np.ndarray, v: np.ndarray, optional: bool) -> dict:
        view = row.view
        view["state"][:] = x
        view["rate"][:] = v
        view["direction"][:] = math.cos(x[0]), math.sin(x[0])
        view["loads"][2:] = self.tip_force(t)
        row(optional)
        return view

    def evaluate_samples(self, t: np.ndarray, x: np.ndarray, v: np.ndarray) -> dict:
        """Modal kernel outputs for many samples at once (energies, tips)."""
        rows = len(t)
        arrays = []
        for name, role, shape, optional in self.kernel.signature:
            if name == "state":
                arrays.append(np.ascontiguousarray(x, float))
            elif name == "rate":
                arrays.append(np.ascontiguousarray(v, float))
            elif name == "direction":
                arrays.append(np.ascontiguousarray(np.c_[np.cos(x[:, 0]), np.sin(x[:, 0])]))
            elif name == "loads":
                forces = np.array([self.tip_force(ti) for ti in t]).reshape(rows, 2)
                gravity = np.tile(self.model.gravity, (rows, 1))
                arrays.append(np.ascontiguousarray(np.c_[gravity, forces]))
            elif role == "input":
                arrays.append(
                    np.ascontiguousarray(np.broadcast_to(self.constants[name], (rows, *shape)))
                )
            else:
                arrays.append(None if optional else np.zeros((rows, *shape)))
        self.kernel(*arrays)
        return {s[0]: a for s, a in zip(self.kernel.signature, arrays, strict=True)}

    def acceleration(self, t: float, xf: np.ndarray, vf: np.ndarray, jacobian: bool = False):
        """Free accelerations and, optionally, their Jacobian in [x_free, v_free]."""
        x, v = self.full_state(t, xf, vf)
        out = self.evaluate(t, x, v, jacobian)
        if not self.driven:
            return out["acceleration"].copy(), (out["jacobian"][0].copy() if jacobian else None)
        _, _, angular_acceleration = self.drive(t)
        a = out["rhs"][1:] - self.modal.coupling * angular_acceleration  # q'' = rhs_q - c theta''
        if not jacobian:
            return a, None
        return a, out["jacobian"][1][1:, self._driven_columns]

    def full_state(self, t: float, xf: np.ndarray, vf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not self.driven:
            return xf, vf
        theta, rate, _ = self.drive(t)
        return np.concatenate(([theta], xf)), np.concatenate(([rate], vf))

    def describe(self) -> dict:
        """Scalars for summaries: variant, modes, frequencies, critical speed."""
        return {
            "formulation": "floating-frame",
            "variant": self.variant,
            "modes": self.n,
            "fe_elements": self.fe_elements,
            "root": self.joint.type + (" (driven)" if self.joint.rotation else ""),
            "frame": "tangent" if self.driven else "mean-axis",
            "mode_set": self.mode_set,
            "frequencies_hz": [float(f) for f in self.modal.frequencies / (2 * math.pi)],
            "critical_speed": self.critical_speed,
        }
