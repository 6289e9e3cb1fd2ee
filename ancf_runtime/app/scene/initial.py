"""The [initial] table beyond a rigid rotation: a restart from a stored result, or the static
equilibrium under the loads and gravity, released at t = 0."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ...core.errors import OptionError
from ...core.model import Model
from ...solvers.settings import StaticOptions
from .schema import scene_fields
from .tables import Table, read_setting


@dataclass(frozen=True)
class InitialSettings:
    """source: a result.npz to restart from (at: its sample time, None: the last); static: start
    from the static equilibrium (solved with `static_options`); release: the [[loads]] are
    removed at t = 0 (gravity stays), else they act as the scene defines them."""

    source: Path | None = None
    at: float | None = None
    static: bool = False
    release: bool = True
    static_options: StaticOptions = field(default_factory=StaticOptions)


def _static_options(root: Table) -> StaticOptions:
    """The static keys of [solver] (load_steps, tolerance, continuation, ...), as for a static
    analysis."""
    solver = root.table("solver", "solver")
    values = {
        f.name: read_setting(solver, f) for f in scene_fields(StaticOptions) if solver.has(f.name)
    }
    try:
        return StaticOptions(**values)
    except OptionError as error:
        raise solver.error(error.field, str(error)) from None


def read_initial(
    root: Table, model: Model, analysis: str, floating_frame: bool
) -> InitialSettings | None:
    """The start of a dynamic run from [initial] from/at/static/release; None when absent."""
    table = root.table("initial", "initial")
    keys = [k for k in ("from", "at", "static", "release") if table.has(k)]
    if not keys:
        return None
    source = Path(table.string("from")) if table.has("from") else None
    static = table.boolean("static", False)
    if analysis != "dynamic":
        raise table.error(
            keys[0], f"[initial] {keys[0]} applies to dynamic analyses, not {analysis!r}"
        )
    if floating_frame:
        raise table.error(keys[0], "the floating-frame model starts from the reference only")
    if source is not None and static:
        raise table.error("static", "give either from (a restart) or static = true, not both")
    if source is None and not static:
        raise table.error(keys[0], 'needs from = "DIR/result.npz" (a restart) or static = true')
    if model.initial_angular_velocity != 0.0:
        raise table.error(
            "angular_velocity",
            "a rigid initial rotation starts from the reference; drop it with from or static",
        )
    if table.has("at") and source is None:
        raise table.error("at", "at is the sample time of from; a static start has none")
    if table.has("release") and not static:
        raise table.error("release", "release applies to static = true")
    at = table.number("at", unit="s") if table.has("at") else None
    if source is not None and not source.is_absolute():
        source = Path(root.file).resolve().parent / source
    return InitialSettings(
        source,
        at,
        static,
        table.boolean("release", True),
        _static_options(root) if static else StaticOptions(),
    )
