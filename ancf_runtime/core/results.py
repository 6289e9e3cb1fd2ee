"""Result of an analysis: states, energies, probes, reactions and solver statistics.

A failed run is a result too: status "failed", its message, and everything computed before.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .probes import Probe, energies, evaluate_probe
from .reactions import ground_reactions
from .system import System


@dataclass
class SolverStats:
    steps: int = 0
    rejected_steps: int = 0  # of which:
    rejected_newton: int = 0  # Newton failed (or an explicit step was refused)
    rejected_error: int = 0  # the local error estimate was above the tolerance
    rejected_monitor: int = 0  # the divergence monitor refused the state (error control)
    newton_iterations: int = 0
    factorizations: int = 0
    jacobian_evaluations: int = 0
    force_evaluations: int = 0
    wall_time: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass
class Result:
    """What every analysis returns. `time` is t (s), or the load factor for static runs."""

    analysis: str
    system: System
    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray | None
    stats: SolverStats
    status: str = "ok"
    message: str = ""
    method: str = ""
    energy: dict[str, np.ndarray] = field(default_factory=dict)
    probes: dict[str, np.ndarray] = field(default_factory=dict)
    probe_specs: tuple[Probe, ...] = ()
    reactions: dict[str, np.ndarray] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def t(self) -> np.ndarray:
        return self.time

    def arrays(self) -> dict[str, np.ndarray]:
        """Flat name -> array map, as written to result.npz."""
        out: dict[str, np.ndarray] = {
            "load_factor" if self.analysis == "static" else "t": self.time,
            "q": self.q,
        }
        if self.qd is not None:
            out["qd"] = self.qd
        for name, values in self.energy.items():
            out[f"energy_{name}"] = values
        for name, values in self.probes.items():
            out[f"probe_{name}"] = values
        for name, values in self.reactions.items():
            out[f"reaction_{name}"] = values
        for name, values in self.extra.items():
            if isinstance(values, np.ndarray):
                out[name] = values
        return out


def build_result(
    analysis: str,
    system: System,
    time: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray | None,
    stats: SolverStats,
    *,
    probes: tuple[Probe, ...] = (),
    external_work: np.ndarray | None = None,
    dissipated_work: np.ndarray | None = None,
    with_reactions: bool = True,
    status: str = "ok",
    message: str = "",
    method: str = "",
    extra: dict[str, Any] | None = None,
) -> Result:
    """Assemble a Result: energies and probes from the stored states in vectorized kernel calls."""
    time = np.asarray(time, float)
    q = np.asarray(q, float).reshape(len(time), system.n_full)
    if qd is not None:
        qd = np.asarray(qd, float).reshape(len(time), system.n_full)
    energy = energies(system, q, qd) if len(time) else {}
    if energy:
        work = np.zeros(len(time)) if external_work is None else np.asarray(external_work, float)
        energy["external"] = work
        dissipated = (
            np.zeros(len(time)) if dissipated_work is None else np.asarray(dissipated_work, float)
        )
        energy["dissipated"] = dissipated
        energy["total"] = (
            energy["kinetic"]
            + energy["axial"]
            + energy["bending"]
            + energy["gravity"]
            - work
            + dissipated
        )
    probe_values = (
        {p.name: evaluate_probe(system, p, q, qd, time) for p in probes} if len(time) else {}
    )
    reactions = {}
    if analysis in ("static", "dynamic") and with_reactions:
        reactions = ground_reactions(
            system, time, q, analysis == "dynamic", analysis == "static", qd
        )
    return Result(
        analysis,
        system,
        time,
        q,
        qd,
        stats,
        status,
        message,
        method,
        energy,
        probe_values,
        tuple(probes),
        reactions,
        extra or {},
    )
