"""The settings of every analysis: one set of frozen dataclasses for the scene and the solvers.

Each field carries its unit, range and allowed values as metadata, so the scene reader checks
``[solver]`` keys from these definitions (no mirror list), and a bad value raises
:class:`~ancf_runtime.core.errors.OptionError` naming the field. Loading this module imports
nothing heavy: scenes read it before any kernel or solver loads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from ..core.errors import OptionError

ANALYSES = ("dynamic", "static", "modes", "buckling")
INTEGRATORS = ("generalized-alpha", "energy-conserving", "rk4", "adaptive-explicit", "radau")
NEWTON_MODES = ("full", "modified", "auto")
ENGINES = ("auto", "c", "python")  # auto: the C engine when the system qualifies
ABOUT = ("reference", "static")  # what modes and buckling linearize about
CONTINUATIONS = ("load", "arc-length")  # how a static analysis follows its path


def setting(default: Any, doc: str, unit: str = "", **checks: Any) -> Any:
    """A dataclass field with its documentation and checks: positive, minimum, maximum,
    choices, integer, scene (False: not a [solver] key)."""
    return field(default=default, metadata={"doc": doc, "unit": unit, **checks})


def check_settings(options: Any) -> None:
    """Check every field against its metadata; raises OptionError naming the field."""
    for f in fields(options):
        value, meta = getattr(options, f.name), f.metadata
        if "nested" in meta:  # settings of another analysis, checked by their own class
            if not isinstance(value, meta["nested"]):
                raise OptionError(f"{f.name} must be {meta['nested'].__name__}", f.name)
            continue
        if "choices" in meta:
            if value not in meta["choices"]:
                what = meta.get("what", f.name.replace("_", " "))
                raise OptionError(
                    f"unknown {what} {value!r}; allowed: {', '.join(meta['choices'])}", f.name
                )
            continue
        raise_error = _error_of(f.name, meta)
        if meta.get("boolean"):
            if not isinstance(value, bool):
                raise OptionError(f"{f.name} must be true or false, got {value!r}", f.name)
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise_error(f"got {value!r}")
        unbounded = meta.get("infinite") and value == math.inf
        if (not math.isfinite(value) and not unbounded) or (
            meta.get("integer") and int(value) != value
        ):
            raise_error(f"got {value}")
        if meta.get("positive") and value <= 0:
            raise_error(f"got {value:g}")
        if value < meta.get("minimum", -math.inf) or value > meta.get("maximum", math.inf):
            raise_error(f"got {value:g}")


def _error_of(name: str, meta: Any):
    """A raiser of the one message that says what the field allows."""
    kind = "a whole number" if meta.get("integer") else "a number"
    if meta.get("positive"):
        kind = f"a positive {kind[2:]}"
    low, high = meta.get("minimum"), meta.get("maximum")
    if low is not None and high is not None:
        allowed = f"{kind} in [{low:g}, {high:g}]"
    elif low is not None:
        allowed = f"{kind} >= {low:g}"
    else:
        allowed = kind
    unit = f" ({meta['unit']})" if meta.get("unit") else ""

    def raise_error(got: str) -> None:
        raise OptionError(f"{name} must be {allowed}{unit}, {got}", name)

    return raise_error


@dataclass(frozen=True)
class DynamicOptions:
    """Time integration from the initial state to end_time."""

    integrator: str = setting("generalized-alpha", "time integrator", choices=INTEGRATORS)
    time_step: float = setting(
        1e-3,
        "the fixed step; with error control the first and the largest step",
        "s",
        positive=True,
    )
    end_time: float = setting(1.0, "end of the run", "s", minimum=0.0)
    adaptive: bool = setting(
        True, "error control: the step follows a local error estimate", boolean=True
    )
    error_tolerance: float = setting(
        1e-4,
        "local error per step, relative to the longest beam (positions) and to 1 (slopes)",
        positive=True,
    )
    tolerance: float = setting(1e-8, "Newton tolerance (relative increment)", positive=True)
    spectral_radius: float = setting(
        0.9,
        "generalized-alpha rho_inf: 1 no numerical damping, 0 the most",
        minimum=0.0,
        maximum=1.0,
    )
    newton: str = setting(
        "auto",
        "Newton: auto (keeps the factorization while the kept iterations cost less than a fresh one: 0.35-1.0 of full Newton's time on the work-precision scenes, same answer), full (a fresh Jacobian every iteration), or modified (keeps the factorization as long as it converges: the fewest factorizations)",
        choices=NEWTON_MODES,
        what="newton mode",
    )
    max_iterations: int = setting(
        12, "Newton iterations per step", integer=True, minimum=1, maximum=1000
    )
    every: int = setting(
        1,
        "store a sample every `every` x time_step (and the last)",
        integer=True,
        minimum=1,
        scene=False,
    )
    max_step_cuts: int = setting(
        12,
        "smallest step: time_step / 2**max_step_cuts (fixed steps), time_step / 4**max_step_cuts (error control)",
        integer=True,
        minimum=0,
        maximum=60,
    )
    max_steps: int = setting(
        50_000_000,
        "the run stops, failed, after this many step attempts",
        integer=True,
        minimum=1,
        maximum=10**12,
    )
    max_wall_time: float = setting(
        math.inf,
        "the run stops, failed, after this much wall time (inf: no limit)",
        "s",
        positive=True,
        infinite=True,
    )
    max_stored_mb: float = setting(
        2000.0,
        "a run whose stored samples (estimated before it starts) would take more is refused",
        "MB",
        positive=True,
        infinite=True,
    )
    engine: str = setting(
        "auto",
        "time loop: the generated C engine where the model qualifies, or the Python loop",
        choices=ENGINES,
        scene=False,
    )

    def __post_init__(self) -> None:
        check_settings(self)
        steps = self.end_time / self.time_step
        if steps > self.max_steps:  # time_step is the largest step, also with error control
            raise OptionError(
                f"time_step = {self.time_step:g} s with end_time = {self.end_time:g} s needs at "
                f"least {steps:.3g} steps, more than max_steps = {self.max_steps:.4g}: raise "
                "time_step (or max_steps, up to 1e12)",
                "time_step",
            )


@dataclass(frozen=True)
class StaticOptions:
    """Static equilibrium by Newton with adaptive load stepping or arc-length continuation."""

    continuation: str = setting(
        "load",
        "path following: load stepping, or arc-length continuation through limit points",
        choices=CONTINUATIONS,
    )
    load_steps: int = setting(
        10, "initial load increment 1/load_steps", integer=True, minimum=1, maximum=1_000_000
    )
    tolerance: float = setting(1e-8, "Newton tolerance (relative increment)", positive=True)
    max_iterations: int = setting(
        25, "Newton iterations per load step", integer=True, minimum=1, maximum=1000
    )
    min_increment: float = setting(
        1e-6, "smallest load increment before the solve fails", positive=True, scene=False
    )
    max_load_step: float = setting(
        1.0, "largest load-factor increment of a step", positive=True, maximum=1.0
    )
    follow_unstable: bool = setting(
        False,
        "accept an unstable final state (negative eigenvalues of the tangent) instead of failing",
        boolean=True,
    )
    max_steps: int = setting(
        10_000,
        "the static solve stops, failed, after this many converged steps",
        integer=True,
        minimum=1,
        maximum=10**9,
    )

    def __post_init__(self) -> None:
        check_settings(self)


#: The static solve of about = "static": its [solver] keys are the static analysis's own.
NESTED_STATIC = {
    "doc": "the static solve of about = static",
    "nested": StaticOptions,
    "scene": False,
}


@dataclass(frozen=True)
class ModalOptions:
    """Natural frequencies and mode shapes, about the reference or a static equilibrium."""

    modes: int = setting(6, "number of the lowest modes", integer=True, minimum=1, maximum=10_000)
    about: str = setting(
        "reference",
        "linearize about the stress-free reference, or first solve the static equilibrium under "
        "the loads (prestress, sag, preload) and linearize about it",
        choices=ABOUT,
    )
    static: StaticOptions = field(default_factory=StaticOptions, metadata=NESTED_STATIC)

    def __post_init__(self) -> None:
        check_settings(self)


@dataclass(frozen=True)
class BucklingOptions:
    """Linear buckling: the critical load factors of the loads and their mode shapes."""

    modes: int = setting(
        6, "number of the lowest buckling factors", integer=True, minimum=1, maximum=10_000
    )
    about: str = setting(
        "reference",
        "the pre-buckling state: the stress-free reference, or the static equilibrium under the "
        "full loads",
        choices=ABOUT,
    )
    static: StaticOptions = field(default_factory=StaticOptions, metadata=NESTED_STATIC)

    def __post_init__(self) -> None:
        check_settings(self)


OPTIONS_OF_ANALYSIS = {
    "dynamic": DynamicOptions,
    "static": StaticOptions,
    "modes": ModalOptions,
    "buckling": BucklingOptions,
}
AnalysisOptions = DynamicOptions | StaticOptions | ModalOptions | BucklingOptions
