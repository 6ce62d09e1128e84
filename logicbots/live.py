"""``logicbots simulate --live``: watch a run in a pygame window as it happens.

The window is an ``on_tick`` callback like the trace and VCD recorders, so it
sees the same ticks they do and never touches the run's random generator: a
run with the window is the run without it.  It does not draw the scene
itself — each tick it shows the Pillow frame of ``logicbots.world.render``
(the same picture as ``--render``), handed over by a ``draw(caption)``
function, so the window and the GIF cannot drift apart.

Ticks are paced to ``fps`` a second (an unpaced run is over before it can be
watched).  Keys: space pauses and resumes, ``s`` or the right arrow steps one
tick while paused, ``q``, Esc or closing the window stops the run
(:class:`WindowClosed`).  When the run ends by itself the last frame stays up
for :data:`HOLD_SECONDS`, or until a key or a close.

pygame is an optional extra (``pip install -e ".[live]"``); it is
imported only when a window is opened.
"""

from __future__ import annotations

import os
import sys
import time
from types import ModuleType, TracebackType
from typing import TYPE_CHECKING, Callable

from .errors import LogicbotsError

if TYPE_CHECKING:
    from PIL import Image

    from .run import TickRecord

#: How long the last frame of a run that ended by itself stays on screen (the GIF holds its last frame as long).
HOLD_SECONDS = 2.0
#: A paused window waits for events this many milliseconds at a time, so Ctrl-C is still heard.
PAUSED_POLL_MS = 100


class WindowClosed(Exception):
    """The user stopped the run from the window (q, Esc or closing it)."""


def load_pygame() -> ModuleType:
    """pygame, imported quietly, or a :class:`LogicbotsError` saying how to install it."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # pygame prints a banner to stdout (--json)
    try:
        import pygame
    except ImportError:
        raise LogicbotsError(
            '--live needs pygame, which is not installed: pip install -e ".[live]" in the logicbots checkout, '
            "or pip install pygame"
        ) from None
    return pygame


def no_display() -> str | None:
    """Why no window can open here (a Linux session with no display and no SDL driver), or None."""
    env = os.environ
    if not sys.platform.startswith("linux") or env.get("SDL_VIDEODRIVER"):
        return None
    if env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"):
        return None
    return (
        "no display to open the --live window on: neither DISPLAY nor WAYLAND_DISPLAY is set "
        "(run it in a desktop session, or use --render FILE.gif instead)"
    )


def preflight(fps: int) -> ModuleType:
    """pygame, once a window is known to be possible (``--fps`` >= 1, pygame installed, a display).

    The CLI calls this before it builds the run and opens any output file, so
    a refused ``--live`` costs nothing and overwrites no earlier trace.
    """
    if fps < 1:
        raise LogicbotsError(f"--fps must be >= 1, got {fps}")
    pygame = load_pygame()
    reason = no_display()
    if reason:
        raise LogicbotsError(reason)
    return pygame


class LiveWindow:
    """A pygame window showing ``draw(caption)`` after every tick, at ``fps`` ticks a second.

    Use as a context manager (``__exit__`` holds the last frame, then closes
    the window) and pass it as the run's ``on_tick`` callback.
    """

    def __init__(self, draw: Callable[[str], Image.Image], fps: int, title: str) -> None:
        self.pygame = pg = preflight(fps)
        self.draw = draw
        self.fps = fps
        self.paused = False
        self.closed = False
        try:
            pg.display.init()
            first = draw(self._caption())
            self.screen = pg.display.set_mode(first.size)
        except pg.error as err:
            pg.display.quit()
            raise LogicbotsError(f"cannot open the --live window: {err}") from None
        pg.display.set_caption(f"{title} — space: pause, s: step, q: quit")
        self.clock = pg.time.Clock()
        self._show(first)

    def __call__(self, record: TickRecord) -> None:
        """Show the tick just run, answer the keys, and wait out the rest of the tick's time."""
        self._show(self.draw(self._caption()))
        self._handle_events()
        self.clock.tick(self.fps)

    def __enter__(self) -> LiveWindow:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if exc_type is None and not self.closed:
            self._hold()
        self.pygame.display.quit()

    def _caption(self) -> str:
        return "paused" if self.paused else ""

    def _show(self, frame: Image.Image) -> None:
        pg = self.pygame
        surface = pg.image.frombuffer(frame.convert("RGB").tobytes(), frame.size, "RGB")
        self.screen.blit(surface, (0, 0))
        pg.display.flip()

    def _handle_events(self) -> None:
        """Every pending event; while paused, wait for a step (return), a resume or a quit."""
        pg = self.pygame
        while True:
            event = pg.event.wait(PAUSED_POLL_MS) if self.paused else pg.event.poll()
            if event.type == pg.NOEVENT:
                if self.paused:
                    continue
                return
            if event.type == pg.QUIT or (event.type == pg.KEYDOWN and event.key in (pg.K_q, pg.K_ESCAPE)):
                self.closed = True
                raise WindowClosed
            if event.type == pg.KEYDOWN and event.key == pg.K_SPACE:
                self.paused = not self.paused
                self._show(self.draw(self._caption()))
            elif event.type == pg.KEYDOWN and event.key in (pg.K_s, pg.K_RIGHT) and self.paused:
                return  # one tick, then paused again
            elif event.type == pg.WINDOWEXPOSED:
                pg.display.flip()

    def _hold(self) -> None:
        """Keep the last frame up for HOLD_SECONDS, ended early by a key or a close."""
        pg = self.pygame
        end = time.monotonic() + HOLD_SECONDS
        while (left := end - time.monotonic()) > 0:
            event = pg.event.wait(max(1, int(left * 1000)))
            if event.type in (pg.QUIT, pg.KEYDOWN):
                return
