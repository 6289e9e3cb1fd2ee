"""Where the shipped kernels and the kernel cache live."""

from __future__ import annotations

import importlib.util
import os
import tempfile
from functools import cache
from pathlib import Path

_SCRATCH: list[tempfile.TemporaryDirectory] = []


@cache
def generated_dir() -> Path:
    """The shipped kernels: the installed ``ancf_runtime._generated``, else the checkout's generated/."""
    spec = importlib.util.find_spec("ancf_runtime._generated")
    if spec is not None and spec.submodule_search_locations:
        path = Path(next(iter(spec.submodule_search_locations)))
        if (path / "manifest.json").exists():
            return path
    return Path(__file__).resolve().parent.parent / "generated"


def cache_dir() -> Path:
    """Kernel cache: $ANCF_CACHE_DIR, else $XDG_CACHE_HOME/ancf, else ~/.cache/ancf."""
    if os.environ.get("ANCF_CACHE_DIR"):
        return Path(os.environ["ANCF_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "ancf"


def scratch_dir() -> Path:
    """A temporary folder of this process (removed at exit) for the kernels it needs when the
    cache cannot be written (read-only, or its path runs through a file)."""
    if not _SCRATCH:
        _SCRATCH.append(tempfile.TemporaryDirectory(prefix="ancf-kernels-"))
    return Path(_SCRATCH[0].name)


def unwritable_cache_warning(error: OSError) -> str:
    """The one warning of a process whose kernel cache cannot be written, whatever failed."""
    reason = error.strerror or type(error).__name__
    return (
        f"the kernel cache {cache_dir()} cannot be written ({reason}); this process keeps the "
        "kernels it builds in a temporary folder (set ANCF_CACHE_DIR to a writable folder)"
    )
