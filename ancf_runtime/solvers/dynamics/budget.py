"""How big a dynamic run's stored samples get, known before it starts, and the limit on it.

Samples are stored at t_k = k * every * time_step and at the end (see driver), so their number
is fixed by the settings whatever the step control does. Each sample holds the reduced state
while the run goes, then the full state, its rates, the energies, the probes, the reactions and
(unless [output] fields = false) the section fields in the Result. A run whose estimate exceeds
``max_stored_mb`` is refused before anything is built, so no setting (time_step = 1e-12, say)
can make a run grow until the machine runs out of memory; ``ancf check`` and ``ancf run`` state
the estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ...core.errors import OptionError
from ..settings import DynamicOptions

if TYPE_CHECKING:
    from ...core.probes import Probe
    from ...core.system import System

NUMBER = 8  # bytes of a float64
SAMPLE_OVERHEAD = 256  # bytes of Python objects per sample while the loop stores it
FIELDS = 4  # strain, curvature, N, M: at 2 Gauss points per element and at every node
REACTION_COMPONENTS = 3  # at most: force x, y and a moment (a joint's reaction, a motor's record)
ENERGIES = 7  # kinetic, axial, bending, gravity, external, dissipated, total


@dataclass(frozen=True)
class Budget:
    """The stored samples of a run: how many, and their estimated size in bytes."""

    samples: int
    bytes_per_sample: int

    @property
    def bytes(self) -> int:
        return self.samples * self.bytes_per_sample

    def describe(self) -> str:
        """E.g. "2001 samples, about 1.7 MB"."""
        return f"{self.samples} samples, about {size_text(self.bytes)}"


def size_text(n: float) -> str:
    """Bytes in words: 850 B, 1.7 MB, 2.4 TB."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} B"


def stored_samples(options: DynamicOptions) -> int:
    """The samples a run stores: the initial state, every `every` x time_step, and the end."""
    intervals = options.end_time / (options.every * options.time_step)
    return int(min(math.floor(intervals * (1 + 1e-12)), 1e18)) + 2


def estimate(
    n_full: int,
    n: int,
    elements: int,
    beams: int,
    options: DynamicOptions,
    probe_components: int = 0,
    joints: int = 0,
    fields: bool = True,
) -> Budget:
    """The stored samples of a model of n_full coordinates (n independent) and their size;
    joints: the joints and motors, each recording up to REACTION_COMPONENTS numbers."""
    numbers = 2 + 2 * n  # t, work, q and v while the run goes
    numbers += 1 + 2 * n_full + ENERGIES + probe_components + REACTION_COMPONENTS * joints
    if fields:
        numbers += FIELDS * (3 * elements + beams)  # 2 Gauss points per element, every node
    return Budget(stored_samples(options), numbers * NUMBER + SAMPLE_OVERHEAD)


def check_budget(
    budget: Budget, options: DynamicOptions, names: dict[str, str] | None = None
) -> None:
    """Refuse a run whose samples would exceed options.max_stored_mb; raises OptionError
    (field "every"). names: how the message names the settings, e.g. {"every": "output.every",
    "max_stored_mb": "solver.max_stored_mb"} in a scene's words."""
    limit = options.max_stored_mb * 1e6
    if budget.bytes <= limit:
        return
    names = names or {}
    every, time_step, end_time, most = (
        names.get(k, k) for k in ("every", "time_step", "end_time", "max_stored_mb")
    )
    raise OptionError(
        f"the run would store {budget.samples:.4g} samples of {size_text(budget.bytes_per_sample)}, "
        f"about {size_text(budget.bytes)}, more than {most} = {options.max_stored_mb:g} MB: store "
        f"fewer samples (a larger {every}, now {options.every}; a larger {time_step} or a shorter "
        f"{end_time}), or raise {most}",
        "every",
    )


def system_budget(
    system: System, options: DynamicOptions, probes: tuple[Probe, ...] = (), fields: bool = True
) -> Budget:
    """The Budget of a run of a System with these probes (fields: stored or not)."""
    return estimate(
        system.n_full,
        system.n,
        system.n_elements,
        len(system.model.beams),
        options,
        sum(len(p.components) for p in probes),
        len(system.model.joints) + len(getattr(system.model, "motors", ())),
        fields,
    )
