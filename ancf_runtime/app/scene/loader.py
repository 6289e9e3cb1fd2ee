"""Scene files: a TOML description of a simulation, validated into the runtime's objects.

    scene = load_scene("scenes/paper_pendulum.toml", overrides=["solver.time_step=5e-4"])
    system = build_system(scene)

Every mistake raises :class:`SceneError`, whose text is one line naming the file, the key path
(``beams[0].youngs_modulus``) and what is allowed, so the command line can report it without a
traceback. The format is documented key by key in docs/scene-format.md.
"""

from __future__ import annotations

import hashlib
import json
import re
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...core.errors import ModelError, OptionError
from ...core.model import Model
from ...core.probes import Probe
from ...kernels import read_source
from ...solvers.settings import OPTIONS_OF_ANALYSIS, AnalysisOptions, DynamicOptions
from .build import read_floating_frame, read_model, read_probe
from .errors import SceneError
from .initial import InitialSettings, read_initial
from .machines import check_static
from .overrides import apply_override
from .schema import ANALYSES, BACKENDS, COLOR_BY, scene_fields
from .tables import Table, read_setting

if TYPE_CHECKING:  # the runtime's heavier modules load only when a system is built
    from ...core.system import System


@dataclass(frozen=True)
class OutputSettings:
    """The [output] table: what is kept and which pictures are drawn."""

    every: int = 1
    plots: bool = True
    animate: bool = False
    snapshots: int = 6
    frames: int = 100
    fields: bool = True  # the section fields along the beams in result.npz
    vtk: bool = False  # a ParaView time series in vtk/
    scale: float = 1.0  # deformation magnification of shapes.png and the animation
    color_by: str = "time"  # shapes.png: instants by time, or beams by a field


@dataclass
class Scene:
    """A validated scene: the model and everything needed to run and record it.

    options: the settings of the scene's analysis (DynamicOptions, StaticOptions or
    ModalOptions) read from [solver]; backend: the kernel backend [solver] asks for.
    """

    path: Path
    title: str
    analysis: str
    model: Model
    probes: tuple[Probe, ...]
    options: AnalysisOptions
    backend: str
    output: OutputSettings
    data: dict[str, Any] = field(repr=False)
    sha256: str = ""
    #: (beam, modes, stiffening) when the beam uses the floating-frame model instead of ANCF.
    floating_frame: tuple[str, int, bool] | None = None
    #: how a dynamic run starts when not from the reference: [initial] from / static
    initial: InitialSettings | None = None

    @property
    def dynamic(self) -> DynamicOptions | None:
        """The time-integration settings of a dynamic scene, else None."""
        return self.options if isinstance(self.options, DynamicOptions) else None


def _options(root: Table, analysis: str, every: int) -> AnalysisOptions:
    """The [solver] settings of the analysis. Every key is checked by its field definition,
    also the keys of the other analyses, which this scene does not use."""
    s = root.table("solver", "solver")
    read: dict[str, Any] = {}
    for cls in OPTIONS_OF_ANALYSIS.values():
        for f in scene_fields(cls):
            if f.name not in read and s.has(f.name):
                read[f.name] = read_setting(s, f)
    cls = OPTIONS_OF_ANALYSIS[analysis]
    values = {f.name: read[f.name] for f in scene_fields(cls) if f.name in read}
    if analysis == "dynamic":
        values["every"] = every
    try:
        for f in fields(cls):  # nested settings: the static solve of modes about a static state
            nested = f.metadata.get("nested")
            if nested is not None:
                values[f.name] = nested(
                    **{g.name: read[g.name] for g in scene_fields(nested) if g.name in read}
                )
        return cls(**values)
    except OptionError as error:
        raise s.error(error.field, str(error)) from None


def _output(root: Table) -> OutputSettings:
    o = root.table("output", "output")
    d = OutputSettings()
    return OutputSettings(
        every=o.integer("every", d.every, minimum=1),
        plots=o.boolean("plots", d.plots),
        animate=o.boolean("animate", d.animate),
        snapshots=o.integer("snapshots", d.snapshots, minimum=1, maximum=50),
        frames=o.integer("frames", d.frames, minimum=2, maximum=2000),
        fields=o.boolean("fields", d.fields),
        vtk=o.boolean("vtk", d.vtk),
        scale=o.number("scale", d.scale, positive=True),
        color_by=o.choice("color_by", COLOR_BY, d.color_by, "colouring"),
    )


# ---------------------------------------------------------------------------- entry points
def syntax_error(file: str, text: str, error: tomllib.TOMLDecodeError) -> SceneError:
    """One line for a TOML syntax error, with the line and, where it can be told, the key."""
    message = str(error)
    match = re.search(r"\(at line (\d+), column (\d+)\)", message)
    if not match:
        return SceneError(file, "", f"TOML syntax error: {message}")
    line = int(match.group(1))
    lines = text.splitlines()
    table, counts = "", {}
    for row in lines[:line]:
        header = re.match(r"\s*(\[\[?)\s*([A-Za-z0-9_.-]+)", row)
        if header:
            name = header.group(2)
            if header.group(1) == "[[":
                counts[name] = counts.get(name, 0) + 1
                name = f"{name}[{counts[name] - 1}]"
            table = name
    current = lines[line - 1] if line <= len(lines) else ""
    assigned = re.match(r"\s*([A-Za-z0-9_-]+)\s*=", current)
    key = ".".join(k for k in (table, assigned.group(1) if assigned else "") if k)
    return SceneError(file, key, f"TOML syntax error: {message}", line=line)


def scene_from_data(data: dict[str, Any], file: str | Path = "<scene>") -> Scene:
    """Validate a parsed scene into a :class:`Scene`; raises SceneError."""
    file = str(file)
    root = Table(file, data, "", "")
    title = root.string("title", Path(file).stem)
    analysis = root.choice("analysis", ANALYSES, "dynamic", "analysis")
    model = read_model(root)
    if analysis == "static":
        check_static(file, model)
    names: set[str] = set()
    probes = tuple(read_probe(t, model, names, analysis) for t in root.tables("probes", "probes"))
    output = _output(root)
    options = _options(root, analysis, output.every)
    backend = root.table("solver", "solver").choice("backend", BACKENDS, "auto", "backend")
    floating_frame = read_floating_frame(root, model, probes, analysis)
    initial = read_initial(root, model, analysis, floating_frame is not None)
    canonical = json.dumps(
        data, sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str
    )
    if model.formulation.file is not None:  # the scene's hash covers its formulation's content
        canonical += "|formulation:" + read_source(model.formulation.file).sha256
    return Scene(
        Path(file),
        " ".join(title.split()),
        analysis,
        model,
        probes,
        options,
        backend,
        output,
        data,
        hashlib.sha256(canonical.encode()).hexdigest(),
        floating_frame,
        initial,
    )


MAX_DEPTH = 32  # nested arrays and tables: any real scene needs fewer than 6


def _depth(text: str) -> int:
    """The deepest nesting of brackets and braces outside strings and comments (a quick
    upper bound that keeps pathological TOML away from the recursive parser)."""
    depth = deepest = 0
    quote = ""
    comment = False
    for c in text:
        if comment:
            comment = c != "\n"
        elif quote:
            quote = "" if c == quote else quote
        elif c in "\"'":
            quote = c
        elif c == "#":
            comment = True
        elif c in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif c in "]}":
            depth -= 1
    return deepest


def parse_scene(
    text: str, file: str | Path = "<scene>", overrides: tuple[str, ...] | list[str] = ()
) -> Scene:
    """Parse TOML text, apply --set overrides and validate; raises SceneError."""
    if _depth(text) > MAX_DEPTH:
        raise SceneError(
            file, "", f"arrays and tables are nested more than {MAX_DEPTH} levels deep"
        )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise syntax_error(str(file), text, error) from None
    except RecursionError:
        raise SceneError(file, "", "arrays and tables are nested too deeply") from None
    for assignment in overrides:
        apply_override(data, assignment, file)
    return scene_from_data(data, file)


def load_scene(path: str | Path, overrides: tuple[str, ...] | list[str] = ()) -> Scene:
    """Read, parse and validate a scene file; raises SceneError."""
    try:
        text = Path(path).read_bytes().decode("utf-8-sig")  # a byte-order mark is no error
    except UnicodeDecodeError as error:
        raise SceneError(
            path, "", f"not UTF-8 text ({error.reason} at byte {error.start})"
        ) from None
    except OSError as error:
        raise SceneError(path, "", f"cannot read the scene: {error.strerror or error}") from None
    return parse_scene(text, path, overrides)


def scene_key(scene: Scene, subject: tuple[str | int, ...]) -> str:
    """The scene key of a ModelError's subject: ("joints", 2) -> "joints[2]",
    ("beams", "arm", "elements") -> "beams[0].elements"."""
    if not subject:
        return "model"
    collection, rest = subject[0], list(subject[1:])
    if rest and isinstance(rest[0], str) and collection == "beams":
        names = [b.name for b in scene.model.beams]
        rest[0] = names.index(rest[0]) if rest[0] in names else rest[0]
    key = str(collection)
    for part in rest:
        key += f"[{part}]" if isinstance(part, int) else f".{part}"
    return key


def build_system(scene: Scene, backend: str | None = None) -> System:
    """The runtime System of a scene; model errors the runtime finds become SceneErrors."""
    from ...core.system import System
    from ...kernels import KernelUnavailable

    backend = backend or scene.backend
    try:
        system = System(scene.model, backend)
    except KernelUnavailable as error:
        key = {"backend": "solver.backend", "formulation_file": "model.formulation"}.get(
            error.setting, "model"
        )
        raise SceneError(scene.path, key, str(error)) from None
    except ModelError as error:
        raise SceneError(scene.path, scene_key(scene, error.subject), str(error)) from None
    except ValueError as error:
        raise SceneError(scene.path, "model", str(error)) from None
    modes = getattr(scene.options, "modes", None)
    if scene.analysis in ("modes", "buckling") and modes > system.n:
        raise SceneError(
            scene.path,
            "solver.modes",
            f"asks for {modes} modes, but the model has only {system.n} independent degrees of freedom",
        )
    return system
