"""What every converged static state is checked for, whichever path-following drove there.

- an unphysical stretch |r'| > STRETCH_LIMIT, in the dynamic solvers' words (AncfProblem.check);
- its stability: the number of negative eigenvalues of the tangent stiffness (its inertia,
  beyond round-off; see :mod:`.inertia`);
- the verdict on the final state: unstable is a failure unless the caller follows unstable
  branches, and the message names the load factor where stability was lost.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.system import System
from .dynamics.problem import AncfProblem
from .inertia import negative_eigenvalues


def stretch_failure(system: System, qbar: np.ndarray) -> str:
    """Why the state is unphysical (NaN, or a stretch |r'| beyond the limit); "" if it is not."""
    return AncfProblem(system).check(qbar, np.zeros_like(qbar), 0.0)


def negative_count(system: System, storage: np.ndarray) -> int:
    """Negative eigenvalues of the tangent stiffness in `storage` (K phi = omega^2 M phi)."""
    return negative_eigenvalues(system.layout.to_sparse(storage), system.mass)


@dataclass(frozen=True)
class StabilityLoss:
    """Where the path first went from stable to unstable: between two converged samples."""

    last_stable: float  # load factor of the last stable sample
    first_unstable: float  # load factor of the first unstable sample
    negative: int  # negative eigenvalues there


def first_loss(load_factor: np.ndarray, negative: np.ndarray) -> StabilityLoss | None:
    """The first stable -> unstable transition along the samples; None if there is none."""
    for i in range(1, len(negative)):
        if negative[i] > 0 and negative[i - 1] == 0:
            return StabilityLoss(float(load_factor[i - 1]), float(load_factor[i]), int(negative[i]))
    return None


def unstable_final_message(load_factor: np.ndarray, negative: np.ndarray, continuation: str) -> str:
    """Why an unstable final state fails the run: its count and where stability was lost."""
    count = int(negative[-1])
    what = f"{count} negative eigenvalue{'s' if count != 1 else ''}"
    loss = first_loss(load_factor, negative)
    if loss is None:
        where = "it was unstable from the first sample on"
    else:
        where = (
            f"stability was lost between load factor {loss.last_stable:.6g} (stable) and "
            f"{loss.first_unstable:.6g} (unstable)"
        )
    hint = (
        'continuation = "arc-length" to follow the path past a limit point, '
        if continuation != "arc-length"
        else ""
    )
    return (
        f"the final state at load factor {load_factor[-1]:.6g} is unstable: the tangent "
        f"stiffness has {what}; {where}. The equilibrium found lies on an unstable branch "
        f"(for instance a column above its buckling load that stayed straight). Try {hint}a small "
        "imperfection (a side load) to follow a post-buckled branch, or follow_unstable = true "
        "to accept unstable states."
    )
