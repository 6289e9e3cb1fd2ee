"""Writing a file safely: a new temporary file beside it, created exclusively, renamed over it.

The temporary name is random and created with O_EXCL (tempfile.mkstemp), so a writer never
opens a file or a symbolic link that was already there; the rename replaces a link itself, never
the file it points to. The file gets the permissions open() would give it (the umask's). A reader (or a run killed half-way) never sees a truncated file.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Permissions of a written file: what open() would give it (mkstemp makes it private).
FILE_MODE = 0o666 & ~_umask()


def replace_file(path: Path, write: Callable[[Path], None]) -> None:
    """Write path through `write(temporary path)`, then rename it into place. The temporary
    file keeps the suffix (plotting and numpy pick the format from it); it is removed if
    writing fails."""
    path = Path(path)
    fd, name = tempfile.mkstemp(
        prefix=f".{path.stem}-", suffix=f".partial{path.suffix}", dir=path.parent
    )
    try:
        os.fchmod(fd, FILE_MODE)
    finally:
        os.close(fd)
    try:
        write(Path(name))
        os.replace(name, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(name)
        raise


def replace_text(path: Path, text: str, encoding: str = "utf-8") -> None:
    """Write text to path through a temporary file (replace_file)."""
    replace_file(path, lambda p: p.write_text(text, encoding=encoding))
