"""The ``.net`` language: text → tokens → AST → Netlist IR.

Public API::

    load_netlist(path, *, warn=None, switches=None) -> Netlist   # read a file (size/encoding checked)
    parse_netlist(text, filename="<string>", *, warn=None, switches=None) -> Netlist
    lower_text(netlist) -> str                      # stable flat text; parses back

``switches`` sets constant wires (``wire monitor_on = 1``) to 0 or 1 before
elaboration (:mod:`logicbots.lang.switches`): an experiment's variants.

Every mistake raises :class:`logicbots.errors.NetlistError` with a
``file:line:col`` location; ``warn`` receives :class:`Warning_` diagnostics
(a sensor or input that nothing reads).  The language reference is
``netlists/README.md``.
"""

from __future__ import annotations

import os
from typing import Callable, Mapping

from ..errors import NetlistError, Warning_
from ..ir import Netlist
from ..reading import read_text
from .elaborate import elaborate
from .lower import lower_text
from .parser import parse
from .switches import Switches, set_switches

__all__ = ["load_netlist", "parse_netlist", "lower_text", "MAX_NETLIST_BYTES", "Switches"]

#: A netlist is a page or two of text; anything larger is refused unread.
MAX_NETLIST_BYTES = 1024 * 1024


def parse_netlist(
    text: str,
    filename: str = "<string>",
    *,
    warn: Callable[[Warning_], None] | None = None,
    parts: Mapping[str, str] | None = None,
    switches: Switches | None = None,
) -> Netlist:
    """Parse and elaborate ``.net`` source text into a checked Netlist.

    ``parts``: part name → file read instead of the one its ``part`` line names.
    ``switches``: constant wire → 0 or 1, set in the parsed program before
    elaboration; a name that is not a constant wire is refused.
    """
    if text.startswith("\ufeff"):
        text = text[1:]
    program = set_switches(parse(text, filename), switches or {})
    return elaborate(program, warn=warn, parts=parts, load=load_netlist)


def load_netlist(
    path: str | os.PathLike,
    *,
    warn: Callable[[Warning_], None] | None = None,
    parts: Mapping[str, str] | None = None,
    switches: Switches | None = None,
) -> Netlist:
    """Read a ``.net`` file (``switches`` as :func:`parse_netlist`); unreadable, oversized or non-UTF-8 files raise NetlistError."""
    text = read_text(path, MAX_NETLIST_BYTES, "netlist", NetlistError)
    return parse_netlist(text, os.fspath(path), warn=warn, parts=parts, switches=switches)
