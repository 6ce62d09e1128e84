"""Does a board of chips do what a netlist does?  ``verify-jedec NAME.board.json NETLIST``.

The chips come from their fuses (:mod:`.boardsim`), joined by the board's
wires.  The proof, by size:

* at most :data:`EXHAUSTIVE_SOURCES` sources (inputs, random bits,
  registers): every combination, one step each — each output pin driven and
  equal to the netlist's output, each register pin after the clock equal to
  the netlist's next state (the board's registers set from the netlist's,
  as the board file places them) — as ``verify-jedec`` checks one chip;
* more: berkeley-abc's ``cec``/``dsec`` on the chips' fuse-level BLIF
  against the netlist's (:mod:`.fuseblif`).

With registers, seeded random input sequences from power-up, outputs
compared every tick with the compiled evaluator, are a second opinion in
both cases, never the proof.

Before either: a combinational loop through the chips' pins
(:mod:`.boardloop`, which a wrong fuse can make) is a failure of its own,
named pin by pin: the chips then do not compute the netlist, and neither
enumeration nor abc is asked.
"""

from __future__ import annotations

import numpy as np

from ..errors import JedecError, LogicbotsError, SourceLoc
from ..ir import Netlist
from ..sim.truthtable import truth_table
from .board import BoardSpec
from .boardsim import BoardChips, read_chips
from .fuseblif import prove
from .verify import CHUNK, Verdict, random_ticks

#: Sources up to which every combination is checked instead of asking abc (2**20 rows: seconds).
EXHAUSTIVE_SOURCES = 20


def check_board(spec: BoardSpec, netlist: Netlist) -> None:
    """Refuse a board that is not for ``netlist``: its outputs, registers and source wires by name."""
    where = SourceLoc(spec.path or "<board>", 1)
    if spec.netlist != netlist.name:
        raise JedecError(f"the board is for '{spec.netlist}', not '{netlist.name}'", where)
    want = [o.name for o in netlist.outputs]
    if [name for name, _, _ in spec.outputs] != want:
        raise JedecError(f"the board's outputs are not those of '{netlist.name}' ({', '.join(want)})", where)
    regs = [netlist.net_names[d] for d in netlist.dff_nets]
    if sorted(name for name, _, _ in spec.registers) != sorted(regs):
        raise JedecError(f"the board's registers are not those of '{netlist.name}'", where)
    sources = {s.name for s in netlist.inputs} | {netlist.net_names[n] for n in netlist.rand_nets}
    for net in spec.nets:
        if net.driver is None and net.name not in sources:
            raise JedecError(f"board wire '{net.name}' has no driver and is no input of '{netlist.name}'", where)


def verify_board(spec: BoardSpec, netlist: Netlist, seed: int = 0, lanes: int = 64, ticks: int = 200) -> Verdict:
    """Hold the board's chips against ``netlist`` (see the module docstring)."""
    if seed < 0:
        raise LogicbotsError(f"--seed must be >= 0, got {seed}")
    check_board(spec, netlist)
    board = read_chips(spec)
    if board.loop is not None:
        return Verdict(False, 0, _loop_message(board, netlist))
    n_sources = len(netlist.inputs) + len(netlist.rand_nets) + len(netlist.dff_nets)
    if n_sources <= EXHAUSTIVE_SOURCES:
        bad = exhaustive(board, netlist)
        if bad:
            return Verdict(False, 0, bad)
        proof = f"chips and netlist agree on all {1 << n_sources} source combinations"
        checked = 1 << n_sources
    else:
        result = prove(board, netlist)
        if result.equivalent is None:
            return Verdict(False, 0, f"abc could not decide ({result.command}, {result.seconds:.1f} s): "
                                     f"{result.output.strip().splitlines()[-1] if result.output.strip() else ''}")
        if not result.equivalent:
            return Verdict(False, 0, f"abc: the chips' fuse-level equations are NOT equivalent to the netlist "
                                     f"({result.command}, {result.seconds:.1f} s)")
        proof = (f"abc proves the chips' fuse-level equations equal the netlist "
                 f"({result.command}, {result.seconds:.1f} s; {n_sources} sources, too many to enumerate)")
        checked = 0
    if netlist.dff_nets:
        bad = sequences(board, netlist, seed, lanes, ticks)
        if bad:
            return Verdict(False, checked, bad)
        proof += f"; and {lanes} random sequences of {ticks} ticks from power-up agree (seed {seed})"
        checked += lanes * ticks
    return Verdict(True, checked, f"{len(spec.chips)} chips: {proof}")


def _loop_message(board: BoardChips, netlist: Netlist) -> str:
    return f"the chips do not compute '{netlist.name}': {board.loop}"


def exhaustive(board: BoardChips, netlist: Netlist) -> str | None:
    """Every source combination, one step; the first disagreement (a loop through the pins first), or None."""
    if board.loop is not None:
        return _loop_message(board, netlist)
    tt = truth_table(netlist)
    cols = tt.columns()
    regs = {name: (p, inv) for name, p, inv in board.spec.registers}
    for start in range(0, tt.n_rows, CHUNK):
        stop = min(tt.n_rows, start + CHUNK)
        src = tt.source_rows(start, stop)
        sources: dict[str, np.ndarray] = {}
        q: list[dict[int, np.ndarray]] = [dict() for _ in board.chips]
        for j, (name, kind) in enumerate(zip(tt.source_names, tt.source_kinds)):
            if kind == "state":
                p, inv = regs[name]
                chip = board.chips[p.chip]
                q[p.chip][p.pin] = chip.q_for_pin(p.pin, ~src[j] if inv else src[j])
            else:
                sources[name] = src[j]
        tick = board.evaluate(sources, tuple(q))
        for i, (name, kind) in enumerate(zip(tt.result_names, tt.result_kinds)):
            want = cols[i, start:stop]
            if kind == "output":
                got = tick.outputs[name]
                wrong = ~tick.driven[name] | (got != want) | ~tick.settled
                what = f"output '{name}'"
            else:
                p, inv = regs[name[:-1]]
                chip = board.chips[p.chip]
                got = chip.register_pin(chip.cell(p.pin), tick.next_q[p.chip][p.pin]) ^ inv
                wrong = got != want
                what = f"register '{name[:-1]}' after the clock"
            if wrong.any():
                lane = int(np.argmax(wrong))
                vals = " ".join(f"{n}={int(v)}" for n, v in zip(tt.source_names, src[:, lane]))
                return (f"chips and netlist differ: {vals}: {what}: netlist {int(want[lane])}, "
                        f"chips {int(got[lane])}")
    return None


def sequences(board: BoardChips, netlist: Netlist, seed: int, lanes: int, ticks: int) -> str | None:
    """Seeded random inputs from power-up, outputs compared every tick; the first disagreement (a loop first), or None."""
    if board.loop is not None:
        return _loop_message(board, netlist)
    q = board.powerup(lanes)
    for t, sources, want in random_ticks(netlist, seed, lanes, ticks):
        tick = board.evaluate(sources, q)
        for i, o in enumerate(netlist.outputs):
            wrong = ~tick.driven[o.name] | (tick.outputs[o.name] != want[i]) | ~tick.settled
            if wrong.any():
                lane = int(np.argmax(wrong))
                return (f"chips and netlist differ at tick {t} of random sequence {lane} (seed {seed}) from "
                        f"power-up: output '{o.name}': netlist {int(want[i][lane])}, "
                        f"chips {int(tick.outputs[o.name][lane])}")
        q = tick.next_q
    return None
