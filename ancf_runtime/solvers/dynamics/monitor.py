"""The divergence monitor: every candidate state is checked before a step is accepted.

A state is refused when the problem calls it unphysical (NaN or inf, a stretch |r'| > 10), or,
for a model whose energy balance closes (no driven joint), when the total energy
T + U + U_g - W_applied has grown in a way no integrator here may produce: by more than
STEP_GROWTH of the energy scale in one step, or more than TOTAL_GROWTH since the start. With
error control a step may also gain at most `energy_gain` (the error tolerance) of the energy
scale: a larger gain is a local error of the scheme, and the step is retried smaller. The
energy scale is the largest T + U + |U_g - U_g(0)| + |W| seen so far, so it grows with a
blown-up state and the test never trips on round-off at rest. Every integrator here is
dissipative or conservative: a correct run stays far below these bounds (1e-3 of max T at
the default tolerance), a blown-up one passes them within a step.
"""

from __future__ import annotations

import math

import numpy as np

from .problem import NOT_FINITE, DynamicProblem

STEP_GROWTH = 0.1
TOTAL_GROWTH = 0.5


class DivergenceMonitor:
    """Watches the candidate states of one run."""

    def __init__(
        self,
        problem: DynamicProblem,
        q0: np.ndarray,
        v0: np.ndarray,
        t0: float,
        energy_gain: float = math.inf,
    ) -> None:
        self.problem = problem
        self.energy_gain = energy_gain
        #: the kind of the last refusal: "energy_gain" (error control's bound on one step's
        #: gain), "energy_growth", or "state" (the problem's own check)
        self.refusal = ""
        self.watch_energy = bool(problem.balanced)
        self.energy0 = self.previous = 0.0
        self.scale = self._candidate_scale = 0.0
        self._candidate_total = 0.0
        if self.watch_energy:
            e = problem.energies(q0, v0, t0)
            self.energy0 = self.previous = e.total
            self.potential0 = e.potential - e.elastic
            self.floor = float(problem.energy_floor)
            self.scale = self._scale(e, 0.0)

    def _scale(self, e, work: float) -> float:
        gravity = e.potential - e.elastic
        return max(
            self.scale, e.kinetic + abs(e.elastic) + abs(gravity - self.potential0) + abs(work)
        )

    def check(self, q: np.ndarray, v: np.ndarray, t: float, work: float) -> str:
        """ "" for an acceptable candidate, else why it is refused."""
        bad = self.problem.check(q, v, t)
        self.refusal = "state"
        if bad or not self.watch_energy:
            return bad
        e = self.problem.energies(q, v, t)
        total = e.total - work
        scale = max(self._scale(e, work), self.floor)
        self._candidate_total, self._candidate_scale = total, scale
        if not np.isfinite(total):
            return NOT_FINITE
        step_growth, growth = total - self.previous, total - self.energy0
        if step_growth > STEP_GROWTH * scale or growth > TOTAL_GROWTH * scale:
            self.refusal = "energy_growth"
            return energy_reason(growth, step_growth, scale)
        if step_growth > self.energy_gain * scale:
            self.refusal = "energy_gain"
            return gain_reason(step_growth, scale, self.energy_gain)
        return ""

    def accept(self) -> None:
        if self.watch_energy:
            self.previous, self.scale = self._candidate_total, self._candidate_scale


#: A step that alone gains this share of the energy scale jumped from a sound state.
ONE_STEP_JUMP = 0.5


def energy_reason(growth: float, step_growth: float, scale: float) -> str:
    """The monitor's words for an energy that grew (every engine uses them). A jump within
    one step from an accepted state is no slow instability: the step equations had a solution
    far from the motion (measured on a 16-element chain falling at a fixed 1 ms: the tip
    element compressed from |r'| = 1.0 to 0.69 in one step, holding 5.2e6 J; at 0.5 ms, or with
    error control, the same run completes), so the words say that the step did not resolve it."""
    text = (
        f"the total energy T + U + U_g - W grew by {growth:.4g} J since the start "
        f"({step_growth:.3g} J in this step) against an energy scale of {scale:.4g} J: "
        "the integration diverged"
    )
    if step_growth > ONE_STEP_JUMP * scale:
        text += (
            " within this one step, from an accepted state: the step's equations found a "
            "solution far from the motion (where a beam folds or whips faster than the step "
            "resolves)"
        )
    return text


def gain_reason(step_growth: float, scale: float, allowed: float) -> str:
    """The words for a step that gained more energy than error control allows."""
    return (
        f"the step gained {step_growth:.3g} J of energy, more than error_tolerance "
        f"({allowed:g}) x the energy scale {scale:.4g} J"
    )
