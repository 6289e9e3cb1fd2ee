"""Progress on stderr: a bar that rewrites itself on a terminal, or a line every few seconds in
a log (CI, batch jobs, output piped to a file).

Modes (``--progress``): "bar", "log", "none", and "auto", which is "bar" on a terminal and
"log" otherwise. Notes (e.g. "compiling kernels (first run)...") print in both "bar" and "log".
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TextIO

MODES = ("auto", "bar", "log", "none")
LOG_SECONDS = 5.0  # a log line at most this often (and the first after this long)


def is_tty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def resolve(mode: str, stream: TextIO) -> str:
    """The mode that runs: "auto" is "bar" on a terminal, "log" elsewhere."""
    if mode not in MODES:
        raise ValueError(f"unknown progress mode {mode!r}; allowed: {', '.join(MODES)}")
    if mode == "auto":
        return "bar" if is_tty(stream) else "log"
    return mode


def duration(seconds: float) -> str:
    """A duration for people: "42 s", "3 min 05 s", "?" when unknown."""
    if not math.isfinite(seconds):
        return "?"
    if seconds < 60:
        return f"{seconds:.0f} s"
    return f"{int(seconds // 60)} min {int(seconds % 60):02d} s"


def bar(fraction: float, width: int = 24) -> str:
    """[#####-----] of a fraction in [0, 1]."""
    filled = round(width * fraction)
    return f"[{'#' * filled}{'-' * (width - filled)}]"


class Line:
    """One status line: rewritten in place ("bar"), or a new line at most every
    `interval` seconds ("log"), or nothing ("none")."""

    def __init__(
        self,
        stream: TextIO,
        enabled: bool = True,
        mode: str = "auto",
        clock: Callable[[], float] | None = None,
        interval: float | None = None,
    ) -> None:
        self.stream = stream
        self.mode = resolve(mode, stream) if enabled else "none"
        self.enabled = self.mode != "none"
        self.clock = clock or time.perf_counter
        self.interval = LOG_SECONDS if interval is None else interval
        self.started = self.clock()
        self.last_log = self.started
        self.shown = False

    def show(self, text: str) -> None:
        if self.mode == "bar":
            self.stream.write("\r" + text + "\x1b[K")
            self.stream.flush()
            self.shown = True
        elif self.mode == "log" and self.clock() - self.last_log >= self.interval:
            self.last_log = self.clock()
            self.stream.write(f"ancf: {' '.join(text.split())}\n")
            self.stream.flush()

    def note(self, text: str) -> None:
        """A line of its own (bar and log modes), e.g. that kernels are being compiled."""
        if not self.enabled:
            return
        self.close()
        self.stream.write(f"ancf: {text}\n")
        self.stream.flush()

    def close(self) -> None:
        if self.shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self.shown = False


class Progress(Line):
    """A run's progress: the bar once a run has taken `delay` seconds, or a log line."""

    def __init__(
        self,
        stream: TextIO,
        enabled: bool = True,
        delay: float = 1.0,
        clock: Callable[[], float] | None = None,
        mode: str = "auto",
        interval: float | None = None,
    ) -> None:
        super().__init__(stream, enabled, mode, clock, interval)
        self.delay = delay

    def __call__(self, t: float, end_time: float, steps: int) -> None:
        elapsed = self.clock() - self.started
        if not self.enabled or end_time <= 0 or elapsed <= 0:
            return
        if self.mode == "bar" and elapsed < self.delay:  # a log waits its interval instead
            return
        fraction = min(max(t / end_time, 0.0), 1.0)
        eta = elapsed * (1 - fraction) / fraction if fraction > 0 else math.inf
        text = (
            f"{100 * fraction:5.1f}%  t = {t:.4g}/{end_time:.4g} s  "
            f"{steps / elapsed:,.0f} steps/s  ETA {duration(eta)}"
        )
        self.show(f"{bar(fraction)} {text}" if self.mode == "bar" else text)


class SweepProgress(Line):
    """One progress line for a whole sweep; the ETA counts only the cases run now."""

    def __init__(
        self, stream: TextIO, total: int, enabled: bool = True, mode: str = "auto"
    ) -> None:
        super().__init__(stream, enabled and total > 0, mode)
        self.total = total
        self.first: int | None = None  # cases done at the first update: skipped or refused

    def update(self, done: int, failed: int) -> None:
        if not self.enabled:
            return
        self.first = done if self.first is None else self.first
        elapsed, ran = self.clock() - self.started, done - self.first
        eta = elapsed * (self.total - done) / ran if ran > 0 else math.inf
        text = f"{done}/{self.total} cases{f', {failed} failed' if failed else ''}  ETA {duration(eta)}"
        self.show(f"{bar(done / self.total)} {text}" if self.mode == "bar" else f"sweep: {text}")
