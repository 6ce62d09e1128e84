"""One exception family for every mistake a user can make.

Bad netlists, bad scenario files and designs that do not fit a chip all raise
:class:`LogicbotsError` (or a subclass).  Each carries an optional
:class:`SourceLoc`, and :meth:`LogicbotsError.render` prints the compiler-style
message the CLI shows::

    avoid.net:12:9: error: unknown signal 'ir_lft' (did you mean 'ir_l'?)
       12 |   active = ir_lft | ir_r
          |            ^

The CLI catches this family, prints ``render()`` to stderr and exits 1, so a
user never sees a traceback for their own mistake.
"""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass
from typing import Iterable


@dataclass(frozen=True)
class SourceLoc:
    """A place in a source file: 1-based line and column, plus the line's text."""

    file: str
    line: int
    col: int = 1
    text: str = ""

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    def excerpt(self) -> str:
        """The source line and a caret under the column (empty without text).

        Tabs before the column are copied under the line, so the caret lines
        up however wide the terminal shows a tab.
        """
        if not self.text:
            return ""
        gutter = f"{self.line:>5} | "
        pad = "".join("\t" if c == "\t" else " " for c in self.text[: self.col - 1])
        pad += " " * (self.col - 1 - len(pad))  # a column past the end of the text
        caret = " " * (len(gutter) - 2) + "| " + pad + "^"
        return f"{gutter}{self.text.rstrip()}\n{caret}"


class LogicbotsError(Exception):
    """A user-caused error: message, optional location, optional notes.

    ``notes`` are extra located lines (for example every member of a
    combinational loop), printed after the main message.
    """

    severity = "error"

    def __init__(
        self,
        message: str,
        loc: SourceLoc | None = None,
        notes: Iterable[tuple[str, SourceLoc | None]] = (),
    ) -> None:
        super().__init__(message)
        self.message = message
        self.loc = loc
        self.notes = tuple(notes)

    def render(self) -> str:
        """The full text the CLI prints: location, message, excerpt, notes."""
        return _render(self.severity, self.message, self.loc, self.notes)

    def __str__(self) -> str:
        return self.render()


class NetlistError(LogicbotsError):
    """A .net file that cannot be read, parsed or elaborated."""


class ScenarioError(LogicbotsError):
    """A scenario file with a bad key or value."""


class FitError(LogicbotsError):
    """A design that does not fit the chosen device (never truncated)."""


class JedecError(LogicbotsError):
    """A JEDEC file that is malformed or whose checksums are wrong."""


@dataclass(frozen=True)
class Warning_:
    """A diagnostic that does not stop the work (e.g. an unused input)."""

    message: str
    loc: SourceLoc | None = None

    def render(self) -> str:
        """``file:line:col: warning: …`` and the excerpt, as errors print."""
        return _render("warning", self.message, self.loc, ())


def _render(
    severity: str,
    message: str,
    loc: SourceLoc | None,
    notes: tuple[tuple[str, SourceLoc | None], ...],
) -> str:
    head = f"{loc}: {severity}: {message}" if loc else f"{severity}: {message}"
    parts = [head]
    if loc and loc.excerpt():
        parts.append(loc.excerpt())
    for note, note_loc in notes:
        parts.append(f"{note_loc}: note: {note}" if note_loc else f"note: {note}")
        if note_loc and note_loc.excerpt():
            parts.append(note_loc.excerpt())
    return "\n".join(parts)


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest candidate, or an empty string."""
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def cannot_write(path: str | os.PathLike, err: OSError) -> LogicbotsError:
    """The error for an output file the system refused (missing folder, full disk, permissions)."""
    return LogicbotsError(f"cannot write {os.fspath(path)}: {err.strerror or err}")
