"""SceneError: one line naming the file, the key path and what is allowed."""

from __future__ import annotations

from pathlib import Path

MAX_FIELD = 200  # characters of each part of an error line (file, key, message)


def one_line(text: str, limit: int = MAX_FIELD) -> str:
    """Text with line breaks and other unprintable characters escaped, so that it stays on one
    line, and cut to `limit` characters (a 100,000-character name stays readable)."""
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    if len(text) <= limit:
        return text
    return f"{text[: limit - 30]}... ({len(text)} characters)"


class SceneError(Exception):
    """A mistake in a scene: one line naming the file, the key path and what is allowed."""

    def __init__(self, file: str | Path, key: str, message: str, line: int | None = None) -> None:
        self.file = one_line(str(file))
        self.key = one_line(key)
        self.message = one_line(" ".join(str(message).split()), 2 * MAX_FIELD)
        self.line = line
        super().__init__(str(self))

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.key}: {self.message}" if self.key else f"{where}: {self.message}"
