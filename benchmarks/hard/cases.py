"""The hard cases: each a model, a simulated time, and where one exists its closed form.

Every model is built from a shipped scene (benchmarks.cases) or, for the chain of soft beams,
by benchmarks.cases.soft_chain. `build(formulation)` gives the System and the probes the
answer needs; `answer(result)` measures the physical answer that `reference` predicts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ancf_runtime import Formulation, Probe, Result, System

from .. import cases
from ..references import (
    rigid_pendulum_max_pin_force,
    rotating_bar_stretch,
    rotating_bar_tension,
)

WHIRL_SPEED = 20.0  # rad/s, the whirling beam
WHIRL_REVOLUTIONS = 2  # its window: whole revolutions
SPIN_SPEED = 6.0  # rad/s: scenes/spin_up_beam.toml, above omega_1 = 3.80 rad/s
CHAIN_BEAMS = 3
CHAIN_ELEMENTS = 8  # per beam


@dataclass(frozen=True)
class HardCase:
    """One model of the suite.

    window: simulated time (s), quick: that of --quick; short: the window of the integrators
    that do not suit the case (rk4, adaptive-explicit, radau), quick_short its --quick value.
    answer_name / reference / answer: the physical answer, its closed form and how a run
    measures it (none: no closed form); pin_answer: the same from the magnitudes of the pin
    force alone (what an Exudyn run gives). exudyn: Exudyn's ANCFCable2D can run the model.
    """

    key: str
    title: str
    build: Callable[[Formulation], tuple[System, tuple[Probe, ...]]]
    window: float
    quick: float
    short: float
    quick_short: float
    answer_name: str = ""
    reference: float = math.nan
    answer: Callable[[Result], float] | None = None
    pin_answer: Callable[[np.ndarray], float] | None = None
    exudyn: bool = True

    def end_time(self, quick: bool, short: bool = False) -> float:
        if short:
            return min(self.quick_short if quick else self.short, self.end_time(quick))
        return self.quick if quick else self.window


# ------------------------------------------------------------------------------ answers
def pin_magnitudes(result: Result) -> np.ndarray:
    """|pin force| of every stored sample: the ground reaction of the first joint (N)."""
    force = result.reactions[result.system.model.joint_names()[0]]
    return np.hypot(force[:, 0], force[:, 1])


def largest(magnitudes: np.ndarray) -> float:
    return float(np.max(magnitudes))


def mean(magnitudes: np.ndarray) -> float:
    return float(np.mean(magnitudes))


def largest_pin_force(result: Result) -> float:
    """The largest pin force over the stored samples (N)."""
    return largest(pin_magnitudes(result))


def mean_pin_tension(result: Result) -> float:
    """The mean pin force over the stored samples (N): without gravity, the tension."""
    return mean(pin_magnitudes(result))


def stretch_after_ramp(result: Result) -> float:
    """The mean tip deflection u1 along the clamp's frame once the hub turns steadily (m)."""
    after = result.t > cases.KANE_RAMP + 1.0
    return float(np.mean(result.probes["deflection"][after, 0])) if after.any() else math.nan


# ------------------------------------------------------------------------------ models
def _pendulum(youngs_modulus_factor: float):
    def build(formulation: Formulation):
        system, arm = cases.paper_pendulum(
            youngs_modulus_factor=youngs_modulus_factor, formulation=formulation
        )
        return system, (Probe("tip", "position", arm.end_point),)

    return build


def _whirl(formulation: Formulation):
    system, arm = cases.paper_pendulum(
        formulation=formulation,
        angular_velocity=WHIRL_SPEED,
        settings=["model.gravity=[0.0, 0.0]"],
    )
    return system, (Probe("tip", "position", arm.end_point),)


def _berzeri(elements: int):
    def build(formulation: Formulation):
        system, arm = cases.berzeri_pendulum(elements, formulation)
        return system, (Probe("tip", "position", arm.end_point),)

    return build


def _double(formulation: Formulation):
    system, _, arm2 = cases.double_pendulum(4, formulation)
    return system, (Probe("tip", "position", arm2.end_point),)


def _spin_up(formulation: Formulation):
    _, system = cases.scene_system("spin_up_beam", *cases.formulation_settings(formulation))
    beam = system.model.beams[0]
    probes = (
        Probe("tip", "position", beam.end_point),
        Probe("deflection", "deflection", beam.end_point),
    )
    return system, probes


def _chain(formulation: Formulation):
    system = cases.soft_chain(CHAIN_BEAMS, CHAIN_ELEMENTS, formulation)
    return system, (Probe("tip", "position", system.model.beams[-1].end_point),)


PAPER_MASS = cases.PAPER.mass_per_length * cases.PAPER_LENGTH
PIN_FORCE = rigid_pendulum_max_pin_force(PAPER_MASS, cases.GRAVITY)
WHIRL_WINDOW = WHIRL_REVOLUTIONS * 2 * math.pi / WHIRL_SPEED

CASES = {
    "stiff100": HardCase(
        "stiff100",
        "stiff pendulum, E x 100 (4 elements)",
        _pendulum(1e2),
        2.0,
        1.0,
        0.01,
        0.005,
        "max pin force / (5/2 m g)",
        PIN_FORCE,
        largest_pin_force,
        largest,
    ),
    "stiff1e4": HardCase(
        "stiff1e4",
        "stiff pendulum, E x 1e4 (4 elements)",
        _pendulum(1e4),
        2.0,
        1.0,
        0.001,
        0.0005,
        "max pin force / (5/2 m g)",
        PIN_FORCE,
        largest_pin_force,
        largest,
    ),
    "whirl": HardCase(
        "whirl",
        f"whirling beam, {WHIRL_SPEED:g} rad/s, no gravity (4 elements)",
        _whirl,
        WHIRL_WINDOW,
        WHIRL_WINDOW / WHIRL_REVOLUTIONS,
        0.02,
        0.005,
        "mean pin tension / (rho A w^2 L^2 / 2)",
        rotating_bar_tension(cases.PAPER.mass_per_length, WHIRL_SPEED, cases.PAPER_LENGTH),
        mean_pin_tension,
        mean,
    ),
    "spin_up": HardCase(
        "spin_up",
        f"spin-up beam to {SPIN_SPEED:g} rad/s > omega_1 (scenes/spin_up_beam.toml, 10 elements)",
        _spin_up,
        20.0,
        17.0,
        0.1,
        0.05,
        "mean u1 after the ramp / rigid bar",
        rotating_bar_stretch(
            cases.KANE.mass_per_length, SPIN_SPEED, cases.KANE_LENGTH, cases.KANE.axial_stiffness
        ),
        stretch_after_ramp,
        exudyn=False,
    ),
    "berzeri32": HardCase(
        "berzeri32",
        "Berzeri-Shabana pendulum, 32 elements",
        _berzeri(32),
        20.0,
        3.0,
        0.1,
        0.05,
    ),
    "berzeri64": HardCase(
        "berzeri64",
        "Berzeri-Shabana pendulum, 64 elements",
        _berzeri(64),
        20.0,
        3.0,
        0.05,
        0.02,
    ),
    "double": HardCase(
        "double",
        "double pendulum, 2 x 4 elements (scenes/paper_double_pendulum.toml)",
        _double,
        100.0,
        10.0,
        0.05,
        0.02,
    ),
    "chain": HardCase(
        "chain",
        f"chain of {CHAIN_BEAMS} soft beams (Berzeri's material, {CHAIN_ELEMENTS} elements each)",
        _chain,
        10.0,
        2.0,
        0.1,
        0.05,
    ),
}


# ------------------------------------------------------------------------------ blow-ups
@dataclass(frozen=True)
class BlowUp:
    """A run that must blow up: a 1 m cantilever (EA = 1e6 N) under a load no beam survives."""

    key: str
    title: str
    load: str  # "force" (N, downward at the tip) or "moment" (N m at the tip)
    value: float

    def build(self) -> System:
        from ancf_runtime import Beam, Joint, Load, Model

        model = Model()
        beam = model.add_beam(Beam("beam", (0.0, 0.0), (1.0, 0.0), 4, 1000.0, 1e9, 1e-3, 1e-8))
        model.add_joint(Joint("clamp", beam.start_point))
        value = (0.0, -self.value) if self.load == "force" else self.value
        model.add_load(Load(self.load, beam.end_point, value))
        return System(model)


BLOW_UPS = {
    "force": BlowUp("force", "cantilever, 1e12 N tip force", "force", 1e12),
    "moment": BlowUp("moment", "cantilever, 1e9 N m tip moment", "moment", 1e9),
}
