"""What the kernel cache trusts: only files whose content matches the hash recorded when they
were written.

Every cached artifact is written under a temporary name that no other process uses (created
exclusively), hashed, and only then renamed into place, after its record: a compiled library
``x.so`` has ``x.so.sha256`` beside it, a generated folder (a kernel variant, a user
formulation) has ``files.sha256`` listing the hash of every file in it. A loader verifies the
content against the record before it imports or loads anything, so a truncated library, a
garbage file, another valid library copied over it or an edited ``.py`` is never loaded: the
caller rebuilds it once, with a warning (:func:`warn_once`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
import warnings
from pathlib import Path

FOLDER_RECORD = "files.sha256"  # {file name: sha256} of a generated folder
_WARNED: set[str] = set()


def warn_once(message: str, stacklevel: int = 2) -> None:
    """A UserWarning that this process shows once, however many modules hit the same cause."""
    if message not in _WARNED:
        _WARNED.add(message)
        warnings.warn(message, stacklevel=stacklevel + 1)


def os_reason(error: OSError) -> str:
    """An OSError in words: "Permission denied: /path" rather than "[Errno 13] ..."."""
    if error.strerror:
        return f"{error.strerror}: {error.filename}" if error.filename else error.strerror
    return str(error)


def sha256_of(path: Path) -> str:
    """The sha256 of a file's content, read in chunks."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def record_of(library: Path) -> Path:
    """The hash record of a cached file (``x.so`` -> ``x.so.sha256``)."""
    return library.with_name(library.name + ".sha256")


def write_exclusive(folder: Path, suffix: str, data: bytes = b"") -> Path:
    """A new file with a random name in folder, created exclusively (O_EXCL: never through a
    link or over another file), holding data; returns its path."""
    fd, name = tempfile.mkstemp(suffix=suffix, prefix=".tmp-", dir=folder)
    with os.fdopen(fd, "wb") as handle:
        handle.write(data)
    return Path(name)


def install_file(built: Path, target: Path) -> None:
    """Move a finished file into the cache: its hash record first, then the file itself, each
    renamed into place, so a reader that sees the file also sees a record."""
    record = write_exclusive(target.parent, ".sha256", (sha256_of(built) + "\n").encode())
    os.replace(record, record_of(target))
    os.replace(built, target)


def file_problem(path: Path) -> str:
    """ "" when a cached file matches its record, else what is wrong (for the warning); a file
    without a record is "missing" (a cache miss, not damage)."""
    try:
        recorded = record_of(path).read_text().strip()
    except FileNotFoundError:
        return "missing"
    except OSError as error:
        return f"its hash record cannot be read ({error.strerror or error})"
    try:
        actual = sha256_of(path)
    except OSError as error:
        return f"it cannot be read ({error.strerror or error})"
    if actual != recorded:
        return "its content does not match the hash recorded when it was written"
    return ""


def write_folder_record(folder: Path) -> None:
    """Record the hash of every file of a folder that is about to be moved into the cache."""
    hashes = {f.name: sha256_of(f) for f in sorted(folder.iterdir()) if f.is_file()}
    (folder / FOLDER_RECORD).write_text(json.dumps(hashes, indent=1) + "\n")


def folder_problem(folder: Path, needed: tuple[str, ...] = ()) -> str:
    """ "" when every file a generated folder's record lists (and every needed file) is there
    with its recorded content; "missing" when the folder is not in the cache; "incomplete"
    when it has no record or lacks a needed file (written by an older ancf: generated again,
    quietly); else what is wrong with it (damage: generated again, with a warning)."""
    if not folder.is_dir():
        return "missing"
    try:
        hashes = json.loads((folder / FOLDER_RECORD).read_text())
    except FileNotFoundError:
        return "incomplete"
    except (OSError, ValueError) as error:
        return f"its {FOLDER_RECORD} record is unreadable ({error})"
    if not isinstance(hashes, dict):
        return f"its {FOLDER_RECORD} record is not a table of hashes"
    if any(name not in hashes for name in needed):
        return "incomplete"
    for name in hashes:
        try:
            if sha256_of(folder / name) != hashes[name]:
                return f"{name} does not match the hash recorded when it was written"
        except OSError as error:
            return f"{name} cannot be read ({error.strerror or error})"
    return ""


def is_damage(problem: str) -> bool:
    """Whether a folder_problem or file_problem is damage (warned about), not a cache miss."""
    return problem not in ("", "missing", "incomplete")


def install_folder(staging: Path, folder: Path) -> None:
    """Move a finished staging folder (with its record) into place; if another process got
    there first with an intact folder, keep that one (same content)."""
    write_folder_record(staging)
    try:
        os.replace(staging, folder)
    except OSError:
        if folder_problem(folder):  # a damaged folder is in the way: set it aside first
            discard(folder)
            with contextlib.suppress(OSError):
                os.replace(staging, folder)


def discard(folder: Path) -> None:
    """Remove a damaged cache folder: renamed aside first (atomic), then deleted."""
    aside = Path(tempfile.mkdtemp(prefix=".damaged-", dir=folder.parent))
    with contextlib.suppress(OSError):
        os.replace(folder, aside / "old")
    shutil.rmtree(aside, ignore_errors=True)
