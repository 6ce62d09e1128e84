"""A fuse-level simulator of the three chips, vectorised over many lanes.

Why: the fitter, the fuse-map builder and the JEDEC writer could share a
mistake; this module knows nothing of them.  It reads only a fuse array and
the device's physical layout (:mod:`.devices`) and computes what the pins do:
AND array (a row is TRUE when every connected column is 1; fuse 0 =
connected), the OR of each cell's product rows, XOR polarity, OLMC modes,
output enables, registers and feedback.  ``verify-jedec`` holds it against
the netlist.

Cell behaviour (Q = register content; Q = 0 after power-up):

* GAL16V8 simple (SYN=1 AC0=0): AC1=0 combinational output of 8 rows, always
  driven; AC1=1 input (output off).  pin = sum if XOR=1 else NOT sum.
* GAL16V8 complex (SYN=1 AC0=1): row 0 enables, 7 product rows.
* GAL16V8 registered (SYN=0 AC0=1): AC1=0 register of 8 rows, D = pin value
  to be (XOR=1: D-path inverted, pin = /Q = sum at the clock), driven while
  /OE (pin 11) is low, feedback /Q; AC1=1 as complex.  PTD=0 removes a row.
* GAL22V10: row 0 of each cell enables; S1=1 combinational (pin = sum if S0),
  S1=0 registered (Q = sum at the clock; pin = Q if S0 else /Q; feedback /Q);
  row 0 of the array is the reset (applied with the clock here: the simulator
  has no sub-tick timing), row 131 the synchronous preset.
* PAL16L8: row 0 enables, pin = NOT sum.

Feedback through combinational outputs is settled by iteration (an
oscillating fuse map is reported as unsettled lanes); a map whose array
reads no combinational output is evaluated in one pass.  A map whose
feedback makes a combinational loop (a cell reading, through the array,
a pin that depends on that cell: :attr:`Chip.loop`) has no one value
there, so no lane of it is reported settled, wherever the iteration got.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import JedecError
from ..sim.compiled import ALL_ONES, pack, unpack
from .boardloop import Loop, find_loop
from .devices import (
    G16_AC0,
    G16_AC1,
    G16_PTD,
    G16_SYN,
    G16_XOR,
    G22_AR_ROW,
    G22_S,
    G22_SP_ROW,
    GAL16V8,
    GAL22V10,
    Device,
    columns,
    g16_index,
    g22_index,
)


#: From this many lanes the AND array is evaluated on packed 64-lane words
#: (numpy's bool matrix product is a plain loop; the packed AND is ~6x faster at 1,000 lanes).
PACKED_FROM = 64


@dataclass(frozen=True)
class CellConfig:
    """One output cell as its fuses configure it (decoded once per chip)."""

    pin: int
    kind: str  # "comb", "reg" or "input"
    rows: tuple[int, ...]  # product rows (enable row excluded)
    enable_row: int | None  # None: always driven (or /OE for 16V8 registers)
    xor: int  # 1: pin = sum (active high)


@dataclass(frozen=True)
class Tick:
    """One evaluation: pin values, which pins the chip drives, next register state."""

    values: dict[int, np.ndarray]  # every cell pin (bool, lanes)
    driven: dict[int, np.ndarray]
    next_q: dict[int, np.ndarray]  # registered pins → Q after the clock
    settled: np.ndarray  # False where combinational feedback kept changing


class Chip:
    """A device programmed with a fuse array."""

    def __init__(self, device: Device, fuses: np.ndarray) -> None:
        fuses = np.asarray(fuses, dtype=np.uint8)
        if fuses.shape != (device.n_fuses,):
            raise JedecError(f"{device.name} has {device.n_fuses} fuses, got {fuses.size}")
        self.device = device
        self.fuses = fuses
        n_logic = device.n_rows * device.n_cols
        self.connected = (fuses[:n_logic] == 0).reshape(device.n_rows, device.n_cols)
        self.row_enabled = np.ones(device.n_rows, dtype=bool)
        self.mode: str | None = None
        if device is GAL16V8:
            syn, ac0 = int(fuses[G16_SYN]), int(fuses[G16_AC0])
            modes = {(1, 0): "simple", (1, 1): "complex", (0, 1): "registered"}
            if (syn, ac0) not in modes:
                raise JedecError(f"GAL16V8 architecture bits SYN={syn} AC0={ac0} select no mode")
            self.mode = modes[(syn, ac0)]
            self.row_enabled = fuses[G16_PTD : G16_PTD + 64] == 1
        self.cols = columns(device, self.mode)
        self.cells = tuple(self._decode(c.pin) for c in device.cells)
        # Only a combinational output read back by a row that can be TRUE (enabled, never x & /x)
        # can change on a second pass.
        live = self.row_enabled & ~(self.connected[:, 0::2] & self.connected[:, 1::2]).any(axis=1)
        self._live = live
        loops = [self.cols[c.pin] + d for c in self.cells if c.kind == "comb" and c.pin in self.cols for d in (0, 1)]
        self.feedback = bool(self.connected[live][:, loops].any())
        # Per row, the columns it reads as packed words' mask (rows x columns x 1), for many lanes.
        self._links = self.connected[:, :, None]
        # Every cell at once, as arrays over the cells (cells x ...), so a pass is a few array operations.
        self._pins = [c.pin for c in self.cells]
        self._terms = np.zeros((len(self.cells), device.n_rows), dtype=bool)  # each cell's product rows
        for k, c in enumerate(self.cells):
            self._terms[k, list(c.rows)] = True
        self._term_links = self._terms[:, :, None]
        kinds = np.array([c.kind for c in self.cells])
        self._comb, self._reg = (kinds == "comb")[:, None], (kinds == "reg")[:, None]
        self._xor = np.array([bool(c.xor) for c in self.cells])[:, None]
        self._enable_row = np.array([c.enable_row or 0 for c in self.cells], dtype=np.intp)
        # Driven whatever the rows say: a combinational cell with no enable row (GAL16V8 simple mode).
        self._always = np.array([c.kind == "comb" and c.enable_row is None for c in self.cells])[:, None]
        self._by_oe = np.array([c.kind == "reg" and c.enable_row is None for c in self.cells])[:, None]
        self._reg_index = [k for k, c in enumerate(self.cells) if c.kind == "reg"]
        # The pins the array reads, the column of each, and which of them a combinational cell drives
        # (the only columns that change from one pass to the next).
        self._col_pins = list(self.cols)
        self._col_of = np.array([self.cols[p] for p in self._col_pins], dtype=np.intp)
        cell_of = {c.pin: k for k, c in enumerate(self.cells) if c.kind == "comb"}
        looped = [(j, cell_of[p]) for j, p in enumerate(self._col_pins) if p in cell_of]
        self._looped_cols = np.array([j for j, _ in looped], dtype=np.intp)
        self._looped_cells = np.array([k for _, k in looped], dtype=np.intp)
        #: A combinational loop through this chip's own pins (None: there is none).
        self.loop: Loop | None = find_loop((self,))

    def _decode(self, pin: int) -> CellConfig:
        dev, f = self.device, self.fuses
        block = dev.cell(pin)
        rows = tuple(range(block.first_row, block.first_row + block.rows))
        if dev is GAL16V8:
            k = g16_index(pin)
            xor, ac1 = int(f[G16_XOR + k]), int(f[G16_AC1 + k])
            if self.mode == "simple":
                return CellConfig(pin, "input" if ac1 else "comb", rows, None, xor)
            if self.mode == "registered" and not ac1:
                return CellConfig(pin, "reg", rows, None, xor)
            return CellConfig(pin, "comb", rows[1:], rows[0], xor)
        if dev is GAL22V10:
            k = g22_index(pin)
            s0, s1 = int(f[G22_S + 2 * k]), int(f[G22_S + 2 * k + 1])
            return CellConfig(pin, "comb" if s1 else "reg", rows[1:], rows[0], s0)
        return CellConfig(pin, "comb", rows[1:], rows[0], 0)

    @property
    def registered_pins(self) -> tuple[int, ...]:
        """Pins whose cell the fuses configure as a register."""
        return tuple(self._pins[k] for k in self._reg_index)

    def powerup(self, lanes: int) -> dict[int, np.ndarray]:
        """Register contents after power-up: Q = 0."""
        return {p: np.zeros(lanes, dtype=bool) for p in self.registered_pins}

    def register_pin(self, cell: CellConfig, q: np.ndarray) -> np.ndarray:
        """The pin value a register drives."""
        if self.device is GAL16V8:
            return ~q  # output buffer inverts: pin = /Q
        return q if cell.xor else ~q

    def q_for_pin(self, pin: int, value: np.ndarray) -> np.ndarray:
        """The register content that makes a registered pin read ``value``.

        The pin is Q or /Q, so :meth:`register_pin` is its own inverse.
        """
        return self.register_pin(self.cell(pin), value)

    def cell(self, pin: int) -> CellConfig:
        """The decoded configuration of the cell driving ``pin``."""
        return self.cells[self.device.cell_pins.index(pin)]

    def combinational_reads(self) -> dict[int, frozenset[int]]:
        """Each cell pin the array drives → the pins it reads with no clock between.

        Why: joined through a board's wires these are a dependency graph, and
        a cycle in it is a combinational loop (:mod:`.boardloop`).  A
        combinational cell reads the pins of its product rows and its enable
        row; a register only through its enable row (its product rows are
        clocked into Q); an input cell reads nothing.  A registered pin's
        column is /Q, not the pin, so no row reads that pin; a row that
        cannot be TRUE (disabled, or x and /x) reads nothing.  These are the
        rows the fuse-level BLIF (:mod:`.fuseblif`) writes, so a loop here
        is the loop abc would refuse to read.
        """
        regs = set(self.registered_pins)
        col_pins = [(p, c) for p, c in self.cols.items() if p not in regs]
        reads = {}
        for cell in self.cells:
            if cell.kind == "input":
                continue
            rows = [*([] if cell.enable_row is None else [cell.enable_row]), *(cell.rows if cell.kind == "comb" else ())]
            links = self.connected[[r for r in rows if self._live[r]]]
            reads[cell.pin] = frozenset(p for p, c in col_pins if links[:, c : c + 2].any())
        return reads

    def evaluate(self, inputs: dict[int, np.ndarray], q: dict[int, np.ndarray], lanes: int | None = None) -> Tick:
        """Pins and next register state for external pin values ``inputs`` and contents ``q``.

        ``inputs`` maps pin → bool array (lanes); an output pin that is not
        driven reads its ``inputs`` entry (0 if none).  /OE (pin 11 on a
        registered GAL16V8) is taken from ``inputs`` too, low when absent.  A
        register missing from ``q`` holds 0 (its power-up content).

        ``lanes`` defaults to the longest array given (1 when none is: a
        chip with no input pin and no register computes one value).  Give
        it when the chip is one of several evaluated together: a chip that
        reads no pin must still answer for every lane, or its pins' wires
        are one lane beside the other chips' many.  An array of one lane
        stands for every lane.
        """
        arrays = [*inputs.values(), *q.values()]
        if lanes is None:
            lanes = max((np.size(a) for a in arrays), default=1)
        zeros = np.zeros(lanes, dtype=bool)
        pins = {p: np.broadcast_to(np.asarray(v, dtype=bool), (lanes,)) for p, v in inputs.items()}
        oe = None
        if self.device is GAL16V8 and self.mode == "registered":
            oe = ~pins.get(self.device.oe_pin, zeros)
        q = {p: np.broadcast_to(np.asarray(q[p], dtype=bool), (lanes,)) if p in q else zeros
             for p in self.registered_pins}
        feedback_q = {p: ~q[p] for p in self.registered_pins}  # /Q on both GALs
        external = np.stack([pins.get(p, zeros) for p in self._pins])
        held = np.zeros((len(self.cells), lanes), dtype=bool)  # Q of each register cell
        for k in self._reg_index:
            held[k] = q[self._pins[k]]
        # What a register drives: /Q through the GAL16V8's inverting buffer, Q or /Q by S0 on the GAL22V10.
        reg_out = ~held if self.device is GAL16V8 else held == self._xor
        # Column pins before any cell drives: register feedback /Q, else the pin's external value.
        read = np.array([feedback_q[p] if p in feedback_q else pins.get(p, zeros) for p in self._col_pins],
                        dtype=bool).reshape(len(self._col_pins), lanes)
        changed = zeros
        prev = None
        now = None
        for _ in range(len(self.cells) + 2):
            rows = self._rows(self._columns(read, now))
            sums = self._sums(rows)
            out = np.where(self._reg, reg_out, sums == self._xor)  # combinational: sum if XOR else /sum
            enable = (rows[self._enable_row] | self._always) & (self._comb | self._reg)  # input cells: off
            if oe is not None:
                enable = np.where(self._by_oe, oe, enable)
            now = np.where(enable, out, external)
            if not self.feedback:
                break  # no row reads a combinational output: one pass is settled, and rows are final
            if prev is not None:
                changed = np.any(now != prev, axis=0)
                if not changed.any():
                    break
            prev = now
        if self.feedback:
            rows = self._rows(self._columns(read, now))
            sums = self._sums(rows)
        next_q: dict[int, np.ndarray] = {}
        for k in self._reg_index:
            s = sums[k]
            if self.device is GAL16V8:
                next_q[self._pins[k]] = ~s if self.cells[k].xor else s  # so that pin = /Q = sum when XOR = 1
            else:
                next_q[self._pins[k]] = (s | rows[G22_SP_ROW]) & ~rows[G22_AR_ROW]
        return Tick(dict(zip(self._pins, now)), dict(zip(self._pins, enable)), next_q,
                    ~changed & (self.loop is None))

    def _columns(self, read: np.ndarray, now: np.ndarray | None) -> np.ndarray:
        """(columns, lanes): each column pin's value and its complement.

        ``read`` holds every column pin as the array sees it before the
        cells drive; ``now`` (cells, lanes) what the cells drove on the last
        pass (None before the first), which combinational cells' pins read.
        """
        if now is not None and len(self._looped_cols):
            read = read.copy()
            read[self._looped_cols] = now[self._looped_cells]
        colvals = np.zeros((self.device.n_cols, read.shape[1]), dtype=bool)
        colvals[self._col_of] = read
        colvals[self._col_of + 1] = ~read
        return colvals

    def _sums(self, rows: np.ndarray) -> np.ndarray:
        """(cells, lanes): the OR of each cell's product rows."""
        lanes = rows.shape[1]
        if lanes <= PACKED_FROM:
            return self._terms @ rows  # a bool matrix product: OR of ANDs
        words = pack(rows)
        sums = np.bitwise_or.reduce(np.where(self._term_links, words[None], np.uint64(0)), axis=1)
        return unpack(sums, lanes)

    def _rows(self, colvals: np.ndarray) -> np.ndarray:
        """(rows, lanes): TRUE where every connected column is 1 (and the row is enabled)."""
        lanes = colvals.shape[1]
        if lanes <= PACKED_FROM:  # a bool matrix product: does some connected column read 0?
            return ~(self.connected @ ~colvals) & self.row_enabled[:, None]
        words = pack(colvals)  # 64 lanes a word: AND each row's connected columns, word by word
        rows = np.bitwise_and.reduce(np.where(self._links, words[None], ALL_ONES), axis=1)
        return unpack(rows, lanes) & self.row_enabled[:, None]
