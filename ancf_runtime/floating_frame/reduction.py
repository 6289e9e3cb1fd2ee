"""The floating-frame beam's modal reduction: a Hermite FE beam reduced to its lowest modes,
and the scene checks of what the model can run."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
import scipy.linalg

from .. import kernels
from ..core.model import Beam, Joint, Model
from .constants import MAX_MODES, MODULE, UNSUPPORTED_PROBES


@cache
def kernel_module(backend: str = "auto") -> kernels.KernelModule:
    """The generated floating-frame kernels (NumPy or C)."""
    return kernels.load_module(MODULE, backend)


# --------------------------------------------------------------------------- scene checks
def root_joint(model: Model, beam: Beam) -> Joint:
    joints = [j for j in model.joints if beam.name in (j.at.beam, getattr(j.other, "beam", None))]
    if any(not j.grounded for j in joints):
        raise ValueError(
            f"beam {beam.name!r}: the floating-frame model does not support beam-to-beam joints "
            "(revolute, weld); use ANCF for this beam"
        )
    if len(joints) != 1:
        raise ValueError(
            f"beam {beam.name!r}: the floating-frame model needs exactly one pin or clamp at the "
            f"beam's start, found {len(joints)} joints"
        )
    joint = joints[0]
    if abs(joint.at.arc_length) > 1e-12 * beam.length:
        raise ValueError(
            f"beam {beam.name!r}: the floating frame is attached at the beam's start; the "
            f"{joint.type} is at {joint.at} (swap the beam's start and end)"
        )
    return joint


def check_supported(model: Model, beam_name: str | None = None, probes: tuple = ()) -> Beam:
    """The beam the floating-frame model can simulate, or a ValueError naming what it cannot."""
    model.validate()
    if len(model.beams) != 1:
        names = ", ".join(b.name for b in model.beams)
        raise ValueError(
            f"the floating-frame model simulates one beam; this model has {len(model.beams)} "
            f"({names}). Systems of beams need ANCF"
        )
    beam = model.beams[0] if beam_name is None else model.beam(beam_name)
    if beam.curved:
        raise ValueError("the floating-frame model's beam is straight; a curved beam needs ANCF")
    if model.has_machines or any(j.type == "slider" for j in model.joints):
        raise ValueError(
            "the floating-frame model has no damping, bodies, motors, sliders, follower or "
            "distributed loads; use ANCF for this model"
        )
    joint = root_joint(model, beam)
    if joint.type == "clamp" and model.initial_angular_velocity != 0.0:
        raise ValueError(
            "initial angular_velocity needs a pin: a clamp fixes (or prescribes) the rotation"
        )
    for load in model.loads:
        at_tip = abs(load.at.arc_length - beam.length) <= 1e-12 * beam.length
        if load.type != "force" or not at_tip:
            raise ValueError(
                f"the floating-frame model takes gravity and point forces at the free end "
                f"({beam.name}.end) only, not a {load.type} at {load.at}"
            )
    for probe in probes:
        if probe.type in UNSUPPORTED_PROBES:
            raise ValueError(
                f"probe {probe.name!r}: {probe.type} is not defined in the floating-frame model "
                "(its centre line is inextensible)"
            )
        if probe.type == "deflection" and probe.frame not in (None, beam.start_point):
            raise ValueError(
                f"probe {probe.name!r}: the floating-frame deflection is taken in the frame of "
                f"the beam's start; frame {probe.frame} is not supported"
            )
    return beam


# --------------------------------------------------------------------------- the reduced model
@dataclass(frozen=True)
class Modal:
    """The n-mode model: modal invariants (kernel inputs) and the FE mode shapes."""

    frequencies: np.ndarray  # rad/s
    shapes: np.ndarray  # (2 (ne + 1), n): nodal [w, w'] of each mode, root included
    rigid: np.ndarray  # [mass, first moment, polar moment]
    coupling: np.ndarray
    gravity_modes: np.ndarray
    tip_modes: np.ndarray
    spin: np.ndarray  # (n, n)
    gravity_stiffness: np.ndarray
    foreshortening: np.ndarray  # tip: u(L) = -1/2 q^T foreshortening q
    element_foreshortening: np.ndarray  # (ne, 4, 4)

    @property
    def critical_speed(self) -> float:
        """Lowest spin rate at which K + theta'^2 spin loses definiteness (inf: never)."""
        stiffness = np.diag(self.frequencies**2)
        softening = scipy.linalg.eigh(-self.spin, stiffness, eigvals_only=True)
        largest = float(softening.max())
        return 1.0 / math.sqrt(largest) if largest > 0 else math.inf


def _element_invariants(beam: Beam, elements: int, variant: str, backend: str) -> dict:
    length = beam.length / elements
    ones = np.ones(elements)
    out = {
        name: np.zeros((elements, *shape))
        for name, role, shape, _ in kernel_module(backend).kernels[f"element_{variant}"].signature
        if role == "output"
    }
    kernel_module(backend).kernels[f"element_{variant}"](
        length * ones,
        length * np.arange(elements),
        beam.length * ones,
        beam.density * ones,
        beam.area * ones,
        beam.youngs_modulus * ones,
        beam.second_moment * ones,
        *out.values(),
    )
    return out


def reduce_beam(
    beam: Beam, modes: int, variant: str, elements: int, root: str, backend: str
) -> Modal:
    """Assemble the Hermite FE beam and keep its `modes` lowest elastic modes.

    root "clamp": clamped-free modes (w(0) = w'(0) = 0), the frame is the tangent at the root.
    root "pin": pinned-free modes (w(0) = 0) without the rigid rotation w = x; they are
    mass-orthogonal to it, so the frame is the mean axis of the rotation (Buckens) and the
    coupling c = int rho A x phi vanishes: M(q) = diag(J(q), I). (In the tangent frame a free
    theta leaves only J0 - c.c, 0.1 % of J0 with 3 modes, which the second-order foreshortening
    term makes indefinite at moderate deflection.)
    """
    inv = _element_invariants(beam, elements, variant, backend)
    n_dof = 2 * (elements + 1)
    free = np.arange(2 if root == "clamp" else 1, n_dof)
    rigid_modes = 0 if root == "clamp" else 1
    if (
        isinstance(modes, bool)
        or int(modes) != modes
        or not 1 <= modes <= min(MAX_MODES, len(free) - rigid_modes)
    ):
        raise ValueError(
            f"modes must be 1 to {min(MAX_MODES, len(free) - rigid_modes)} (kernels exist for "
            f"up to {MAX_MODES}), got {modes}"
        )
    dofs = 2 * np.arange(elements)[:, None] + np.arange(4)[None, :]

    def matrix(name: str) -> np.ndarray:
        total = np.zeros((n_dof, n_dof))
        np.add.at(total, (dofs[:, :, None], dofs[:, None, :]), inv[name])
        return total

    def vector(name: str) -> np.ndarray:
        total = np.zeros(n_dof)
        np.add.at(total, dofs, inv[name])
        return total

    mass, stiffness = matrix("mass"), matrix("stiffness")
    squared, shapes_free = scipy.linalg.eigh(
        stiffness[np.ix_(free, free)],
        mass[np.ix_(free, free)],
        subset_by_index=[0, modes + rigid_modes - 1],
    )
    squared, shapes_free = squared[rigid_modes:], shapes_free[:, rigid_modes:]
    shapes = np.zeros((n_dof, modes))
    shapes[free] = shapes_free * np.sign(shapes_free[-2])  # tip deflection positive

    def project(name: str) -> np.ndarray:
        return shapes.T @ matrix(name) @ shapes

    return Modal(
        frequencies=np.sqrt(squared),
        shapes=shapes,
        rigid=inv["rigid"].sum(axis=0),
        coupling=shapes.T @ vector("coupling"),
        gravity_modes=shapes.T @ vector("gravity_modes"),
        tip_modes=shapes[-2].copy(),
        spin=project("spin"),
        gravity_stiffness=project("gravity_stiffness"),
        foreshortening=project("foreshortening"),
        element_foreshortening=inv["foreshortening"],
    )
