"""VCD (Value Change Dump) traces of one-bit signals, for GTKWave.

Why: a robot's behaviour bits over time (which behaviour was active, what the
motors were told) are easiest to read as waveforms.  The format is simple
enough to write directly (IEEE 1364 §18): a header declaring one 1-bit
``wire`` per signal, the initial values in ``$dumpvars``, then ``#<time>``
followed by only the signals that changed.  Tick ``t`` is written at time
``t`` in units of ``timescale`` (pass the tick length, e.g. ``"50 ms"``); a
last ``#<ticks>`` marks the end of the final tick.  No ``$date`` is written, so
the same run gives the same file byte for byte.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence

import numpy as np

_TIMESCALE = re.compile(r"^(1|10|100) ?(s|ms|us|ns|ps|fs)$")


def _identifier(i: int) -> str:
    """The i-th short VCD identifier code, over the printable ASCII ``!``..``~``."""
    chars = []
    i += 1
    while i:
        i, r = divmod(i - 1, 94)
        chars.append(chr(33 + r))
    return "".join(reversed(chars))


def format_vcd(
    signal_names: Sequence[str],
    values: np.ndarray,
    timescale: str = "1 ms",
    scope: str = "logicbots",
) -> str:
    """The VCD text for ``values`` of shape ``(ticks, n_signals)`` holding 0/1."""
    values = np.asarray(values)
    if values.ndim != 2 or values.shape[1] != len(signal_names):
        raise ValueError(
            f"values must have shape (ticks, {len(signal_names)}), got {values.shape}"
        )
    if not np.isin(values, (0, 1)).all():
        raise ValueError("values must be 0 or 1")
    if not _TIMESCALE.match(timescale):
        raise ValueError(f"timescale {timescale!r} is not 1/10/100 s|ms|us|ns|ps|fs")
    bits = values.astype(np.uint8)
    ids = [_identifier(i) for i in range(len(signal_names))]
    out = [
        "$version logicbots $end",
        f"$timescale {timescale} $end",
        f"$scope module {_clean(scope)} $end",
    ]
    out += [f"$var wire 1 {code} {_clean(name)} $end" for code, name in zip(ids, signal_names)]
    out += ["$upscope $end", "$enddefinitions $end"]
    if len(bits):
        out.append("#0")
        out.append("$dumpvars")
        out += [f"{b}{code}" for b, code in zip(bits[0], ids)]
        out.append("$end")
        changed = np.flatnonzero((bits[1:] != bits[:-1]).any(axis=1)) + 1
        for t in changed:
            out.append(f"#{t}")
            diff = np.flatnonzero(bits[t] != bits[t - 1])
            out += [f"{bits[t, k]}{ids[k]}" for k in diff]
    out.append(f"#{len(bits)}")
    return "\n".join(out) + "\n"


def write_vcd(
    path: str | Path,
    signal_names: Sequence[str],
    values: np.ndarray,
    timescale: str = "1 ms",
    scope: str = "logicbots",
) -> None:
    """Write :func:`format_vcd` to ``path``."""
    Path(path).write_text(format_vcd(signal_names, values, timescale, scope))


def _clean(name: str) -> str:
    """VCD reference names are one token: whitespace becomes ``_``."""
    return re.sub(r"\s", "_", name) or "_"
