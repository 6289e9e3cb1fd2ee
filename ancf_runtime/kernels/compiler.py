"""Compile generated C kernels at first use into a content-addressed cache.

The cache key hashes the source, the compiler and its version, the flags and the Python ABI,
so a changed kernel or toolchain never loads a stale library. A source that includes headers
with ``#include "name"`` (the C steppers include ``stepper_core.h``) also hashes the name and
text of every such header, found as the compiler finds it: next to the including file, then
in the include directory (passed as ``-I``). A source without such includes keeps the key it
always had. The library is written to a temporary name, hashed and renamed into place after
its hash record (kernels.artifacts), so concurrent processes can compile the same kernel and
a damaged library is never loaded: it is rebuilt once, with a warning.

$CC may carry arguments (``CC="ccache gcc"``, ``CC="gcc -O2"``). A compile that takes longer
than $ANCF_COMPILE_TIMEOUT seconds (default COMPILE_TIMEOUT) is killed, with the processes it
started, and reported as CompilerUnavailable: callers fall back to the NumPy kernels.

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
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from functools import cache
from pathlib import Path

from .artifacts import file_problem, install_file, is_damage, warn_once, write_exclusive
from .paths import cache_dir, scratch_dir, unwritable_cache_warning

COMPILE_TIMEOUT = 60.0  # s: the largest shipped stepper compiles in about 5 s
VERSION_TIMEOUT = 10.0  # s: `cc --version`
CFLAGS = ("-O3", "-std=c99", "-fPIC", "-shared", "-fno-math-errno")
_QUOTED_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"]+)"', re.MULTILINE)


class CompilerUnavailable(RuntimeError):
    """No working C compiler: callers fall back to the NumPy kernels."""


_OBSERVERS: list[Callable[[str], None]] = []
_SECONDS = [0.0]  # compile time of this process
_LOCK = threading.Lock()
_HUNG: list[str] = []  # a compiler that timed out is not tried again by this process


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


def compile_timeout() -> float:
    """Seconds a compile may take: $ANCF_COMPILE_TIMEOUT, else COMPILE_TIMEOUT."""
    text = os.environ.get("ANCF_COMPILE_TIMEOUT", "")
    try:
        value = float(text) if text else COMPILE_TIMEOUT
    except ValueError:
        value = COMPILE_TIMEOUT
    return value if value > 0 else COMPILE_TIMEOUT


def _run(command: list[str], timeout: float) -> subprocess.CompletedProcess:
    """Run a command in its own process group; on timeout kill the whole group (a compiler
    wrapper's children too) and raise CompilerUnavailable."""
    process = subprocess.Popen(
        command,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except OSError:
            process.kill()
        process.communicate()
        _HUNG.append(
            f"the C compiler ({shlex.join(command[:1])}) did not finish within {timeout:g} s "
            "(set ANCF_COMPILE_TIMEOUT to allow more)"
        )
        raise CompilerUnavailable(_HUNG[-1]) from None
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


@cache
def compiler_command() -> tuple[str, ...]:
    """$CC (or cc) split as a shell would, its program resolved on PATH; raises
    CompilerUnavailable. CC="ccache gcc" and CC="gcc -O2" are allowed."""
    text = os.environ.get("CC", "cc")
    try:
        words = shlex.split(text)
    except ValueError as error:
        raise CompilerUnavailable(f"CC={text!r} cannot be read as a command: {error}") from None
    if not words:
        raise CompilerUnavailable("CC is set but empty; set it to a C compiler, e.g. CC=gcc")
    path = shutil.which(words[0])
    if path is None:
        raise CompilerUnavailable(f"no C compiler found ({words[0]!r} is not on PATH; set CC)")
    return (path, *words[1:])


@cache
def compiler() -> tuple[str, str]:
    """(command, version banner) of $CC or cc; raises CompilerUnavailable. The command is the
    resolved path, followed by CC's arguments if it has any."""
    command = compiler_command()
    try:
        result = _run([*command, "--version"], VERSION_TIMEOUT)
    except OSError as error:
        raise CompilerUnavailable(f"C compiler {command[0]} does not run: {error}") from error
    return shlex.join(command) if len(command) > 1 else command[0], result.stdout.strip()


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
    text of every included header is part of the cache key. A cached library is returned only
    if its content matches its hash record; a damaged one is rebuilt once, with a warning.
    When the cache cannot be written the library is built into this process's temporary folder
    (paths.scratch_dir), with one warning. Raises CompilerUnavailable (no compiler, a failed or
    too slow compile, a library still damaged after the rebuild).
    """
    target = library_path(source_path, flags, include_dir)
    problem = file_problem(target) if target.exists() else "missing"
    if not problem:
        return target
    if _HUNG:
        raise CompilerUnavailable(_HUNG[0])
    if is_damage(problem):
        warn_once(f"the cached library {target} is damaged ({problem}); rebuilding it")
    for callback in list(_OBSERVERS):
        callback(source_path.name)
    started = time.perf_counter()
    try:
        try:
            _compile(source_path, flags, include_dir, target)
        except OSError as error:  # the cache cannot be written: build for this process only
            warn_once(unwritable_cache_warning(error))
            target = scratch_dir() / target.relative_to(cache_dir())
            if not target.exists() or file_problem(target):
                _compile(source_path, flags, include_dir, target)
    finally:
        with _LOCK:
            _SECONDS[0] += time.perf_counter() - started
    problem = file_problem(target)
    if problem:
        raise CompilerUnavailable(
            f"the library {target} is damaged after rebuilding it ({problem})"
        )
    return target


def _compile(
    source_path: Path, flags: tuple[str, ...], include_dir: Path | None, target: Path
) -> None:
    """Compile into a new temporary name in the target's folder, then install it with its
    hash record (artifacts.install_file)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    temporary = write_exclusive(target.parent, ".so")
    try:
        build(source_path, temporary, flags, include_dir)
        install_file(temporary, target)
    finally:
        if temporary.exists():
            temporary.unlink()


def build(
    source_path: Path,
    output: Path,
    flags: tuple[str, ...] = CFLAGS,
    include_dir: Path | None = None,
) -> Path:
    """Compile a C source into the shared library `output`, outside the cache (the checks of a
    user formulation build there); raises CompilerUnavailable."""
    command = [
        *compiler_command(),
        *flags,
        *([f"-I{include_dir}"] if include_dir is not None else []),
        "-o",
        str(output),
        str(source_path),
        "-lm",
    ]
    try:
        result = _run(command, compile_timeout())
    except OSError as error:
        raise CompilerUnavailable(f"the C compiler does not run: {error}") from error
    if result.returncode != 0:
        raise CompilerUnavailable(f"compiling {source_path.name} failed:\n{result.stderr.strip()}")
    return output


def load_library(source_path: Path, include_dir: Path | None = None) -> ctypes.CDLL:
    """The loaded, verified library of a C source (compiled if absent or damaged)."""
    return ctypes.CDLL(str(compile_library(source_path, include_dir=include_dir)))
