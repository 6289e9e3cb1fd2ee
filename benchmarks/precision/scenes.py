"""The scenes of the work-precision benchmark: ours from the shipped scenes, Exudyn's from ours."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from ancf_runtime import Model, Probe, System

from ..cases import EXUDYN_MODEL, berzeri_pendulum, double_pendulum, paper_pendulum

try:
    from .. import exudyn_peer as peer
except ImportError as _error:  # exudyn not installed: our side only
    peer = None
    PEER_MISSING = f"{_error} (pip install exudyn)"
else:
    PEER_MISSING = ""

# Both codes: engineering strain, Reissner's curvature, full quadrature (see exudyn_peer.py).
FORMULATION = EXUDYN_MODEL


@dataclass(frozen=True)
class Scene:
    """A model of the benchmark (its first beam pinned at its start, revolutes joining beams end
    to start, the tip at the end of the last beam), the simulated time and, if any, the
    tolerances of the adaptive-explicit runs."""

    key: str
    title: str
    build: Callable[[str], System]  # backend -> our System of the model
    end_time: float
    adaptive_tolerances: tuple[float, ...] = ()

    @cached_property
    def model(self) -> Model:
        return self.build("auto").model

    @property
    def elements(self) -> int:
        return sum(b.elements for b in self.model.beams)

    def spec(self) -> dict[str, Any]:
        """What the scene is, for the reference cache's key."""
        model = self.model
        fields = ("name", "start", "end", "elements", "density", "youngs_modulus", "area")
        beams = [{f: getattr(b, f) for f in (*fields, "second_moment")} for b in model.beams]
        return {
            "key": self.key,
            "title": self.title,
            "beams": beams,
            "end_time": self.end_time,
            "revolutes": revolutes(model),
            "gravity": model.gravity,
            "adaptive_tolerances": self.adaptive_tolerances,
            "formulation": dataclasses.asdict(FORMULATION),
        }


SCENES = {
    "pendulum4": Scene(
        "pendulum4",
        "paper pendulum, 4 elements",
        lambda backend: paper_pendulum(4, formulation=FORMULATION, backend=backend)[0],
        2.0,
        # adaptive-explicit is not swept here: its step is held at the axial stability limit
        # (~2e5 steps per run, 100-900 s in the Python loop: measured 2026-12-14 and -15)
    ),
    "pendulum16": Scene(
        "pendulum16",
        "paper pendulum, 16 elements",
        lambda backend: paper_pendulum(16, formulation=FORMULATION, backend=backend)[0],
        2.0,
    ),
    "double": Scene(
        "double",
        "double pendulum, 2 x 4 elements",
        lambda backend: double_pendulum(4, FORMULATION, backend=backend)[0],
        2.0,
    ),
    "berzeri": Scene(
        "berzeri",
        "Berzeri-Shabana flexible pendulum, 8 elements",
        lambda backend: berzeri_pendulum(8, FORMULATION, backend=backend)[0],
        1.0,
        adaptive_tolerances=(1e-3, 1e-5, 1e-7),
    ),
    "pendulum64": Scene(
        "pendulum64",
        "paper pendulum, 64 elements",
        lambda backend: paper_pendulum(64, formulation=FORMULATION, backend=backend)[0],
        2.0,
    ),
}
DEFAULT_SCENES = ("pendulum4", "pendulum16", "double", "berzeri", "pendulum64")


def build_ours(scene: Scene, backend: str = "c") -> tuple[System, tuple[Probe, ...]]:
    """Our System of a scene and the tip probes (position, velocity)."""
    system = scene.build(backend)
    tip = system.model.beams[-1].end_point
    return system, (Probe("tip", "position", tip), Probe("tip_velocity", "velocity", tip))


def revolutes(model: Model) -> tuple[tuple[int, int], ...]:
    """(a, b): a revolute joins the end of beam a to the start of beam b."""
    index = {b.name: i for i, b in enumerate(model.beams)}
    return tuple(
        (index[j.at.beam], index[j.other.beam]) for j in model.joints if j.type == "revolute"
    )


def exudyn_of(model: Model, initial_rates: Any = None, states: bool = False) -> Any:
    """A model in Exudyn: ANCFCable2D beams, the pin and the revolutes (its first beam pinned
    at its start, revolutes joining beams end to start); initial_rates and states as in
    exudyn_peer.build."""
    first = model.joints[0]
    assert first.type == "pin" and first.at == model.beams[0].start_point, first
    beams = tuple(
        peer.CableBeam(
            b.start, b.end, b.elements, b.density, b.youngs_modulus, b.area, b.second_moment
        )
        for b in model.beams
    )
    return peer.build(
        beams, model.gravity, revolutes(model), initial_rates=initial_rates, states=states
    )


def build_exudyn(scene: Scene) -> Any:
    """The same model in Exudyn: ANCFCable2D beams, the pin and the revolutes."""
    return exudyn_of(scene.model)


def exudyn_settings(scene: Scene, **changes: Any) -> Any:
    """The benchmark's Exudyn settings; the faster linear solver for the size (measured)."""
    return settings_for(scene.model, **changes)


def settings_for(model: Model, **changes: Any) -> Any:
    """The benchmark's Exudyn settings for a model: EXUdense up to 24 coordinates, else
    EigenSparse (measured faster there)."""
    coordinates = sum(4 * (b.elements + 1) for b in model.beams)
    solver = "EXUdense" if coordinates <= 24 else "EigenSparse"
    return dataclasses.replace(peer.ExudynSettings(linear_solver=solver), **changes)
