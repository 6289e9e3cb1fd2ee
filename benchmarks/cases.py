"""The models of the benchmarks and the tests, built from the shipped scenes wherever one exists.

    system, arm = paper_pendulum(elements=16, youngs_modulus_factor=0.1)

loads scenes/paper_pendulum.toml with the --set overrides `beams.arm.elements=16`,
`beams.arm.youngs_modulus=6895000000.0` (and the material's other values, unchanged) and builds
its System, so that a benchmark, a test and `ancf run scenes/paper_pendulum.toml --set ...` run
the same model. The materials below are read
from the scenes too; only the unit cantilever's material and the models no scene describes are
written here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace

from ancf_runtime import Beam, Formulation, Joint, Model, Rotation, System, load_scene
from ancf_runtime.app.scene import Scene
from ancf_runtime.core.bodies import Body
from ancf_runtime.core.damping import Damping
from ancf_runtime.core.model import MAX_ELEMENTS, Load, Point
from ancf_runtime.core.motors import Motor
from ancf_runtime.core.profiles import Constant

from . import REPO_ROOT

SCENES = REPO_ROOT / "scenes"

PAPER_MODEL = Formulation("green-lagrange", "average-strain", "full")  # Guo & Zhao, eq. (2)-(3)
DEFAULT_MODEL = Formulation("green-lagrange", "exact", "full")
REDUCED_MODEL = Formulation("green-lagrange", "exact", "reduced")
REISSNER_MODEL = Formulation("green-lagrange", "reissner", "full")
ENGINEERING_MODEL = Formulation("engineering", "exact", "full")
EXUDYN_MODEL = Formulation("engineering", "reissner", "full")  # Exudyn's ANCFCable2D


# ================================================================================ scenes
def toml_value(value) -> str:
    """A value as TOML text for a --set override (floats by repr, so they round-trip exactly)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, Rotation):
        return toml_value(asdict(value))
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    return "[" + ", ".join(toml_value(v) for v in value) + "]"


def setting(key: str, value) -> str:
    """One --set override, `key=value`."""
    return f"{key}={toml_value(value)}"


def formulation_settings(formulation: Formulation) -> list[str]:
    """The [model] overrides that select an element formulation."""
    return [setting(f"model.{k}", v) for k, v in asdict(formulation).items() if v is not None]


def scene(name: str, *overrides: str) -> Scene:
    """scenes/<name>.toml with --set style overrides ("beams.arm.elements=16")."""
    return load_scene(SCENES / f"{name}.toml", list(overrides))


def scene_system(name: str, *overrides: str, backend: str = "auto") -> tuple[Scene, System]:
    """A shipped scene with overrides, and the System of its model."""
    loaded = scene(name, *overrides)
    return loaded, System(loaded.model, backend)


# ============================================================================== materials
@dataclass(frozen=True)
class Material:
    """A beam's density (kg/m^3), Young's modulus (Pa), area (m^2) and second moment (m^4)."""

    density: float
    youngs_modulus: float
    area: float
    second_moment: float

    @classmethod
    def of(cls, beam: Beam) -> Material:
        return cls(beam.density, beam.youngs_modulus, beam.area, beam.second_moment)

    @property
    def axial_stiffness(self) -> float:
        return self.youngs_modulus * self.area

    @property
    def bending_stiffness(self) -> float:
        return self.youngs_modulus * self.second_moment

    @property
    def mass_per_length(self) -> float:
        return self.density * self.area

    def stiffer(self, factor: float) -> Material:
        return replace(self, youngs_modulus=self.youngs_modulus * factor)

    def params(self) -> dict[str, float]:
        """The Beam keywords: Beam(name, start, end, elements, **material.params())."""
        return asdict(self)

    def settings(self, beam: str) -> list[str]:
        """The overrides that give beams.<beam> this material."""
        return [setting(f"beams.{beam}.{k}", v) for k, v in asdict(self).items()]

    def beam(self, name: str, start, end, elements: int) -> Beam:
        return Beam(name, start, end, elements, **self.params())


_PAPER = scene("paper_pendulum").model
_PAPER_ARM = _PAPER.beam("arm")
_BERZERI_ARM = scene("berzeri_pendulum").model.beam("arm")
_SPIN_UP = scene("spin_up_beam").model
_KANE_CLAMP = _SPIN_UP.joints[0].rotation

PAPER = Material.of(_PAPER_ARM)  # Guo & Zhao, example 1 (aluminium)
PAPER_SOFT = PAPER.stiffer(0.1)  # E = 6.895 GPa, scenes/paper_pendulum_soft.toml
PAPER_LENGTH = _PAPER_ARM.length  # 1.8 m
GRAVITY = -_PAPER.gravity[1]  # 9.81 m/s^2, every scene's
BERZERI = Material.of(_BERZERI_ARM)  # Berzeri & Shabana (2000)
BERZERI_LENGTH = _BERZERI_ARM.length  # 1.2 m
# Kane, Ryan & Banerjee (1987): rho A = 1.2 kg/m, EI = 14000 N m^2, here with EA = 2.8e7 N.
KANE = Material.of(_SPIN_UP.beams[0])
KANE_LENGTH = _SPIN_UP.beams[0].length  # 10 m
KANE_RAMP = _KANE_CLAMP.ramp_time  # 15 s
# One element of the paper's beam (0.45 m), with E = 70 GPa: the kernels' test element.
KERNEL_ELEMENT = replace(PAPER, youngs_modulus=7.0e10)
KERNEL_ELEMENT_LENGTH = PAPER_LENGTH / 4


def unit_material(axial_ratio: float) -> Material:
    """EI = 1 N m^2 and rho A = 1 kg/m with EA L^2 / EI = axial_ratio for L = 1 m."""
    return Material(1.0 / axial_ratio, 1.0, axial_ratio, 1.0)


# ================================================================================ models
def _beam_scene(
    name: str,
    beam: str,
    elements: int | None,
    formulation: Formulation | None,
    material: Material | None,
    settings: Sequence[str],
    backend: str,
) -> System:
    """scenes/<name>.toml with one beam's elements, formulation and material set."""
    overrides = list(formulation_settings(formulation) if formulation else [])
    if elements is not None:
        overrides.append(setting(f"beams.{beam}.elements", elements))
    if material is not None:
        overrides += material.settings(beam)
    return scene_system(name, *overrides, *settings, backend=backend)[1]


def paper_pendulum(
    elements: int = 4,
    youngs_modulus_factor: float = 1.0,
    formulation: Formulation = DEFAULT_MODEL,
    *,
    material: Material | None = None,
    angular_velocity: float = 0.0,
    settings: Sequence[str] = (),
    backend: str = "auto",
) -> tuple[System, Beam]:
    """Guo & Zhao's example 1 (scenes/paper_pendulum.toml): a beam pinned at its start, released
    horizontal under gravity. material replaces the scene's; angular_velocity starts it turning
    rigidly about the pin; settings are further --set overrides of the scene."""
    material = (material or PAPER).stiffer(youngs_modulus_factor)
    extra = [setting("initial.angular_velocity", angular_velocity)] if angular_velocity else []
    system = _beam_scene(
        "paper_pendulum", "arm", elements, formulation, material, [*extra, *settings], backend
    )
    return system, system.model.beam("arm")


def berzeri_pendulum(
    elements: int = 8, formulation: Formulation = DEFAULT_MODEL, *, backend: str = "auto"
) -> tuple[System, Beam]:
    """Berzeri & Shabana's very flexible pendulum (scenes/berzeri_pendulum.toml, E = 0.7 MPa)."""
    system = _beam_scene("berzeri_pendulum", "arm", elements, formulation, None, (), backend)
    return system, system.model.beam("arm")


def double_pendulum(
    elements: int = 4, formulation: Formulation = DEFAULT_MODEL, *, backend: str = "auto"
) -> tuple[System, Beam, Beam]:
    """Guo & Zhao's example 2 (scenes/paper_double_pendulum.toml): two beams, pinned at A and
    joined by a revolute at B, released horizontal; `elements` per beam."""
    overrides = [*formulation_settings(formulation)]
    overrides += [setting(f"beams.{b}.elements", elements) for b in ("arm1", "arm2")]
    _, system = scene_system("paper_double_pendulum", *overrides, backend=backend)
    return system, system.model.beam("arm1"), system.model.beam("arm2")


def spin_up_beam(
    angular_velocity: float = 6.0, elements: int = 10, ramp_time: float = KANE_RAMP
) -> tuple[System, Beam]:
    """Kane et al. (1987), scenes/spin_up_beam.toml: a beam clamped to a hub that spins up to
    `angular_velocity` in `ramp_time`, no gravity."""
    rotation = Rotation("spin-up", angular_velocity, ramp_time)
    return clamped_beam(KANE, KANE_LENGTH, elements, rotation=rotation, scene_name="spin_up_beam")


def clamped_beam(
    material: Material,
    length: float,
    elements: int,
    *,
    rotation: Rotation | None = None,
    gravity: tuple[float, float] | None = None,
    scene_name: str = "cantilever_modes",
) -> tuple[System, Beam]:
    """A straight beam along x clamped at its start, without loads (scenes/cantilever_modes.toml;
    with `rotation`, a clamp driven as in scenes/spin_up_beam.toml)."""
    overrides = [setting("beams.beam.end", [length, 0.0]), setting("beams.beam.elements", elements)]
    overrides += material.settings("beam")
    if rotation is not None:
        overrides.append(setting("joints[0].rotation", rotation))
    if gravity is not None:
        overrides.append(setting("model.gravity", list(gravity)))
    _, system = scene_system(scene_name, *overrides)
    return system, system.model.beam("beam")


def cantilever(
    elements: int,
    formulation: Formulation = DEFAULT_MODEL,
    *,
    axial_ratio: float = 1e8,
    force: float = 0.0,
    moment: float = 0.0,
    support: str = "clamp",
) -> tuple[System, Beam]:
    """A unit beam (L = 1 m, EI = 1 N m^2, rho A = 1 kg/m) with EA L^2 / EI = axial_ratio.

    `force` is P L^2 / EI of a downward tip force (scenes/cantilever_elastica.toml) and `moment`
    is M L / EI of a counter-clockwise tip moment (scenes/cantilever_rollup.toml); without
    either, scenes/cantilever_modes.toml. For a rectangular section axial_ratio = 12 (L/h)^2.
    """
    if force and moment:
        raise ValueError("a tip force or a tip moment, not both")
    overrides = [*formulation_settings(formulation), setting("joints[0].type", support)]
    if force:
        name = "cantilever_elastica"
        overrides.append(setting("loads[0].value", [0.0, -force]))
    elif moment:
        name = "cantilever_rollup"
        overrides.append(setting("loads[0].value", moment))
    else:
        name = "cantilever_modes"
    material = unit_material(axial_ratio)
    overrides += [setting("beams.beam.elements", elements), *material.settings("beam")]
    _, system = scene_system(name, *overrides)
    return system, system.model.beam("beam")


def moment_pendulum(elements: int = 4) -> tuple[System, Beam]:
    """The soft paper pendulum (scenes/paper_pendulum.toml, E = 6.895 GPa) under three moments:
    2 N m at its tip, a ramp to -1.5 N m over 0.1 s at 0.3 L and 0.5 + sin(6 pi t) N m at 0.7 L."""
    length = PAPER_LENGTH
    loads = [
        {"type": "moment", "at": "arm.end", "value": 2.0},
        {
            "type": "moment",
            "at": f"arm@{0.3 * length!r}",
            "value": -1.5,
            "time": {"profile": "ramp", "duration": 0.1},
        },
        {
            "type": "moment",
            "at": f"arm@{0.7 * length!r}",
            "value": 1.0,
            "time": {"profile": "harmonic", "frequency": 3.0, "mean": 0.5},
        },
    ]
    return paper_pendulum(elements, 0.1, settings=[setting("loads", loads)])


def rolled_cantilever(elements: int = 8) -> tuple[Scene, System]:
    """scenes/cantilever_rollup.toml as a dynamic run: the end moment M = (pi/2) EI / L (a quarter
    circle of radius EI / M) applied at t = 0, engineering + reissner (whose circle is exact for
    any EA), Kelvin-Voigt bending damping 0.1 ms and mass damping 112 1/s (about 2 omega_1, near
    critical), energy-conserving with error control from h = 1 ms, 0.4 s."""
    beam = scene("cantilever_rollup").model.beam("beam")
    moment = 0.5 * math.pi * beam.youngs_modulus * beam.second_moment / beam.length
    return scene_system(
        "cantilever_rollup",
        setting("analysis", "dynamic"),
        *formulation_settings(EXUDYN_MODEL),
        setting("loads[0].value", moment),
        setting("model.mass_damping", 112.0),
        setting("beams.beam.damping", {"bending": 1e-4}),
        setting("beams.beam.elements", elements),
        setting("solver.integrator", "energy-conserving"),
        setting("solver.time_step", 1e-3),
        setting("solver.end_time", 0.4),
    )


def chain(
    elements: int,
    element_length: float = KERNEL_ELEMENT_LENGTH,
    formulation: Formulation = DEFAULT_MODEL,
) -> System:
    """The paper pendulum with `elements` elements of `element_length` each (N = 4: the paper's
    1.8 m), built here because a scene holds at most 10,000 elements per beam. Above
    MAX_ELEMENTS two beams of half the elements each, welded end to start (a straight weld
    at a node shares all four coordinates: the same straight chain)."""
    model = Model(formulation=formulation, gravity=(0.0, -GRAVITY))
    parts = [elements] if elements <= MAX_ELEMENTS else [elements // 2, elements - elements // 2]
    previous, start = None, 0.0
    for k, count in enumerate(parts):
        end = start + element_length * count
        name = "beam" if len(parts) == 1 else f"beam{k + 1}"
        beam = model.add_beam(PAPER.beam(name, (start, 0.0), (end, 0.0), count))
        if previous is None:
            model.add_joint(Joint("pin", beam.start_point))
        else:
            model.add_joint(Joint("weld", previous.end_point, beam.start_point))
        previous, start = beam, end
    return System(model)


def soft_chain(
    beams: int = 3,
    elements: int = 8,
    formulation: Formulation = DEFAULT_MODEL,
    *,
    beam_length: float = BERZERI_LENGTH,
    backend: str = "auto",
) -> System:
    """A chain of `beams` very soft beams of Berzeri & Shabana's material (E = 0.7 MPa), each
    `beam_length` long with `elements` elements, laid end to end along x: the first pinned at
    the origin, each joined to the next by a revolute, released from rest under gravity. No scene
    describes it (scenes/berzeri_pendulum.toml is one such beam)."""
    model = Model(formulation=formulation, gravity=(0.0, -GRAVITY))
    previous = None
    for k in range(beams):
        start, end = (k * beam_length, 0.0), ((k + 1) * beam_length, 0.0)
        beam = model.add_beam(BERZERI.beam(f"link{k + 1}", start, end, elements))
        if previous is None:
            model.add_joint(Joint("pin", beam.start_point))
        else:
            model.add_joint(Joint("revolute", previous.end_point, beam.start_point))
        previous = beam
    return System(model, backend)


#: The spinning beams' material: rho A = 1 kg/m, EA = 1e4 N, EI = 1 N m^2 (1 m long).
SPIN = dict(density=1000.0, youngs_modulus=1e7, area=1e-3, second_moment=1e-7)


def spinning_beam(
    omega: float,
    elements: int = 4,
    *,
    stretch: bool = True,
    block: tuple[float, float] | None = None,
) -> System:
    """A 1 m beam of SPIN driven at theta = omega t by a clamp, started in the rigid rotation,
    no gravity, axial Kelvin-Voigt damping tau = 0.01 s (a damping ratio of 0.8 on the 25 Hz
    axial mode) to let the axial vibration of the unstretched start die out; block (mass kg,
    arc length m): a point mass on the beam. No scene describes it."""
    beam = Beam("beam", (0.0, 0.0), (1.0, 0.0), elements, **SPIN, damping=Damping(axial=0.01))
    joint = Joint("clamp", beam.start_point, rotation=Rotation("constant", omega), stretch=stretch)
    bodies = [] if block is None else [Body("block", Point("beam", block[1]), block[0])]
    return System(
        Model(beams=[beam], joints=[joint], bodies=bodies, initial_angular_velocity=omega)
    )


def driven_machines(
    damped: bool = False,
    mass_damping: float = 0.0,
    loads: bool = False,
    bodies: bool = False,
    motors: bool = False,
    stretch: bool = True,
) -> System:
    """A one-element beam of SPIN under gravity, spun up to 3 rad/s in 0.5 s by a driven clamp
    (stretch False: its rigid form),
    with machines on that element: Kelvin-Voigt damping (tau 0.01 s axial, 0.005 s bending),
    mass-proportional damping alpha (1/s), and at s = 0.6 m (inside the element, where the
    points couple with the turning root slope) loads (a point force, a follower force, a
    moment, a global and a local distributed load), a rigid body (offset, rotary inertia) and
    motors (a torque from the root, a damped servo to the ground). No scene describes it."""
    damping = Damping(axial=0.01, bending=0.005) if damped else None
    beam = Beam("beam", (0.0, 0.0), (1.0, 0.0), 1, **SPIN, damping=damping)
    joint = Joint(
        "clamp", beam.start_point, rotation=Rotation("spin-up", 3.0, 0.5), stretch=stretch
    )
    at = Point("beam", 0.6)
    model = Model(beams=[beam], joints=[joint], gravity=(0.0, -GRAVITY), mass_damping=mass_damping)
    if loads:
        model.loads = [
            Load("force", at, (0.0, -2.0)),
            Load("follower", at, (0.5, -1.0)),
            Load("moment", at, 0.3),
            Load("distributed", None, (0.0, -1.0), beam="beam"),
            Load("distributed", None, (0.2, -1.0), beam="beam", frame="local"),
        ]
    if bodies:
        model.bodies = [Body("block", at, 0.2, inertia=1e-3, offset=(0.05, 0.01))]
    if motors:
        model.motors = [
            Motor("torque", at, base=beam.start_point, torque=Constant(0.1)),
            Motor("servo", at, angle=Constant(0.1), stiffness=5.0, damping=0.5),
        ]
    return System(model)
