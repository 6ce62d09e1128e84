"""A progress bar on stderr, drawn only when stderr is a terminal.

Long runs (simulate, experiments, bench) show how far they are, how long
they have run and about how long is left; pipes and CI logs stay clean.  The
estimate assumes the rest goes at the rate so far — rough for a sweep whose
runs finish early, but it only ever informs, never decides.
"""

from __future__ import annotations

import sys
import time
from typing import IO, Callable


#: The least fraction of the work done from which an ETA is told (the first ticks say little of the rest).
MIN_WORK = 0.01


def clock_text(seconds: float) -> str:
    """``m:ss`` below an hour, else ``h:mm:ss``."""
    s = int(seconds)
    h, m = divmod(s // 60, 60)
    return f"{h}:{m:02d}:{s % 60:02d}" if h else f"{m}:{s % 60:02d}"


class Progress:
    """``with Progress(total, "simulate") as bar: bar.update(k)``."""

    def __init__(
        self,
        total: int,
        label: str,
        stream: IO[str] | None = None,
        width: int = 30,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.total = max(total, 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.width = width
        self.clock = clock
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty())
        self._last = 0.0
        self._start = clock()

    def line(self, done: int, now: float, work: float | None = None) -> str:
        """The bar for ``done`` of ``total`` at clock time ``now``: count, rate, elapsed and ETA.

        ``work``: the fraction of the whole job done, when the caller knows it
        better than ``done / total`` (batched trials finish in bursts, the slow
        ones last): the bar and the ETA then follow it.
        """
        frac = min(done / self.total, 1.0) if work is None else min(max(work, 0.0), 1.0)
        filled = int(frac * self.width)
        elapsed = max(now - self._start, 0.0)
        rate = done / max(elapsed, 1e-9)
        if work is None:
            eta = clock_text(max(self.total - done, 0) / rate) if done else "?"
        else:
            eta = clock_text(elapsed * (1 - frac) / frac) if frac >= MIN_WORK else "?"
        bar = "#" * filled + "-" * (self.width - filled)
        return (f"{self.label} [{bar}] {done}/{self.total} {rate:,.{0 if rate >= 10 else 2}f}/s "
                f"{clock_text(elapsed)} elapsed, ETA {eta}")

    def update(self, done: int, note: str = "", work: float | None = None) -> None:
        """Show ``done`` of ``total`` (at most ten redraws a second, and the last); ``work`` as :meth:`line`."""
        if not self.enabled:
            return
        now = self.clock()
        if now - self._last < 0.1 and done < self.total:
            return
        self._last = now
        self.stream.write(f"\r{self.line(done, now, work)} {note}   ")
        self.stream.flush()

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: object) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
