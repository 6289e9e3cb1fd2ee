"""`ancf compile`: build the shipped C kernels and C steppers into the kernel cache once, after
installing, so that no run waits for a compiler.

The libraries go where runs look for them (kernels.compiler's content-addressed cache,
$ANCF_CACHE_DIR or ~/.cache/ancf), compiled in parallel threads (each compile is a
subprocess). Without a compiler nothing fails: the runs use the NumPy kernels, and this says
so. Kernel variants that are not shipped still compile on demand at their first use.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ..kernels import compiler, manifest, stepper_file
from ..kernels.paths import cache_dir, generated_dir
from ..solvers.cengine.library import build_stepper

NUMPY_SLOWDOWN = "about 50x slower on the README's example"


@dataclass(frozen=True)
class Library:
    """One shipped C source and what compiling it did: "compiled", "cached" or "failed"."""

    source: Path
    kind: str  # "kernels" or "stepper"
    status: str
    seconds: float = 0.0
    message: str = ""


def shipped_sources() -> list[tuple[Path, str]]:
    """(source, kind) of every shipped kernel module and C stepper."""
    folder = generated_dir()
    modules = sorted(manifest()["modules"])
    sources = [(folder / f"{name}.c", "kernels") for name in modules]
    steppers = [folder / stepper_file(name) for name in modules]
    return sources + [(path, "stepper") for path in steppers if path.exists()]


def _library(source: Path, kind: str, compile: bool) -> Path:
    """The cached library of a source (compile: building it if absent)."""
    if kind == "stepper":
        return build_stepper(source, compile)
    return compiler.compile_library(source) if compile else compiler.library_path(source)


def _build(source: Path, kind: str) -> Library:
    try:
        if _library(source, kind, compile=False).exists():
            return Library(source, kind, "cached")
        started = time.perf_counter()
        _library(source, kind, compile=True)
        return Library(source, kind, "compiled", time.perf_counter() - started)
    except (compiler.CompilerUnavailable, OSError) as error:
        return Library(source, kind, "failed", message=str(error))


def precompile(jobs: int | None = None) -> list[Library]:
    """Compile every shipped library the cache lacks, `jobs` at a time (default: the cores).
    Raises compiler.CompilerUnavailable when there is no working C compiler."""
    compiler.compiler()
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    with ThreadPoolExecutor(max(1, jobs or cores or 1)) as pool:
        return list(pool.map(lambda item: _build(*item), shipped_sources()))


def report(libraries: list[Library], seconds: float) -> list[str]:
    """The lines `ancf compile` prints."""
    compiled = [lib for lib in libraries if lib.status == "compiled"]
    cached = [lib for lib in libraries if lib.status == "cached"]
    failed = [lib for lib in libraries if lib.status == "failed"]
    kernels = sum(lib.kind == "kernels" for lib in libraries)
    lines = [
        f"ancf: {len(compiled)} compiled, {len(cached)} already in the cache, {len(failed)} failed "
        f"({kernels} kernel modules, {len(libraries) - kernels} C steppers) in {seconds:.3g} s; "
        f"cache {cache_dir() / 'c'}"
    ]
    lines += [f"ancf: {lib.source.name} failed: {lib.message.splitlines()[0]}" for lib in failed]
    return lines
