"""Does a JEDEC file do what a netlist does?  ``logicbots verify-jedec``.

The chip side is the fuse-level simulator (:mod:`.chipsim`) reading the
file; the netlist side is the truth table of the netlist's combinational
part and, for registered designs, the compiled evaluator stepping from
reset.  Nothing of the fitter or the fuse-map builder is used, so an error
there shows up here.  The pin of each signal comes from the file's ``N PIN``
notes (written by ``export-pal``) or from ``pins``.

Checks: (1) every combination of inputs, random bits and register states —
each output pin is driven and equals the netlist output, and each register
pin after the clock equals the netlist's next state; (2) registered designs:
seeded random input sequences from power-up, outputs compared every tick.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import JedecError, SourceLoc
from ..ir import Netlist
from ..sim.compiled import Evaluator
from ..sim.truthtable import truth_table
from .chipsim import Chip
from .devices import BY_FUSE_COUNT, DEVICES
from .jedec import Jedec

#: Lanes per chip evaluation when enumerating (memory bound, not a limit).
CHUNK = 1 << 14


@dataclass(frozen=True)
class PinMap:
    """Where each netlist signal sits on the chip, as the file's notes (or ``--pins``) say."""

    pins: dict[str, int]  # signal → pin
    inverted: frozenset[str]  # registers whose pin holds the complement
    device: str | None
    #: The netlist the file was exported from (its ``N NETLIST`` note), named in a mismatch.
    netlist: str | None = None
    #: Where ``pins`` came from, for the error when a signal has none.
    origin: str = "the JEDEC notes"


@dataclass(frozen=True)
class Verdict:
    """The outcome: agreement, how much was checked, and the counterexample when not."""

    ok: bool
    checked: int  # combinations (plus sequence ticks × lanes)
    message: str


def pin_map_from_notes(jed: Jedec) -> PinMap:
    """The pins named by ``N PIN <n> <signal> <role> [INVERTED]`` and ``N DEVICE`` notes.

    Other notes (and files written by other tools, with none) are ignored:
    the pins can always be given by hand instead.
    """
    pins: dict[str, int] = {}
    inverted: set[str] = set()
    device = netlist = None
    for note in jed.notes:
        words = note.split()
        if len(words) >= 2 and words[0] == "DEVICE":
            device = words[1]
        if len(words) >= 2 and words[0] == "NETLIST":
            netlist = words[1]
        if len(words) >= 4 and words[0] == "PIN" and words[1].isdigit():
            pins[words[2]] = int(words[1])
            if "INVERTED" in words[4:]:
                inverted.add(words[2])
    return PinMap(pins, frozenset(inverted), device, netlist)


def verify(
    jed: Jedec,
    netlist: Netlist,
    pins: PinMap | None = None,
    device: str | None = None,
    seed: int = 0,
    lanes: int = 64,
    ticks: int = 200,
) -> Verdict:
    """Simulate the chip ``jed`` programs and hold it against ``netlist`` (see the module docstring).

    A mismatch is a :class:`Verdict` with ``ok=False``; a file that cannot be
    checked at all (unknown device, fuse count of another chip, a netlist
    output or register with no pin) raises :class:`JedecError`.
    """
    pm = pins or pin_map_from_notes(jed)
    where = SourceLoc(jed.source, 1)
    name = device or pm.device
    dev = DEVICES.get(name.upper()) if name else BY_FUSE_COUNT.get(jed.qf)
    if dev is None:
        raise JedecError(f"cannot tell the device of a {jed.qf}-fuse file; pass --device", where)
    if dev.n_fuses != jed.qf:
        raise JedecError(f"the file has QF{jed.qf}; a {dev.name} has {dev.n_fuses} fuses", where)
    try:
        chip = Chip(dev, jed.fuses)
    except JedecError as err:  # fuses that configure no chip: say which file
        raise JedecError(err.message, where) from None
    tt = truth_table(netlist)
    needed = [("output", o.name) for o in netlist.outputs] + [("register", netlist.net_names[r]) for r in netlist.dff_nets]
    for what, signal in needed:
        if signal not in pm.pins:
            raise JedecError(f"{what} '{signal}' has no pin in {pm.origin}; "
                             f"give every pin with --pins NAME=PIN,...", where)
    cols = tt.columns()
    checked = 0
    for start in range(0, tt.n_rows, CHUNK):
        rows = np.arange(start, min(tt.n_rows, start + CHUNK))
        src = tt.source_rows(start, start + len(rows))
        inputs, q = _chip_sources(chip, tt, src, pm)
        tick = chip.evaluate(inputs, q)
        bad = _compare_rows(chip, tt, cols[:, rows], tick, pm)
        if bad is not None:
            lane, what = bad
            return Verdict(False, checked, _counterexample(tt, src[:, lane], what) + _other_netlist(pm, netlist))
        checked += len(rows)
    if netlist.dff_nets:
        bad_seq = _sequences(chip, netlist, pm, seed, lanes, ticks)
        if bad_seq:
            return Verdict(False, checked, bad_seq + _other_netlist(pm, netlist))
        checked += lanes * ticks
    extra = f" and {lanes} random sequences of {ticks} ticks from power-up (seed {seed})" if netlist.dff_nets else ""
    return Verdict(True, checked, f"chip and netlist agree on all {tt.n_rows} source combinations{extra}")


def _other_netlist(pm: PinMap, netlist: Netlist) -> str:
    """The likeliest reason for a mismatch, when the notes give it away."""
    if pm.netlist is None or pm.netlist == netlist.name:
        return ""
    return f" (the file's notes say it was exported from '{pm.netlist}', not '{netlist.name}')"


def _chip_sources(chip: Chip, tt, src: np.ndarray, pm: PinMap):
    """Pin values and register contents for a block of table rows.

    /OE (registered GAL16V8) and registers the table does not name are left
    out: :meth:`Chip.evaluate` takes them as low and as power-up content.
    """
    inputs: dict[int, np.ndarray] = {}
    q: dict[int, np.ndarray] = {}
    for j, (name, kind) in enumerate(zip(tt.source_names, tt.source_kinds)):
        if name not in pm.pins:
            continue  # a source the chip does not see (no output depends on it)
        pin = pm.pins[name]
        if kind == "state":
            value = ~src[j] if name in pm.inverted else src[j]
            q[pin] = chip.q_for_pin(pin, value)
        else:
            inputs[pin] = src[j]
    return inputs, q


def _compare_rows(chip: Chip, tt, expect: np.ndarray, tick, pm: PinMap):
    for i, (name, kind) in enumerate(zip(tt.result_names, tt.result_kinds)):
        if kind == "output":
            pin = pm.pins[name]
            got, driven = tick.values.get(pin), tick.driven.get(pin)
            if got is None:
                return 0, f"output '{name}': pin {pin} is not an output cell"
            wrong = ~driven | (got != expect[i]) | ~tick.settled
            if wrong.any():
                lane = int(np.argmax(wrong))
                shown = "not driven" if not driven[lane] else str(int(got[lane]))
                return lane, f"output '{name}' (pin {pin}): netlist {int(expect[i][lane])}, chip {shown}"
        else:
            reg = name[:-1]
            pin = pm.pins[reg]
            if pin not in tick.next_q:
                return 0, f"register '{reg}': pin {pin} is not a registered cell"
            after = chip.register_pin(chip.cell(pin), tick.next_q[pin])
            if reg in pm.inverted:
                after = ~after
            wrong = after != expect[i]
            if wrong.any():
                lane = int(np.argmax(wrong))
                return lane, (f"register '{reg}' (pin {pin}) after the clock: netlist {int(expect[i][lane])}, "
                              f"chip {int(after[lane])}")
    return None


def _counterexample(tt, src: np.ndarray, what: str) -> str:
    kinds = {"input": "inputs", "rand": "random bits", "state": "register states"}
    parts = []
    for kind, label in kinds.items():
        vals = [f"{n}={int(v)}" for n, k, v in zip(tt.source_names, tt.source_kinds, src) if k == kind]
        if vals:
            parts.append(f"{label} " + " ".join(vals))
    return f"chip and netlist differ: {'; '.join(parts) or 'no sources'}: {what}"


def _sequences(chip: Chip, netlist: Netlist, pm: PinMap, seed: int, lanes: int, ticks: int) -> str | None:
    rng = np.random.default_rng(seed)
    ev = Evaluator(netlist, lanes)
    q = chip.powerup(lanes)
    in_names = [s.name for s in netlist.inputs]
    rand_names = [netlist.net_names[n] for n in netlist.rand_nets]
    for t in range(ticks):
        ins = rng.random((len(in_names), lanes)) < 0.5
        rnd = rng.random((len(rand_names), lanes)) < 0.5
        want = ev.step(ins, rnd).outputs
        inputs = {pm.pins[n]: ins[j] for j, n in enumerate(in_names) if n in pm.pins}
        inputs.update({pm.pins[n]: rnd[j] for j, n in enumerate(rand_names) if n in pm.pins})
        tick = chip.evaluate(inputs, q)
        for i, o in enumerate(netlist.outputs):
            pin = pm.pins[o.name]
            wrong = ~tick.driven[pin] | (tick.values[pin] != want[i])
            if wrong.any():
                lane = int(np.argmax(wrong))
                return (f"chip and netlist differ at tick {t} of random sequence {lane} (seed {seed}) "
                        f"from power-up: output '{o.name}' (pin {pin}): netlist {int(want[i][lane])}, "
                        f"chip {int(tick.values[pin][lane]) if tick.driven[pin][lane] else 'not driven'}")
        q = tick.next_q
    return None
