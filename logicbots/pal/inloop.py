"""The chip in the loop: fuse maps as the robots' logic (``simulate --chip``).

Why: ``verify-jedec`` proves a fuse map equals its netlist; a builder still
wants to watch the chip push the box, and a fuse map that is wrong should
show what it does to a run.  :class:`ChipLogic` is the tick loop's third
:class:`~logicbots.run.Logic`: the fuse-level simulator (:mod:`.chipsim`,
vectorised over lanes: every robot of a group is a lane of one chip
evaluation) computes the outputs that drive the motors, from the input bits
the netlist's thresholders give and the run's random bits on the chip's
random pins.  The sensors and thresholders stay the netlist's: a chip has
no photocells.

Behaviour ``active`` nets (the trace's ``active``, ``--step``'s driving
behaviour, VCD nets) are not pins of the chip, so they come from the
netlist evaluated beside it, each tick, on the same inputs and random bits
and with the chip's register contents as its register state.  That same
evaluation is what the chip is held against each tick: an output where the
two differ (or one the chip does not drive) is a :class:`Disagreement`,
which ``--step`` shows and the summary counts.  Because the netlist is given
the chip's registers, a wrong fuse is caught on the tick it matters, not
every tick after it.

The pins of every signal come from the file's ``N PIN`` notes or, for a
file with none, the netlist's ``pal`` line, read and checked by
:func:`.verify.program` (the same rules as ``verify-jedec``), so a bad pin
is refused before the run, never found by it.  :class:`ChipLogic` speaks to
the hardware by netlist signal names through :class:`Part`, so one chip
(:class:`OneChip`) and a split set's chips joined by their board file
(:class:`BoardPart`, ``export-pal --split``) are the same to it.
"""

from __future__ import annotations

import glob
import os
from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np

from ..errors import JedecError, LogicbotsError, SourceLoc
from ..ir import Netlist
from ..sim.compiled import Evaluator
from .board import BoardSpec, is_board_file, load_board
from .boardloop import Loop
from .boardsim import BoardChips, read_chips
from .boardverify import check_board
from .chipsim import Chip
from .jedec import load_jedec
from .verify import PinMap, program


@dataclass(frozen=True)
class PartTick:
    """One clock of the programmed part, by netlist signal name."""

    outputs: dict[str, np.ndarray]  # netlist output -> the pin's value (bool, lanes)
    driven: dict[str, np.ndarray]  # netlist output -> the pin is driven
    settled: np.ndarray  # False where combinational feedback kept changing
    state: object  # the register contents after the clock


class Part(Protocol):
    """What :class:`ChipLogic` runs: the programmed hardware, spoken to by netlist signal names.

    One implementation per kind of hardware: :class:`OneChip` for a single
    fuse map, :class:`BoardPart` for a split set's chips and their board.
    """

    #: The files programmed, and one line naming them for a summary.
    files: tuple[str, ...]
    label: str

    def powerup(self, lanes: int) -> object: ...

    def evaluate(self, sources: dict[str, np.ndarray], state: object) -> PartTick:
        """Outputs for thresholder and random bits ``sources`` (by name; those with no pin are ignored)."""
        ...

    def registers(self, state: object) -> dict[str, np.ndarray]:
        """The value of each netlist register the contents ``state`` stand for."""
        ...

    def where(self, output: str) -> str:
        """Where an output comes out, for messages (``pin 19``)."""
        ...


class OneChip:
    """A :class:`Part`: one fuse map in the fuse-level simulator, its signals on the pins ``pins`` says."""

    def __init__(self, path: str, chip: Chip, pins: PinMap, netlist: Netlist) -> None:
        self.files = (path,)
        self.label = f"{os.path.basename(path)} ({chip.device.name})"
        self.chip = chip
        self.pins = pins
        self._outputs = [(o.name, pins.pins[o.name]) for o in netlist.outputs]
        # A register's value is its pin's, complemented where the chip stores it inverted.
        self._registers = [(netlist.net_names[n], pins.pins[netlist.net_names[n]]) for n in netlist.dff_nets]

    def powerup(self, lanes: int) -> dict[int, np.ndarray]:
        return self.chip.powerup(lanes)

    def evaluate(self, sources: dict[str, np.ndarray], state: dict[int, np.ndarray]) -> PartTick:
        pins = self.pins.pins
        tick = self.chip.evaluate({pins[n]: v for n, v in sources.items() if n in pins}, state)
        return PartTick({n: tick.values[p] for n, p in self._outputs}, {n: tick.driven[p] for n, p in self._outputs},
                        tick.settled, tick.next_q)

    def registers(self, state: dict[int, np.ndarray]) -> dict[str, np.ndarray]:
        chip, inverted = self.chip, self.pins.inverted
        return {r: chip.register_pin(chip.cell(p), state[p]) ^ (r in inverted) for r, p in self._registers}

    def where(self, output: str) -> str:
        return f"pin {self.pins.pins[output]}"


class BoardPart:
    """A :class:`Part`: a split set's chips (:mod:`.boardsim`, each from its fuses) joined by the board's wires."""

    def __init__(self, spec: BoardSpec, board: BoardChips) -> None:
        self.files = (spec.path, *(spec.jedec_path(k) for k in range(len(spec.chips))))
        devices = ", ".join(f"{c.ref} {c.device}" for c in spec.chips)
        self.label = f"{os.path.basename(spec.path)} ({len(spec.chips)} chips: {devices})"
        self.board = board
        self._where = {name: f"{spec.chips[p.chip].ref} pin {p.pin}" for name, p, _ in spec.outputs}

    def powerup(self, lanes: int) -> tuple[dict[int, np.ndarray], ...]:
        return self.board.powerup(lanes)

    def evaluate(self, sources: dict[str, np.ndarray], state: tuple[dict[int, np.ndarray], ...]) -> PartTick:
        tick = self.board.evaluate(sources, state)
        return PartTick(tick.outputs, tick.driven, tick.settled, tick.next_q)

    def registers(self, state: tuple[dict[int, np.ndarray], ...]) -> dict[str, np.ndarray]:
        chips = self.board.chips
        return {name: chips[p.chip].register_pin(chips[p.chip].cell(p.pin), state[p.chip][p.pin]) ^ inverted
                for name, p, inverted in self.board.spec.registers}

    def where(self, output: str) -> str:
        return self._where[output]


@dataclass(frozen=True)
class ChipSet:
    """The programmed part a netlist's robots carry, every pin resolved and checked against that netlist."""

    netlist: Netlist
    part: Part

    def logic(self, netlist: Netlist, lanes: int, probes: tuple[int, ...]) -> "ChipLogic":
        """A :data:`~logicbots.run.LogicFactory`: this part for ``lanes`` robots."""
        if netlist is not self.netlist:
            raise ValueError(f"the chips were resolved for '{self.netlist.name}', not '{netlist.name}'")
        return ChipLogic(self, lanes, probes)


def load_chips(paths: Sequence[str | os.PathLike], netlist: Netlist) -> ChipSet:
    """Read the ``--chip`` files and resolve them against ``netlist``, refusing what cannot run.

    One fuse map (its pins from its notes or the netlist's pal line); or a
    split set: its ``NAME.board.json``, or every ``.jed`` of the set (the
    board file beside them that lists exactly those is read).  Refused, each
    with one clear error (a :class:`LogicbotsError`): a file that does not
    read as JEDEC or as a board file, a fuse map of another device, files
    made for another netlist, a signal with no pin (an output the chips do
    not carry included), a pin its cell cannot carry, chips no board joins,
    and fuses that make a combinational loop through the pins (no one value
    to simulate: real chips latch or oscillate on it).
    """
    if not paths:
        raise ValueError("no chip files")
    paths = [os.fspath(p) for p in paths]
    boards = [p for p in paths if is_board_file(p)]
    if boards:
        if len(paths) > 1:
            raise LogicbotsError(f"--chip {boards[0]} is a board file, which names every chip of its set: "
                                 "give it alone, or the set's .jed files without it")
        return _board_chips(load_board(boards[0]), netlist)
    if len(paths) > 1:
        return _board_chips(load_board(_board_of(paths)), netlist)
    path = paths[0]
    jed = load_jedec(path)
    programmed = program(jed, netlist)
    pins = programmed.pins
    if pins.netlist is not None and pins.netlist != netlist.name:
        note = next((loc for note, loc in zip(jed.notes, jed.note_locs) if note.split()[:1] == ["NETLIST"]), None)
        raise JedecError(
            f"the fuse map was exported from '{pins.netlist}' (its N NETLIST note), not from "
            f"'{netlist.name}': give the chip made for this netlist (export-pal {netlist.name})",
            note or SourceLoc(path, 1),
        )
    _refuse_loop(programmed.chip.loop, path)
    return ChipSet(netlist, OneChip(path, programmed.chip, pins, netlist))


def _board_chips(spec: BoardSpec, netlist: Netlist) -> ChipSet:
    """A split set as ``verify-jedec`` reads one: the board held against the netlist, each chip from its file."""
    check_board(spec, netlist)
    board = read_chips(spec)
    _refuse_loop(board.loop, spec.path)
    return ChipSet(netlist, BoardPart(spec, board))


def _refuse_loop(loop: Loop | None, path: str) -> None:
    if loop is not None:
        raise JedecError(f"the fuses make a {loop}: such a loop has no one value (real chips latch or "
                         "oscillate on it), so it cannot be simulated", SourceLoc(path, 1))


def _board_of(paths: list[str]) -> str:
    """The board file beside the ``.jed`` files ``paths`` that lists exactly them."""
    want = {os.path.realpath(p) for p in paths}
    folder = os.path.dirname(os.path.realpath(paths[0]))
    candidates = sorted(glob.glob(os.path.join(glob.escape(folder), "*.board.json")))
    for candidate in candidates:
        try:
            spec = load_board(candidate)
        except JedecError:
            continue  # not the set's board; the error below names what is missing
        if {os.path.realpath(spec.jedec_path(k)) for k in range(len(spec.chips))} == want:
            return candidate
    seen = f" (found {', '.join(os.path.basename(c) for c in candidates)}, for other chips)" if candidates else ""
    raise LogicbotsError(
        f"{len(paths)} --chip files: a design over several chips runs from the board file that joins them, "
        f"and no *.board.json in {folder or '.'} lists exactly these{seen}; "
        "export-pal --split writes the set with its board"
    )


@dataclass(frozen=True)
class Disagreement:
    """One output of one robot on one tick where the chip and the netlist differ."""

    lane: int
    output: str
    where: str  # where the output comes out (``pin 19``)
    chip: int | None  # None: the chip does not drive the pin
    netlist: int

    def __str__(self) -> str:
        chip = "not driven" if self.chip is None else str(self.chip)
        return f"{self.output} ({self.where}): chip {chip}, netlist {self.netlist}"


class ChipLogic:
    """A :class:`~logicbots.run.Logic`: the chip set's part for ``lanes`` robots, with its register contents.

    After each ``step``, ``agree`` is ``(n_outputs, lanes)``: where the chip's
    output equals the netlist's on this tick's inputs and register contents
    (see the module docstring); ``ticks_compared`` and ``disagreeing`` count
    robot-ticks over the run.
    """

    def __init__(self, chips: ChipSet, lanes: int, probes: tuple[int, ...]) -> None:
        nl = chips.netlist
        self.chips = chips
        self.lanes = lanes
        self._part = chips.part
        self._state = self._part.powerup(lanes)
        self._inputs = [i.name for i in nl.inputs]
        self._rand = [nl.net_names[n] for n in nl.rand_nets]
        self._outputs = [o.name for o in nl.outputs]
        self._dffs = [nl.net_names[n] for n in nl.dff_nets]
        self._netlist = Evaluator(nl, max(lanes, 1), probes=probes)
        shape = (len(nl.outputs), lanes)
        self.agree = np.ones(shape, dtype=bool)
        self.chip_outputs = np.zeros(shape, dtype=bool)
        self.netlist_outputs = np.zeros(shape, dtype=bool)
        self.driven = np.ones(shape, dtype=bool)
        self.ticks_compared = 0
        self.disagreeing = 0
        self.first: tuple[int, Disagreement] | None = None  # (tick of this logic, the first disagreement)

    def registers(self) -> np.ndarray:
        """The netlist's register values ``(n_dff, lanes)`` the part's register contents stand for."""
        values = self._part.registers(self._state)
        return np.array([values[r] for r in self._dffs], dtype=bool).reshape(len(self._dffs), self.lanes)

    def step(self, bits: np.ndarray, rand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The chip's outputs and the netlist's probes; compares the two's outputs and clocks the chip."""
        sources = dict(zip(self._inputs, bits))
        sources.update(zip(self._rand, rand))
        tick = self._part.evaluate(sources, self._state)
        # A chip none of whose pins differs between lanes (every output constant, no input pin) is
        # evaluated as one lane by the simulator; broadcast gives every robot that lane.
        lanes = (self.lanes,)
        outputs = np.array([np.broadcast_to(tick.outputs[o], lanes) for o in self._outputs], dtype=bool)
        driven = np.array([np.broadcast_to(tick.driven[o], lanes) for o in self._outputs], dtype=bool)
        outputs, driven = outputs.reshape(self.chip_outputs.shape), driven.reshape(self.chip_outputs.shape)
        driven &= np.broadcast_to(tick.settled, lanes)
        self._netlist.state = self.registers()
        want = self._netlist.step(bits, rand)
        self.chip_outputs, self.netlist_outputs, self.driven = outputs, want.outputs, driven
        self.agree = driven & (outputs == want.outputs)
        wrong = ~self.agree.all(axis=0)
        if self.first is None and wrong.any():
            self.first = (self.ticks_compared // max(self.lanes, 1), self.disagreements(int(np.argmax(wrong)))[0])
        self.ticks_compared += self.lanes
        self.disagreeing += int(np.count_nonzero(wrong))
        self._state = tick.state
        return outputs, want.probes

    def disagreements(self, lane: int) -> list[Disagreement]:
        """The outputs of robot ``lane`` where the chip and the netlist differed on the last step."""
        out = []
        for i, name in enumerate(self._outputs):
            if not self.agree[i, lane]:
                chip = int(self.chip_outputs[i, lane]) if self.driven[i, lane] else None
                out.append(Disagreement(lane, name, self._part.where(name), chip, int(self.netlist_outputs[i, lane])))
        return out
