"""A progress bar on stderr, drawn only when stderr is a terminal.

Long runs (simulate, experiments, bench) show how far they are; pipes and CI
logs stay clean.
"""

from __future__ import annotations

import sys
import time
from typing import IO


class Progress:
    """``with Progress(total, "simulate") as bar: bar.update(k)``."""

    def __init__(self, total: int, label: str, stream: IO[str] | None = None, width: int = 30) -> None:
        self.total = max(total, 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.width = width
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty())
        self._last = 0.0
        self._start = time.monotonic()

    def update(self, done: int, note: str = "") -> None:
        """Show ``done`` of ``total`` (at most ten redraws a second, and the last)."""
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < 0.1 and done < self.total:
            return
        self._last = now
        frac = min(done / self.total, 1.0)
        filled = int(frac * self.width)
        rate = done / max(now - self._start, 1e-9)
        bar = "#" * filled + "-" * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {done}/{self.total} {rate:,.0f}/s {note}   ")
        self.stream.flush()

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: object) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
