"""Load generated element kernels: only the modules a model needs, in the NumPy or C backend.

Both backends expose the same call, ``kernel(*arrays)``, with the argument order of the
module's SIGNATURES table: inputs, then outputs written in place; an optional output may be
None. Standard variants ship in generated/; other variants are generated on demand into the
kernel cache when SymPy is installed.
"""

from __future__ import annotations

import ctypes
import importlib.util
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from . import compiler
from .artifacts import os_reason, warn_once
from .manifest import (
    ABI_VERSION,
    BACKENDS,
    common_module,
    damping_module_name,
    machines_module,
    manifest,
    variant_module_name,
)
from .on_demand import KernelUnavailable, generate_on_demand
from .paths import generated_dir


def _import_numpy_module(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"ancf_runtime._kernels.{path.stem}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    if module.ABI_VERSION != ABI_VERSION:
        raise KernelUnavailable(
            f"{path} has kernel ABI {module.ABI_VERSION}, this runtime needs {ABI_VERSION}"
        )
    return module


@dataclass(frozen=True)
class Kernel:
    """One element kernel with argument checking; `impl` is the NumPy function or C symbol."""

    name: str
    signature: tuple[tuple[str, str, tuple[int, ...], bool], ...]
    impl: Any
    backend: str

    def __call__(self, *arrays: np.ndarray | None) -> None:
        if len(arrays) != len(self.signature):
            names = ", ".join(s[0] for s in self.signature)
            raise TypeError(
                f"{self.name} takes {len(self.signature)} arrays ({names}), got {len(arrays)}"
            )
        n = arrays[0].shape[0]
        for array, (arg, role, shape, optional) in zip(arrays, self.signature, strict=True):
            if array is None and optional:
                continue
            if (
                array is None
                or array.dtype != np.float64
                or array.shape != (n, *shape)
                or not array.flags.c_contiguous
                or (role == "output" and not array.flags.writeable)
            ):
                got = (
                    "None"
                    if array is None
                    else f"{getattr(array, 'dtype', None)} {getattr(array, 'shape', None)}"
                )
                raise ValueError(
                    f"{self.name}: argument {arg!r} must be a C-contiguous float64 array of shape "
                    f"{(n, *shape)}, got {got}"
                )
        if self.backend == "c":
            self.impl(n, *(None if a is None else a.ctypes.data for a in arrays))
        else:
            self.impl(*arrays)


class KernelModule:
    """The kernels of one generated module, as attributes (``module.elastic_force(...)``).

    backend: "c" or "numpy", what runs; numpy_reason: why NumPy runs ("" on C): the backend
    asked for, or the reason the C library could not be built.
    """

    def __init__(self, name: str, folder: Path, backend: str) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
        self.name = name
        self.folder = folder
        python = _import_numpy_module(folder / f"{name}.py")
        self.variant = python.VARIANT
        self.operation_counts = python.OPERATION_COUNTS
        #: A user formulation's parameters and their units (user_formulations.py); else none.
        self.parameter_units: dict[str, str] = {}
        self.numpy_reason = "the NumPy backend was asked for" if backend == "numpy" else ""
        c_kernels: dict[str, Any] | None = None
        if backend in ("auto", "c"):
            try:
                c_kernels = self._bind_c(folder, python.SIGNATURES)
            except KernelUnavailable as error:
                if backend == "c":
                    raise KernelUnavailable(
                        f"the C backend is unavailable: {error}", setting="backend"
                    ) from error
                self.numpy_reason = f"C kernels unavailable: {error}"
                warn_once(f"{self.numpy_reason}; using the NumPy backend", stacklevel=3)
        self.backend = "c" if c_kernels is not None else "numpy"
        self.kernels: dict[str, Kernel] = {}
        for kernel_name, signature in python.SIGNATURES.items():
            impl = c_kernels[kernel_name] if c_kernels is not None else getattr(python, kernel_name)
            self.kernels[kernel_name] = Kernel(kernel_name, signature, impl, self.backend)

    def _bind_c(self, folder: Path, signatures: dict[str, Any]) -> dict[str, Any]:
        """The C symbols of every kernel, from the verified library (compiled if absent);
        raises KernelUnavailable saying why C cannot run (no compiler, a failed compile, a
        cache that cannot be written, a library that does not load or lacks a kernel)."""
        name = self.name
        try:
            library = compiler.load_library(folder / f"{name}.c")
            abi = getattr(library, f"ancf_{name}_abi_version")()
            if abi != ABI_VERSION:
                raise KernelUnavailable(f"{name}.c has ABI {abi}, this runtime needs {ABI_VERSION}")
            symbols = {}
            for kernel_name, signature in signatures.items():
                impl = getattr(library, f"ancf_{name}_{kernel_name}")
                impl.argtypes = [ctypes.c_int64] + [ctypes.c_void_p] * len(signature)
                impl.restype = None
                symbols[kernel_name] = impl
        except compiler.CompilerUnavailable as error:
            raise KernelUnavailable(str(error), setting="backend") from error
        except OSError as error:  # the cache cannot be written, or dlopen refused the file
            raise KernelUnavailable(os_reason(error), setting="backend") from error
        except AttributeError as error:  # a valid library, but not this module's
            raise KernelUnavailable(
                f"the library of {name}.c lacks a kernel ({error})", setting="backend"
            ) from error
        return symbols

    def __getattr__(self, kernel_name: str) -> Kernel:
        try:
            return self.__dict__["kernels"][kernel_name]
        except KeyError:
            raise AttributeError(
                f"module {self.__dict__.get('name')} has no kernel {kernel_name!r}"
            ) from None

    def __repr__(self) -> str:
        return f"KernelModule({self.name!r}, backend={self.backend!r})"


_LOADED: dict[tuple[str, str], KernelModule] = {}


def load_folder(name: str, folder: Path, backend: str) -> KernelModule:
    """The module `name` of a folder of generated files, loaded once per process and backend
    (module names are unique: a user formulation's includes the hash of its file)."""
    key = (name, backend)
    if key not in _LOADED:
        _LOADED[key] = KernelModule(name, folder, backend)
    return _LOADED[key]


def load_module(name: str, backend: str = "auto") -> KernelModule:
    """A shipped module by name (e.g. ``floating_frame``); ValueError if it is not shipped."""
    if name not in manifest()["modules"]:
        shipped = ", ".join(sorted(manifest()["modules"]))
        raise ValueError(f"no shipped kernel module {name!r} (shipped: {shipped})")
    return load_folder(name, generated_dir(), backend)


def load_common(backend: str = "auto") -> KernelModule:
    """Mass, gravity, load and kinematics kernels (formulation independent)."""
    return load_folder(common_module(), generated_dir(), backend)


def load_machines(backend: str = "auto") -> KernelModule:
    """Follower and distributed loads, rigid bodies and servos (loaded only by models with them)."""
    return load_folder(machines_module(), generated_dir(), backend)


def load_damping(
    axial: str = "green-lagrange",
    bending: str = "exact",
    quadrature: str = "full",
    backend: str = "auto",
) -> KernelModule:
    """Kelvin-Voigt damping kernels of one formulation (loaded by damped models only)."""
    name = damping_module_name(axial, bending, quadrature)
    folder = generated_dir()
    if name not in manifest()["modules"]:
        variant = variant_module_name(axial, bending, quadrature)
        folder = generate_on_demand(variant, axial, bending, quadrature, wanted=name)
    return load_folder(name, folder, backend)


def load_variant(
    axial: str = "green-lagrange",
    bending: str = "exact",
    quadrature: str = "full",
    backend: str = "auto",
    reference: str = "straight",
) -> KernelModule:
    """Elastic kernels of one formulation (straight or curved reference), shipped or generated
    on demand."""
    name = variant_module_name(axial, bending, quadrature, reference)
    folder = generated_dir()
    if name not in manifest()["modules"]:
        folder = generate_on_demand(name, axial, bending, quadrature, reference=reference)
    return load_folder(name, folder, backend)
