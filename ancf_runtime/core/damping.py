"""Material damping: Kelvin-Voigt retardation times of a beam, and its damping forces.

The axial and bending stresses get a term proportional to the strain rate and the curvature
rate: N = EA (eps + tau_a d eps/dt), M = EI (kappa + tau_b d kappa/dt). A bending mode of
angular frequency omega then has the damping ratio tau_b omega / 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import kernels


@dataclass(frozen=True)
class Damping:
    """Retardation times (s) of the axial and the bending stress; zero: no damping."""

    axial: float = 0.0
    bending: float = 0.0

    def __post_init__(self) -> None:
        for key in ("axial", "bending"):
            value = float(getattr(self, key))
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"damping {key} must be a finite time >= 0 (s), got {value}")
            object.__setattr__(self, key, value)

    @property
    def active(self) -> bool:
        return self.axial > 0 or self.bending > 0


class MaterialDamping:
    """The Kelvin-Voigt damping forces of the damped beams, through each formulation's
    generated damping_force kernel, and mass-proportional damping alpha M v of the beams."""

    def __init__(self, system: Any, backend: str = "auto") -> None:
        self.system = system
        model = system.model
        times = np.zeros((system.n_elements, 2))
        for b, beam in enumerate(model.beams):
            if beam.damping is not None:
                times[system.element_beam == b] = (beam.damping.axial, beam.damping.bending)
        self.axial_time = np.ascontiguousarray(times[:, 0])
        self.bending_time = np.ascontiguousarray(times[:, 1])
        damped = np.flatnonzero(times.any(axis=1))
        self.groups = []  # (damping kernel module, its damped elements) per formulation
        self.sections = []  # the section inputs of each group's elements, as the kernel takes
        for group in system.groups:
            k = np.intersect1d(group.elements, damped)
            if len(k):
                f = group.formulation
                module = kernels.load_damping(f.axial, f.bending, f.quadrature, backend)
                sections = (system.length, system.youngs_modulus, system.area)
                sections += (system.second_moment, self.axial_time, self.bending_time)
                self.groups.append((module, k))
                self.sections.append([x[k] for x in sections])
        self.mass_damping = float(model.mass_damping)

    @property
    def active(self) -> bool:
        return bool(self.groups) or self.mass_damping > 0

    def forces(
        self, q: np.ndarray, v: np.ndarray, coefficients: tuple[float, float] | None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Full damping force at full (q, v) and, with coefficients (c_v, c_q), the element
        blocks c_v dF/dv + c_q dF/dq; sample rows of (q, v) give a force per sample."""
        system = self.system
        samples = q.shape[:-1]  # () for one state, (samples,) for sample rows
        total = np.zeros((*samples, system.n_full))
        if self.mass_damping:
            total += self.mass_damping * (system.full_mass @ v.T).T
        blocks = None
        if coefficients is not None:
            c_v, c_q = coefficients
            blocks = (c_v * self.mass_damping) * system.element_mass
        for (module, k), sections in zip(self.groups, self.sections, strict=True):
            dofs = system.element_dofs[k]
            if samples:
                rows = [np.ascontiguousarray(x[:, dofs].reshape(-1, 8)) for x in (q, v)]
            else:
                rows = [np.ascontiguousarray(q[dofs]), np.ascontiguousarray(v[dofs])]
            force = np.empty((len(rows[0]), 8))
            damping = stiffness = None
            if coefficients is not None:
                damping, stiffness = np.empty((len(k), 8, 8)), np.empty((len(k), 8, 8))
            if samples:
                sections = [np.tile(x, samples[0]) for x in sections]
            module.damping_force(
                *rows,
                *sections,
                force,
                damping,
                stiffness,
            )
            total += system.scatter(force.reshape(*samples, len(k), 8) if samples else force, dofs)
            if coefficients is not None:
                blocks[k] += c_v * damping + c_q * stiffness
        return total, blocks
