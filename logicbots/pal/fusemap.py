"""A :class:`~.fit.Fit` as a fuse array, the way GALasm 2.1 fills it.

GALasm's conventions, kept so that our ``.jed`` is the file GALasm would
assemble from our ``.pld``:

* the AND array starts all 1 (every link open: a row of 1s is TRUE);
* an output's products fill its rows in equation order; in GAL16V8 complex
  mode, for combinational outputs in registered mode, and on every 22V10 and
  PAL16L8 cell, the first row is the output enable and is left all 1
  (always enabled);
* the rows after the last product, and every row of an unused cell or of a
  cell used as an input, are set to 0 (FALSE: on an input cell this also
  keeps the output buffer off);
* XOR (S0) = 1 for active-high outputs; GAL16V8 AC1 = 1 for input cells and
  for tristate (complex-mode and registered-mode combinational) outputs;
  GAL22V10 S1 = 1 for combinational outputs and inputs, 0 for registers and
  unused cells; all 64 PTD fuses 1;
* the signature is the first 8 characters of the design name, MSB first;
* on the 22V10 a registered pin's feedback column carries /Q, so a literal
  of a registered pin uses the other column of the pair.
"""

from __future__ import annotations

import numpy as np

from .devices import (
    G16_AC0,
    G16_AC1,
    G16_MODE_BITS,
    G16_PTD,
    G16_SIG,
    G16_SYN,
    G16_XOR,
    G22_AR_ROW,
    G22_S,
    G22_SIG,
    G22_SP_ROW,
    GAL16V8,
    GAL22V10,
    PAL16L8,
    SIGNATURE_BYTES,
    columns,
    g16_index,
    g22_index,
)
from .fit import Fit


def signature(name: str) -> bytes:
    """The 8 signature bytes GALasm takes from the ``.pld``'s second line."""
    return name.encode("ascii", "replace")[:SIGNATURE_BYTES].ljust(SIGNATURE_BYTES, b"\0")


def signature_text(name: str) -> str:
    """The ``.pld`` signature line: the design name's first 8 characters."""
    return name[:SIGNATURE_BYTES]


def fuses(fit: Fit) -> np.ndarray:
    """The full fuse array (uint8 0/1, length QF) for a fitted design."""
    dev = fit.device
    out = np.zeros(dev.n_fuses, dtype=np.uint8)
    logic = np.ones((dev.n_rows, dev.n_cols), dtype=np.uint8)
    cols = columns(dev, fit.mode)
    registered_pins = {c.pin for c in fit.cells if c.role == "reg"}
    for cell in fit.cells:
        block = dev.cell(cell.pin)
        if cell.role in ("unused", "input"):
            logic[block.first_row : block.first_row + block.rows] = 0
            continue
        has_enable = not (dev is GAL16V8 and (fit.mode == "simple" or cell.role == "reg"))
        row = block.first_row + (1 if has_enable else 0)
        for product in cell.products:
            for pin, positive in product:
                negate = not positive
                if dev is GAL22V10 and pin in registered_pins:
                    negate = not negate  # feedback is /Q
                logic[row, cols[pin] + (1 if negate else 0)] = 0
            row += 1
        logic[row : block.first_row + block.rows] = 0
    if dev is GAL22V10:
        logic[G22_AR_ROW] = 0  # no asynchronous reset
        logic[G22_SP_ROW] = 0  # no synchronous preset
    out[: dev.n_rows * dev.n_cols] = logic.reshape(-1)
    if dev is GAL16V8:
        syn, ac0 = G16_MODE_BITS[fit.mode]
        for cell in fit.cells:
            k = g16_index(cell.pin)
            if cell.role in ("comb", "reg") and cell.active_high:
                out[G16_XOR + k] = 1
            tristate = cell.role == "comb" and fit.mode != "simple"
            if cell.role == "input" or tristate:
                out[G16_AC1 + k] = 1
        out[G16_SIG : G16_SIG + 64] = _sig_bits(fit.design.name)
        out[G16_PTD : G16_PTD + 64] = 1
        out[G16_SYN], out[G16_AC0] = syn, ac0
    elif dev is GAL22V10:
        for cell in fit.cells:
            k = g22_index(cell.pin)
            if cell.role in ("comb", "reg") and cell.active_high:
                out[G22_S + 2 * k] = 1
            if cell.role in ("comb", "input"):
                out[G22_S + 2 * k + 1] = 1
        out[G22_SIG : G22_SIG + 64] = _sig_bits(fit.design.name)
    else:
        assert dev is PAL16L8
    return out


def _sig_bits(name: str) -> np.ndarray:
    return np.unpackbits(np.frombuffer(signature(name), dtype=np.uint8), bitorder="big")
