"""The data of a Result: states, energies, probes, reactions, fields, statistics, and how they
are stored (arrays and metadata) and read back. core.results adds the methods for people.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from . import quantities, serialize
from .fields import Fields, compute_fields
from .probes import Probe
from .quantities import Quantity

if TYPE_CHECKING:
    from .system import System


@dataclass
class SolverStats:
    """Counts of the solver's work; wall_time in s (the solver's own time, no result assembly)."""

    steps: int = 0
    rejected_steps: int = 0  # of which:
    rejected_newton: int = 0  # Newton failed (or an explicit step was refused)
    rejected_error: int = 0  # the local error estimate was above the tolerance
    rejected_monitor: int = 0  # the divergence monitor refused the state (error control)
    takeovers: int = 0  # windows where the energy-conserving scheme took over (takeover.py)
    newton_iterations: int = 0
    factorizations: int = 0
    jacobian_evaluations: int = 0
    force_evaluations: int = 0
    wall_time: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass(repr=False)
class ResultData:
    """The arrays and metadata of a Result (see Result), and how they are stored and read."""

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
    title: str = ""
    stored_fields: Fields | None = field(default=None, compare=False)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def t(self) -> np.ndarray:
        return self.time

    @property
    def abscissa_name(self) -> str:
        """ "t" (s), or "load factor" for static runs."""
        return "load factor" if self.analysis == "static" else "t"

    @property
    def reached(self) -> float:
        """The last time (s) or load factor of the samples (nan without samples)."""
        return float(self.time[-1]) if len(self.time) else float("nan")

    @property
    def fields(self) -> Fields:
        """Axial strain, curvature, N and M at the Gauss points of every element and smoothed
        at the nodes, for every sample (computed on first use from q)."""
        if self.stored_fields is None:
            self.stored_fields = compute_fields(self.system, self.q)
        return self.stored_fields

    def arrays(self, fields: bool = True) -> dict[str, np.ndarray]:
        """Flat name -> array map, as written to result.npz (fields: with the section fields)."""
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
        if fields and len(self.time):
            out.update(self.fields.arrays())
        return out

    def quantities(self, fields: bool = True) -> dict[str, Quantity]:
        """The unit, dimensions and component labels of every array (core.quantities)."""
        probes = {p.name: p for p in self.probe_specs}
        joints = dict(zip(self.system.model.joint_names(), self.system.model.joints, strict=True))
        described = {name: joint.describe() for name, joint in joints.items()}
        return {
            name: quantities.describe(name, values, len(self.time), probes, described)
            for name, values in self.arrays(fields).items()
        }

    def notes(self) -> dict[str, Any]:
        """The solver's scalar notes (strings, numbers, booleans) from extra."""
        return {k: v for k, v in self.extra.items() if isinstance(v, (str, int, float, bool))}

    # ------------------------------------------------------------------ storage
    def metadata(self, fields: bool = True) -> dict[str, Any]:
        """JSON-able description that, with arrays(fields), rebuilds the Result (from_arrays)."""
        return {
            "analysis": self.analysis,
            "status": self.status,
            "message": self.message,
            "method": self.method,
            "title": self.title,
            "statistics": self.stats.as_dict(),
            "probes": [serialize.to_data(p) for p in self.probe_specs],
            "notes": self.notes(),
            "model": serialize.model_to_data(self.system.model),
            "arrays": {
                name: {
                    "unit": q.units_text,
                    "dims": list(q.dims),
                    "components": list(q.components),
                    "description": q.description,
                }
                for name, q in self.quantities(fields).items()
            },
        }

    @classmethod
    def from_arrays(
        cls, arrays: dict[str, np.ndarray], metadata: dict[str, Any], backend: str = "numpy"
    ) -> ResultData:
        """The Result that arrays() and metadata() described; its System is rebuilt from the
        stored model (backend: of the rebuilt kernels, NumPy by default: nothing compiles)."""
        from .system import System

        arrays = dict(arrays)
        system = System(serialize.model_from_data(metadata["model"]), backend)
        specs = tuple(serialize.from_data(p) for p in metadata.get("probes", []))
        analysis = metadata["analysis"]
        time = arrays.pop("load_factor" if analysis == "static" else "t")
        stored = Fields.from_arrays(arrays, tuple(b.name for b in system.model.beams))
        for name in list(arrays):
            if name.startswith(("gauss_", "nodal_")):
                arrays.pop(name)

        def take(prefix: str) -> dict[str, np.ndarray]:
            names = [n for n in arrays if n.startswith(prefix)]
            return {n.removeprefix(prefix): arrays.pop(n) for n in names}

        q, qd = arrays.pop("q"), arrays.pop("qd", None)
        energy, probes, reactions = take("energy_"), take("probe_"), take("reaction_")
        return cls(
            analysis,
            system,
            time,
            q,
            qd,
            SolverStats(**metadata.get("statistics", {})),
            metadata.get("status", "ok"),
            metadata.get("message", ""),
            metadata.get("method", ""),
            energy,
            probes,
            specs,
            reactions,
            {**arrays, **metadata.get("notes", {})},
            metadata.get("title", ""),
            stored,
        )
