"""Compile generated C kernels at first use into a content-addressed cache.

The cache key hashes the source, the compiler and its version, the flags and the Python ABI,
so a changed kernel or toolchain never loads a stale library. A source that includes headers
with ``#include "name"`` (the C steppers include ``stepper_core.h``) also hashes the name and
text of every such header, found as the compiler finds it: next to the including file, then
in the include directory (passed as ``-I``). A source without such includes keeps the key it
always had. The library is written to a temporary name and renamed into place, so concurrent
processes can compile the same kernel.

Every compile is announced to the observers (:func:`observe`) before it starts and its time
is added to :func:`compile_seconds`, so that a run can say "compiling kernels (first run)..."
and report the compile time apart from its analysis.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from functools import cache
from pathlib import Path

from .paths import cache_dir

CFLAGS = ("-O3", "-std=c99", "-fPIC", "-shared", "-fno-math-errno")
_QUOTED_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"]+)"', re.MULTILINE)


class CompilerUnavailable(RuntimeError):
    """No working C compiler: callers fall back to the NumPy kernels."""


_OBSERVERS: list[Callable[[str], None]] = []
_SECONDS = [0.0]  # compile time of this process
_LOCK = threading.Lock()


@contextmanager
def observe(callback: Callable[[str], None]) -> Iterator[None]:
    """Call `callback(source file name)` before each compile that starts inside the block."""
    _OBSERVERS.append(callback)
    try:
        yield
    finally:
        _OBSERVERS.remove(callback)


def compile_seconds() -> float:
    """Wall time (s) this process has spent compiling C sources (cache hits cost nothing)."""
    return _SECONDS[0]


@cache
def compiler() -> tuple[str, str]:
    """(path, version banner) of $CC or cc; raises CompilerUnavailable."""
    name = os.environ.get("CC", "cc")
    path = shutil.which(name)
    if path is None:
        raise CompilerUnavailable(f"no C compiler found ({name!r} is not on PATH; set CC)")
    try:
        banner = subprocess.run(
            [path, "--version"], capture_output=True, text=True, timeout=30
        ).stdout
    except (OSError, subprocess.SubprocessError) as error:
        raise CompilerUnavailable(f"C compiler {path} does not run: {error}") from error
    return path, banner.strip()


def included_headers(
    source_path: Path, include_dir: Path | None = None, source: str | None = None
) -> list[tuple[str, str]]:
    """(name, text) of every header the source includes by ``#include "name"``, recursively,
    in the order of first inclusion. Each is looked up as the compiler does: in the folder of
    the including file, then in include_dir; raises CompilerUnavailable if it is in neither.
    source: the source's text, if already read."""
    headers: dict[Path, tuple[str, str]] = {}

    def visit(path: Path, text: str) -> None:
        for name in _QUOTED_INCLUDE.findall(text):
            folders = [path.parent, *([include_dir] if include_dir is not None else [])]
            found = next((f / name for f in folders if (f / name).is_file()), None)
            if found is None:
                raise CompilerUnavailable(
                    f"{path.name} includes {name!r}, which is in none of "
                    + ", ".join(str(f) for f in folders)
                )
            resolved = found.resolve()
            if resolved not in headers:  # each once, also when included again (or in a cycle)
                headers[resolved] = (name, found.read_text())
                visit(found, headers[resolved][1])

    visit(source_path, source_path.read_text() if source is None else source)
    return list(headers.values())


def cache_key(
    source: str, flags: tuple[str, ...] = CFLAGS, headers: Sequence[tuple[str, str]] = ()
) -> str:
    """Key of the library of a source and the (name, text) of the headers it includes."""
    path, banner = compiler()
    digest = hashlib.sha256()
    for part in (
        source,
        path,
        banner,
        " ".join(flags),
        sys.implementation.cache_tag,
        platform.machine(),
        *(part for header in headers for part in header),  # none: the key is unchanged
    ):
        digest.update(part.encode())
        digest.update(b"\0")
    return digest.hexdigest()[:24]


def library_path(
    source_path: Path, flags: tuple[str, ...] = CFLAGS, include_dir: Path | None = None
) -> Path:
    """Where the cache keeps (or will keep) the library of a C source; compiles nothing."""
    source = source_path.read_text()
    key = cache_key(source, flags, included_headers(source_path, include_dir, source))
    return cache_dir() / "c" / key / f"{source_path.stem}.so"


def compile_library(
    source_path: Path, flags: tuple[str, ...] = CFLAGS, include_dir: Path | None = None
) -> Path:
    """Path of the shared library for a C source, compiling it if the cache lacks it.

    include_dir: where its quoted includes are, besides its own folder (passed as -I); the
    text of every included header is part of the cache key.
    """
    target = library_path(source_path, flags, include_dir)
    if target.exists():
        return target
    for callback in list(_OBSERVERS):
        callback(source_path.name)
    started = time.perf_counter()
    try:
        _compile(source_path, flags, include_dir, target)
    finally:
        with _LOCK:
            _SECONDS[0] += time.perf_counter() - started
    return target


def _compile(
    source_path: Path, flags: tuple[str, ...], include_dir: Path | None, target: Path
) -> None:
    """Compile into a temporary name in the target's folder, then rename it into place."""
    target_dir = target.parent
    target_dir.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(suffix=".so", dir=target_dir)
    os.close(fd)
    try:
        build(source_path, Path(tmp_name), flags, include_dir)
        os.replace(tmp_name, target)
    finally:
        if os.path.exists(tmp_name):
            os.unlink(tmp_name)


def build(
    source_path: Path,
    output: Path,
    flags: tuple[str, ...] = CFLAGS,
    include_dir: Path | None = None,
) -> Path:
    """Compile a C source into the shared library `output`, outside the cache (the checks of a
    user formulation build there); raises CompilerUnavailable."""
    result = subprocess.run(
        [
            compiler()[0],
            *flags,
            *([f"-I{include_dir}"] if include_dir is not None else []),
            "-o",
            str(output),
            str(source_path),
            "-lm",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if result.returncode != 0:
        raise CompilerUnavailable(f"compiling {source_path.name} failed:\n{result.stderr.strip()}")
    return output


def load_library(source_path: Path, include_dir: Path | None = None) -> ctypes.CDLL:
    return ctypes.CDLL(str(compile_library(source_path, include_dir=include_dir)))
