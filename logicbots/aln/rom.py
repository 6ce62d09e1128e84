"""An arbiter part as a ROM: its truth table held in input pins, so many arbiters run as lanes of one netlist.

Why: a sweep's ``aln_quality`` axis gives every trial its own arbiter
(:mod:`logicbots.sweep.arbiters`), so a thousand trials are a thousand
different netlists, and a batch of arenas (:mod:`logicbots.batched`) would
evaluate each as its own controller over a dozen lanes.  But an arbiter is
combinational: everything a trial's arbiter does is its truth table, one
word per output bit over the ``2**n`` input patterns.  So the controller is
rewritten once (:func:`with_rom`) with the part's outputs read from a ROM —
per output bit, a pin for every pattern, selected by a tree of ``mux`` cells
over the part's input pins (a 32 × 4-bit ROM for the paper's five S bits) —
and every lane holds its own trial's table in those pins
(:func:`rom_values`; the tick loop's ``held`` pins, :mod:`logicbots.run`).
The hardware reading is an EPROM burnt with the arbiter's table in place of
the ALN's gates: the same function, so the same run, bit for bit (tested
against the trial run alone with its real ALN arbiter).

The ROM's address is the truth tables' row number: input ``j`` of the part
(in its ``inputs`` order) is bit ``j`` of the address, as
:mod:`logicbots.sim.truthtable` and :mod:`logicbots.aln.train` number rows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import NetlistError
from ..ir import Netlist, NetlistBuilder, Op


@dataclass(frozen=True)
class RomShape:
    """Which part a ROM replaces: its instance name, its input pins and its output bits, in the part's order."""

    part: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]

    @property
    def addresses(self) -> int:
        """Patterns the ROM holds a word for: ``2**len(inputs)``."""
        return 1 << len(self.inputs)

    def pin(self, output: str, address: int) -> str:
        """The name of the pin holding ``output``'s bit at ``address``."""
        return f"{self.part}.rom.{output}.{address}"

    @property
    def pins(self) -> tuple[str, ...]:
        """Every ROM pin, output by output, address by address (the order of :func:`rom_values`)."""
        return tuple(self.pin(o, a) for o in self.outputs for a in range(self.addresses))

    @classmethod
    def of(cls, part: str, arbiter: Netlist) -> "RomShape":
        """The shape of the part ``part`` whose file is ``arbiter`` (its input pins, its outputs)."""
        return cls(part, tuple(i.name for i in arbiter.inputs), tuple(o.name for o in arbiter.outputs))


def with_rom(controller: Netlist, shape: RomShape) -> Netlist:
    """``controller`` with the part's outputs read from ROM pins addressed by the part's inputs.

    The part's inlined output nets (``PART.left.1`` …) keep their ids and
    names; only their driver changes, to a buffer of the ROM's ``mux`` tree,
    so every other net, register, random bit and probe is where it was.  The
    part's own gates are left in place, unread (the controller is loaded with
    any arbiter of the part's shape; the teacher is the smallest).
    """
    names = {n: i for i, n in enumerate(controller.net_names)}
    missing = [f"{shape.part}.{n}" for n in (*shape.inputs, *shape.outputs) if f"{shape.part}.{n}" not in names]
    if missing:
        raise NetlistError(f"robot '{controller.name}' has no part '{shape.part}' of this shape "
                           f"(no net {', '.join(missing)})")
    b = NetlistBuilder(controller.name, controller.source)
    b.cells = list(controller.cells)
    b.net_names = list(controller.net_names)
    for field in ("sensors", "inputs", "outputs", "actuators", "behaviors", "arbiters"):
        setattr(b, field, list(getattr(controller, field)))
    b.pins = controller.pins
    address = [names[f"{shape.part}.{n}"] for n in shape.inputs]
    for out in shape.outputs:
        level = [b.add_pin(shape.pin(out, a)) for a in range(shape.addresses)]
        for select in address:  # bit 0 of the address first: pairs (even, odd) differ in it
            level = [b.add(Op.MUX, (select, level[k + 1], level[k])) for k in range(0, len(level), 2)]
        target = names[f"{shape.part}.{out}"]
        b.cells[target] = type(b.cells[target])(Op.BUF, (level[0],), None, b.cells[target].loc)
    return b.build()


def rom_values(shape: RomShape, words: Sequence[int]) -> np.ndarray:
    """The ROM pins' bits ``(len(shape.pins),)`` for an arbiter whose output ``k`` is the mask ``words[k]``.

    ``words[k]`` has bit ``a`` set when output ``k`` is 1 at address ``a``
    (:func:`logicbots.aln.train.outputs` over every row).
    """
    if len(words) != len(shape.outputs):
        raise ValueError(f"{len(words)} words for {len(shape.outputs)} outputs")
    return np.array([(int(w) >> a) & 1 for w in words for a in range(shape.addresses)], dtype=bool)


__all__ = ["RomShape", "rom_values", "with_rom"]
