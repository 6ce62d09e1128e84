"""A board of programmed chips, simulated from their fuses through the board's wires.

Why: each chip of a split set computes part of the netlist; only the chips
together, joined as the board netlist says, compute all of it.  This reads
each ``.jed`` into the fuse-level simulator (:class:`~.chipsim.Chip`, which
knows nothing of the fitter) and settles the wires between the chips: every
chip is evaluated on the present wire values, the wires driven by chip pins
take the new pin values, until nothing changes.  The exporter's wires
between chips form no loop, so this ends; a wrong fuse can make a
combinational loop through the pins (:mod:`.boardloop`), found when the
chips are read (:attr:`BoardChips.loop`), and then no lane is settled,
whatever the iteration reached: a loop has no one value.  A board that
keeps changing is reported as unsettled lanes too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import JedecError, SourceLoc
from .board import BoardSpec
from .boardloop import Loop, find_loop
from .chipsim import Chip
from .devices import DEVICES
from .jedec import load_jedec
from .verify import pin_map_from_notes


@dataclass(frozen=True)
class BoardTick:
    """One evaluation of the board: wire values, output pins, each chip's next register contents."""

    wires: dict[str, np.ndarray]
    outputs: dict[str, np.ndarray]  # netlist output name → pin value
    driven: dict[str, np.ndarray]  # netlist output name → the pin is driven
    next_q: tuple[dict[int, np.ndarray], ...]
    settled: np.ndarray


class BoardChips:
    """The chips of a board file, read from their ``.jed`` files and checked against the board's pins."""

    def __init__(self, spec: BoardSpec, chips: tuple[Chip, ...]) -> None:
        self.spec = spec
        self.chips = chips
        self.inputs: list[list[tuple[int, str]]] = [[] for _ in chips]  # chip → (pin, wire)
        self.driven: list[list[tuple[int, str]]] = [[] for _ in chips]  # chip → (pin, wire)
        for net in spec.nets:
            for p in net.loads:
                self.inputs[p.chip].append((p.pin, net.name))
            if net.driver is not None:
                self.driven[net.driver.chip].append((net.driver.pin, net.name))
        #: A combinational loop through the chips' pins and the board's wires (None: there is none).
        self.loop: Loop | None = find_loop(chips, spec.nets, [c.ref for c in spec.chips])

    def powerup(self, lanes: int) -> tuple[dict[int, np.ndarray], ...]:
        return tuple(c.powerup(lanes) for c in self.chips)

    def evaluate(self, sources: dict[str, np.ndarray], q: tuple[dict[int, np.ndarray], ...]) -> BoardTick:
        """The board for wire values ``sources`` (thresholder and random bits, by name) and contents ``q``."""
        # Every chip answers for every lane, even one that reads no wire and holds no register (a chip
        # of constants): its wires are then as many lanes as the rest.
        lanes = max((np.size(v) for v in (*sources.values(), *(x for qk in q for x in qk.values()))), default=1)
        zeros = np.zeros(lanes, dtype=bool)
        wires = {k: np.broadcast_to(np.asarray(v, dtype=bool), (lanes,)) for k, v in sources.items()}
        ticks = []
        changed = np.zeros(lanes, dtype=bool)
        for _ in range(len(self.spec.nets) + 2):
            ticks = [chip.evaluate({pin: wires.get(w, zeros) for pin, w in self.inputs[k]}, q[k], lanes)
                     for k, chip in enumerate(self.chips)]
            changed = np.zeros(lanes, dtype=bool)
            for k, pins in enumerate(self.driven):
                for pin, w in pins:
                    new = ticks[k].values[pin]
                    changed |= new != wires.get(w, zeros)
                    wires[w] = new
            if not changed.any():
                break
        settled = ~changed & (self.loop is None)
        for t in ticks:
            settled = settled & t.settled
        outputs, driven = {}, {}
        for name, p, _ in self.spec.outputs:
            outputs[name] = ticks[p.chip].values[p.pin]
            driven[name] = ticks[p.chip].driven[p.pin]
        return BoardTick(wires, outputs, driven, tuple(t.next_q for t in ticks), settled)


def read_chips(spec: BoardSpec) -> BoardChips:
    """Each chip's ``.jed`` (beside the board file), as a :class:`Chip`, its notes held against the board.

    Refused: a missing or unreadable ``.jed``, one for another device, and a
    board pin whose signal the chip's ``N PIN`` notes put on another pin.
    """
    chips = []
    for k, ref in enumerate(spec.chips):
        path = spec.jedec_path(k)
        jed = load_jedec(path)
        dev = DEVICES[ref.device]
        if jed.qf != dev.n_fuses:
            raise JedecError(f"{ref.ref}: the file has QF{jed.qf}; a {dev.name} has {dev.n_fuses} fuses",
                             SourceLoc(path, 1))
        try:
            chip = Chip(dev, jed.fuses)
        except JedecError as err:
            raise JedecError(err.message, SourceLoc(path, 1)) from None
        notes = pin_map_from_notes(jed).pins
        for p in _refs(spec, k):
            if notes.get(p.signal, p.pin) != p.pin:
                raise JedecError(f"{ref.ref}: the board puts '{p.signal}' on pin {p.pin}, the file's notes on "
                                 f"pin {notes[p.signal]}: the board and the chip are from different exports",
                                 SourceLoc(path, 1))
        chips.append(chip)
    return BoardChips(spec, tuple(chips))


def _refs(spec: BoardSpec, k: int):
    for net in spec.nets:
        for p in (*net.loads, *([net.driver] if net.driver else [])):
            if p.chip == k:
                yield p
    for _, p, _ in spec.outputs:
        if p.chip == k:
            yield p
    for _, p, _ in spec.registers:
        if p.chip == k:
            yield p
