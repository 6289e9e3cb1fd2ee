"""The compiled C steppers: build (through the kernel cache), bind, and decide who qualifies.

``generated/stepper_<module>.c`` (see ``codegen/backends/c/stepper.py``) is a formulation's
two element kernels plus the hand-written core of this folder (``stepper_core.h`` and the
headers it includes), compiled with ``-I`` this folder and ``-DANCF_STEPPER_ABI``. The library
describes its own array layout (``layout()``): the binding packs and reads by those names.

Scope: one element formulation, joints that fix or share nodal coordinates (q = D qbar + P b
with D a 0/1 map: pins, clamps, revolutes, straight welds and axis-parallel sliders at nodes),
gravity, point forces, moments and distributed loads with time profiles, follower loads,
Kelvin-Voigt and mass-proportional damping, point masses and rigid bodies, motors and servos
(see machines.py), driven clamps (their rotated nodes, q = T(t) qt, see
frames.py), and the integrators generalized-alpha, energy-conserving and RK4.
Other models run in the Python loop; :func:`unsupported_reason` names the reason.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from ...core.system import System
from ...kernels import compiler, stepper_file
from ..settings import DynamicOptions
from . import frames, machines

#: The stepper ABI, defined here only: the C headers take it as -DANCF_STEPPER_ABI.
#: 3: create() takes the extra per-element inputs; 4: time profiles and the machines
#: (create() takes profiles, kernels and machine_data; run() returns the dissipated work);
#: 5: driven clamps' rotated nodes (create() takes frames, config has frames).
STEPPER_ABI_VERSION = 5
#: The hand-written C of the engine (stepper_core.h and the headers it includes).
CENGINE_DIR = Path(__file__).resolve().parent
STEPPER_CFLAGS = (*compiler.CFLAGS, f"-DANCF_STEPPER_ABI={STEPPER_ABI_VERSION}")


class StepperUnavailable(RuntimeError):
    """The C stepper cannot be built or started for this system."""


def stepper_source(module_name: str, folder: Path) -> Path:
    """The generated stepper of a kernel module (the manifest's stepper_pattern)."""
    return folder / stepper_file(module_name)


@dataclass(frozen=True)
class Library:
    """A compiled stepper: its entry points and the name layout of its arrays."""

    create: Any
    run: Any
    state: Any
    destroy: Any
    layout: dict[str, tuple[str, ...]]

    def __post_init__(self) -> None:  # the positions of the names, looked up per stat read
        positions = {g: {name: i for i, name in enumerate(v)} for g, v in self.layout.items()}
        object.__setattr__(self, "_positions", positions)

    def index(self, group: str, name: str) -> int:
        return self._positions[group][name]


def build_stepper(source: Path, compile: bool = True) -> Path:
    """The compiled library of a stepper source, from the kernel cache, compiled if absent
    (compile=False: only its path in the cache); raises compiler.CompilerUnavailable."""
    # the stepper includes stepper_core.h from CENGINE_DIR
    build = compiler.compile_library if compile else compiler.library_path
    return build(source, STEPPER_CFLAGS, include_dir=CENGINE_DIR)


@cache
def _compiled(source: Path) -> ctypes.CDLL | str:
    """The loaded library, or why it does not compile (remembered: no retry per run)."""
    try:
        return ctypes.CDLL(str(build_stepper(source)))
    except (compiler.CompilerUnavailable, OSError) as error:
        return f"the C stepper {source.name} is unavailable: {error}"


def load(source: Path, create_arguments: int) -> Library:
    """A compiled stepper of any model header (its create() takes create_arguments arrays
    before the handle); raises StepperUnavailable."""
    return _load(source, create_arguments)


@cache
def _load(source: Path, create_arguments: int = 19) -> Library:
    """Compile (through the kernel cache) and bind a stepper; raises StepperUnavailable, also
    for a library that loads but is not this stepper (a missing symbol, an unreadable layout)."""
    library = _compiled(source)
    if isinstance(library, str):
        raise StepperUnavailable(library)
    try:
        return _bind(source, library, create_arguments)
    except (AttributeError, ValueError) as error:
        raise StepperUnavailable(
            f"the C stepper library of {source.name} is not that stepper ({error})"
        ) from None


def _bind(source: Path, library: ctypes.CDLL, create_arguments: int) -> Library:
    """The entry points and layout of a loaded stepper library (its create() takes
    create_arguments arrays before the handle)."""
    prefix = f"ancf_{source.stem}_"
    abi = getattr(library, f"{prefix}abi_version")()
    if abi != STEPPER_ABI_VERSION:
        raise StepperUnavailable(
            f"{source.name} has stepper ABI {abi}, this runtime needs {STEPPER_ABI_VERSION}"
        )
    layout_fn = getattr(library, f"{prefix}layout")
    layout_fn.restype = ctypes.c_char_p
    layout = {
        key: tuple(values.split(","))
        for key, values in (part.split("=") for part in layout_fn().decode().split(";"))
    }
    create = getattr(library, f"{prefix}create")
    create.argtypes = [ctypes.c_void_p] * create_arguments + [ctypes.POINTER(ctypes.c_void_p)]
    create.restype = ctypes.c_int
    run = getattr(library, f"{prefix}run")
    run.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int64, ctypes.c_int64]
    run.argtypes += [ctypes.c_void_p] * 7
    run.restype = ctypes.c_int
    state = getattr(library, f"{prefix}state")
    state.argtypes = [ctypes.c_void_p] * 3
    state.restype = None
    destroy = getattr(library, f"{prefix}destroy")
    destroy.argtypes = [ctypes.c_void_p]
    destroy.restype = None
    return Library(create, run, state, destroy, layout)


class CArrays:
    """Arrays for create(), C-contiguous, in its order, with their addresses found once: the
    ANCF model's are packed once per System (model_arrays.py), and reading an array's address
    costs about 1 us each."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.arrays = {name: np.ascontiguousarray(a) for name, a in arrays.items()}
        self.addresses = tuple(a.ctypes.data for a in self.arrays.values())

    @classmethod
    def of(cls, arrays: CArrays | dict[str, np.ndarray] | None) -> CArrays:
        """arrays as CArrays (None: none)."""
        return arrays if isinstance(arrays, CArrays) else cls(arrays or {})


@dataclass(frozen=True)
class Plan:
    """What the C engine needs of a qualifying system."""

    library: Library
    full_map: np.ndarray  # reduced index of every full coordinate, -1 if fixed
    offset: np.ndarray  # constant part P b of every full coordinate
    bandwidth: int


def _coordinate_map(system: System) -> np.ndarray | None:
    """Reduced index of each full coordinate when D is a 0/1 map, else None."""
    d = system.D.tocsr()
    counts = np.diff(d.indptr)
    if counts.max(initial=0) > 1 or np.any(d.data != 1.0):
        return None
    full_map = np.full(system.n_full, -1, dtype=np.int64)
    full_map[counts == 1] = d.indices
    return full_map


def plan(system: System, options: DynamicOptions) -> tuple[Plan | None, str]:
    """(plan, "") when the C engine can run this system, else (None, reason); found on the
    System's first run with the integrator, then kept on it (System.derived): it depends on
    the System and the integrator only."""
    integrator = options.integrator
    key = (integrator, system.model_state())
    return system.derived(f"cengine.plan.{integrator}", key, lambda: _plan(system, integrator))


def _plan(system: System, integrator: str) -> tuple[Plan | None, str]:
    if integrator not in ("generalized-alpha", "energy-conserving", "rk4"):
        return None, f"integrator {integrator!r} has no C stepper"
    if system.backend != "c":
        reason = system.common.numpy_reason or "the NumPy backend runs"
        return None, f"the element kernels run on NumPy ({reason})"
    if len(system.groups) != 1:
        return None, (
            f"the beams use {len(system.groups)} element formulations; a C stepper holds one"
        )
    frame_reason = frames.unsupported(system)
    if frame_reason:
        return None, frame_reason
    machine_reason = machines.unsupported(system, integrator)
    if machine_reason:
        return None, machine_reason
    full_map = _coordinate_map(system)
    if full_map is None:
        return None, (
            "a joint ties coordinates by a linear combination (a joint between nodes, or a weld "
            "at an angle), so the reduced coordinates are not a subset of q"
        )
    module = system.groups[0].module
    source = stepper_source(module.name, module.folder)
    if not source.exists():
        return None, f"no generated C stepper for {module.name} ({source.name} is missing)"
    try:
        library = _load(source)
    except StepperUnavailable as error:
        return None, str(error)
    if integrator not in library.layout["integrators"]:
        return None, f"integrator {integrator!r} has no C stepper"
    element_map = full_map[system.element_dofs]
    valid = element_map >= 0
    spread = np.where(valid, element_map, -1).max(axis=1) - np.where(
        valid, element_map, system.n
    ).min(axis=1)
    bandwidth = int(max(spread.max(initial=0), 0))
    for rows in machines.coupled_rows(system, full_map):
        rows = rows[rows >= 0]
        if len(rows):
            bandwidth = max(bandwidth, int(rows.max() - rows.min()))
    offset = system.offset
    return Plan(library, full_map, offset, bandwidth), ""


def unsupported_reason(system: System, options: DynamicOptions) -> str:
    """Why the C engine cannot run this system with these options; "" when it can."""
    return plan(system, options)[1]
