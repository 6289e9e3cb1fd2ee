"""Follower and distributed loads: their generalized forces and Jacobians, element by element.

A follower force [Ft, Fn] acts along the unit tangent and normal of the slope at its point,
a distributed load covers every element of its beam, with global components [qx, qy] (a
constant generalized force, like gravity) or local ones [qt, qn] along the tangent and normal
per deformed length (a force linear in the coordinates). The kernels are the generated
element_machines module's; the loads' values are multiplied by their time profiles (the
factors the System computes for every load).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .model import N_DOF

if TYPE_CHECKING:
    from ..kernels import KernelModule


@dataclass(frozen=True)
class _Followers:
    loads: np.ndarray  # index of each follower load in model.loads
    elements: np.ndarray
    positions: np.ndarray
    values: np.ndarray  # (count, 2): [Ft, Fn]


@dataclass(frozen=True)
class _LocalLines:
    loads: np.ndarray  # model load of each loaded element
    elements: np.ndarray
    values: np.ndarray  # (count, 2): [qt, qn] of each loaded element


class LineLoads:
    """The follower and distributed loads of a model."""

    def __init__(self, system: Any, kernels: KernelModule) -> None:
        self.system, self.kernels = system, kernels
        loads = system.model.loads
        followers = [
            (i, system.locate(ld.at), ld.value)
            for i, ld in enumerate(loads)
            if ld.type == "follower"
        ]
        self.followers = _Followers(
            np.array([i for i, _, _ in followers], dtype=np.intp),
            np.array([loc.element for _, loc, _ in followers], dtype=np.intp),
            np.array([loc.position for _, loc, _ in followers]),
            np.array([v for _, _, v in followers], dtype=float).reshape(-1, 2),
        )
        # global distributed loads: a constant full vector at full value, like a point force
        self.global_vectors: list[tuple[int, np.ndarray]] = []
        local: list[tuple[int, int, tuple[float, float]]] = []
        for i, load in enumerate(loads):
            if load.type != "distributed":
                continue
            elements = self.beam_elements(load.beam)
            if load.frame == "local":
                local += [(i, int(k), load.value) for k in elements]
                continue
            out = np.zeros((len(elements), N_DOF))
            kernels.distributed_force(
                system.length[elements],
                np.full(len(elements), load.value[0]),
                np.full(len(elements), load.value[1]),
                out,
            )
            self.global_vectors.append((i, system.scatter(out, system.element_dofs[elements])))
        self.local = _LocalLines(
            np.array([i for i, _, _ in local], dtype=np.intp),
            np.array([k for _, k, _ in local], dtype=np.intp),
            np.array([v for _, _, v in local], dtype=float).reshape(-1, 2),
        )

    def beam_elements(self, beam: str) -> np.ndarray:
        first = self.system.beam_first_element[beam]
        return np.arange(first, first + self.system.model.beam(beam).elements)

    def applied(
        self, q: np.ndarray, factors: np.ndarray, jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Full generalized force Q of the loads at full coordinates q (values times their
        factors) and, optionally, dQ/dq as element blocks (n_elements, 8, 8); sample rows of
        q with factors (samples, loads) give a force per sample (no blocks)."""
        system = self.system
        lead = q.shape[:-1]  # () for one state, (samples,) for sample rows (and factors)
        total = np.zeros((*lead, system.n_full))
        blocks = np.zeros((system.n_elements, N_DOF, N_DOF)) if jacobian else None
        for load, vector in self.global_vectors:
            total += np.asarray(factors[..., load])[..., None] * vector
        for part, call in ((self.followers, self._follower), (self.local, self._local)):
            if len(part.elements) == 0:
                continue
            dofs = system.element_dofs[part.elements]
            e = np.ascontiguousarray(q[..., dofs].reshape(-1, N_DOF))
            scaled = (part.values * factors[..., part.loads][..., None]).reshape(-1, 2)
            force = np.zeros((len(e), N_DOF))
            matrix = np.zeros((len(e), N_DOF, N_DOF)) if jacobian else None
            call(part, e, scaled, force, matrix)
            total += system.scatter(force.reshape(*lead, *dofs.shape), dofs)
            if jacobian:
                np.add.at(blocks, part.elements, matrix)
        return total, blocks

    def _follower(self, part, e, scaled, force, matrix) -> None:
        repeat = len(e) // len(part.elements)
        length = np.tile(self.system.length[part.elements], repeat)
        self.kernels.follower_force(
            e,
            np.tile(part.positions, repeat),
            length,
            scaled[:, 0].copy(),
            scaled[:, 1].copy(),
            force,
            matrix,
        )

    def _local(self, part, e, scaled, force, matrix) -> None:
        repeat = len(e) // len(part.elements)
        length = np.tile(self.system.length[part.elements], repeat)
        self.kernels.distributed_local_force(
            e, length, scaled[:, 0].copy(), scaled[:, 1].copy(), force, matrix
        )
