"""The ``.net`` language: text → tokens → AST → Netlist IR.

Public API::

    load_netlist(path, *, warn=None) -> Netlist     # read a file (size/encoding checked)
    parse_netlist(text, filename="<string>", *, warn=None) -> Netlist
    lower_text(netlist) -> str                      # stable flat text; parses back

Every mistake raises :class:`logicbots.errors.NetlistError` with a
``file:line:col`` location; ``warn`` receives :class:`Warning_` diagnostics
(a sensor or input that nothing reads).  The language reference is
``netlists/README.md``.
"""

from __future__ import annotations

import os
from typing import Callable

from ..errors import NetlistError, SourceLoc, Warning_
from ..ir import Netlist
from .elaborate import elaborate
from .lower import lower_text
from .parser import parse

__all__ = ["load_netlist", "parse_netlist", "lower_text", "MAX_NETLIST_BYTES"]

#: A netlist is a page or two of text; anything larger is refused unread.
MAX_NETLIST_BYTES = 1024 * 1024


def parse_netlist(
    text: str, filename: str = "<string>", *, warn: Callable[[Warning_], None] | None = None
) -> Netlist:
    """Parse and elaborate ``.net`` source text into a checked Netlist."""
    if text.startswith("\ufeff"):
        text = text[1:]
    return elaborate(parse(text, filename), warn=warn)


def load_netlist(
    path: str | os.PathLike, *, warn: Callable[[Warning_], None] | None = None
) -> Netlist:
    """Read a ``.net`` file; unreadable, oversized or non-UTF-8 files raise NetlistError."""
    name = os.fspath(path)
    where = SourceLoc(name, 1, 1)
    if os.path.isdir(name):
        raise NetlistError("is a directory, not a netlist file", where)
    try:
        with open(name, "rb") as f:
            data = f.read(MAX_NETLIST_BYTES + 1)
    except FileNotFoundError:
        raise NetlistError("no such file", where) from None
    except OSError as err:
        raise NetlistError(f"cannot read file: {err.strerror or err}", where) from None
    if len(data) > MAX_NETLIST_BYTES:
        raise NetlistError(
            f"file is larger than {MAX_NETLIST_BYTES} bytes (1 MiB): too large to be a netlist", where
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        before = data[: err.start]
        line = before.count(b"\n") + 1
        line_start = before.rfind(b"\n") + 1
        col = len(before[line_start:].decode("utf-8", errors="replace")) + 1
        end = data.find(b"\n", err.start)
        line_text = data[line_start: len(data) if end < 0 else end].decode("utf-8", errors="replace")
        raise NetlistError(
            f"not UTF-8 text: byte 0x{data[err.start]:02x} cannot be decoded",
            SourceLoc(name, line, col, line_text),
        ) from None
    return parse_netlist(text, name, warn=warn)
