"""Does a JEDEC file do what a netlist does?  ``logicbots verify-jedec``.

The chip side is the fuse-level simulator (:mod:`.chipsim`) reading the
file; the netlist side is the truth table of the netlist's combinational
part and, for registered designs, the compiled evaluator stepping from
reset.  Nothing of the fitter's placement, the minimiser or the fuse-map
builder is used, so an error there shows up here; only the fitter's rules
for given pins are shared (:func:`~.fit.check_pins`), so a pin that cannot
be right is refused with export-pal's message instead of showing up as a
mismatch.  The pin of each signal comes from the file's ``N PIN`` notes
(written by ``export-pal``), from ``pins`` (``--pins``), or, for a file
with no notes (GALasm's own ``.jed``), from the netlist's ``pal`` line.

Checks, after the pins: (0) a combinational loop through the chip's own
pins (:attr:`~.chipsim.Chip.loop`, which a wrong fuse can make) is a
mismatch of its own, named pin by pin; (1) every combination of inputs, random bits and register states —
each output pin is driven and equals the netlist output, and each register
pin after the clock equals the netlist's next state; (2) registered designs:
seeded random input sequences from power-up, outputs compared every tick.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import FitError, JedecError, LogicbotsError, SourceLoc
from ..ir import Netlist
from ..sim.compiled import Evaluator
from ..sim.truthtable import TruthTable, truth_table
from .chipsim import Chip
from .collapse import Collapsed, collapse
from .devices import BY_FUSE_COUNT, DEVICES, Device
from .fit import check_pins, pin_number, stored_inverted
from .jedec import Jedec

#: Lanes per chip evaluation when enumerating (memory bound, not a limit).
CHUNK = 1 << 14
#: The roles an ``N PIN`` note of export-pal gives a signal (``CLOCK`` and ``/OE`` notes name no signal).
NOTE_ROLES = ("INPUT", "RANDOM", "OUTPUT", "REGISTER")
#: Where pins came from → how an error names the whole set.
ORIGINS = {"JEDEC note": "the JEDEC notes", "--pins": "--pins", "pal line": "the netlist's pal line"}


@dataclass(frozen=True)
class PinMap:
    """Where each netlist signal sits on the chip, as the file's notes (or ``--pins``, or the pal line) say."""

    pins: dict[str, int]  # signal → pin
    inverted: frozenset[str]  # registers whose pin holds the complement
    device: str | None
    #: The netlist the file was exported from (its ``N NETLIST`` note), named in a mismatch.
    netlist: str | None = None
    #: Where ``pins`` came from: a key of :data:`ORIGINS` (errors name it).
    how: str = "JEDEC note"
    #: Where each pin was written (its note's line, the pal line), for errors about it.
    where: dict[str, SourceLoc] = field(default_factory=dict)

    @property
    def origin(self) -> str:
        """The source of the pins as an error names it (``the JEDEC notes``, ``--pins``, ...)."""
        return ORIGINS[self.how]


@dataclass(frozen=True)
class Verdict:
    """The outcome: agreement, how much was checked, and the counterexample when not."""

    ok: bool
    checked: int  # combinations (plus sequence ticks × lanes)
    message: str


def pin_map_from_notes(jed: Jedec) -> PinMap:
    """The pins named by ``N PIN <n> <signal> <role> [INVERTED]`` and ``N DEVICE`` notes.

    Other notes (and files written by other tools, with none) are ignored:
    the pins then come from ``--pins`` or the netlist's pal line.
    """
    pins: dict[str, int] = {}
    inverted: set[str] = set()
    where: dict[str, SourceLoc] = {}
    device = netlist = None
    locs = jed.note_locs or (None,) * len(jed.notes)
    for note, loc in zip(jed.notes, locs):
        words = note.split()
        if len(words) >= 2 and words[0] == "DEVICE":
            device = words[1]
        if len(words) >= 2 and words[0] == "NETLIST":
            netlist = words[1]
        if len(words) >= 4 and words[0] == "PIN" and re.fullmatch(r"[0-9]+", words[1]) and words[3] in NOTE_ROLES:
            try:
                pins[words[2]] = pin_number(words[1], f"N PIN note for '{words[2]}'", loc)
            except FitError as err:
                raise JedecError(err.message, err.loc) from None
            if loc is not None:
                where[words[2]] = loc
            if "INVERTED" in words[4:]:
                inverted.add(words[2])
    return PinMap(pins, frozenset(inverted), device, netlist, "JEDEC note", where)


@dataclass(frozen=True)
class Programmed:
    """A fuse map read as a chip, every signal of a netlist on a checked pin."""

    chip: Chip
    pins: PinMap
    table: TruthTable  # the netlist's truth table (verify-jedec enumerates it)


def program(jed: Jedec, netlist: Netlist, pins: dict[str, int] | None = None, device: str | None = None) -> Programmed:
    """The chip ``jed`` programs, and where each signal of ``netlist`` sits on it.

    The pins are ``pins`` (``--pins``), else the file's ``N PIN`` notes, else
    the netlist's pal line; the device is ``device``, else the ``N DEVICE``
    note, else the one with the file's fuse count.  A file that cannot be
    read as that chip, or pins that cannot carry their signals, or a signal
    with no pin, raise :class:`JedecError` (``verify-jedec`` and ``simulate
    --chip`` both refuse them before any simulation).
    """
    where = SourceLoc(jed.source, 1)
    notes = pin_map_from_notes(jed)
    name = device or notes.device
    dev = DEVICES.get(name.upper()) if name else BY_FUSE_COUNT.get(jed.qf)
    if dev is None:
        raise JedecError(f"cannot tell the device of a {jed.qf}-fuse file; pass --device", where)
    if dev.n_fuses != jed.qf:
        raise JedecError(f"the file has QF{jed.qf}; a {dev.name} has {dev.n_fuses} fuses", jed.qf_loc or where)
    try:
        chip = Chip(dev, jed.fuses)
    except JedecError as err:  # fuses that configure no chip: say which file
        raise JedecError(err.message, where) from None
    tt = truth_table(netlist)
    design = collapse(netlist, tt)
    pm = _pin_map(notes, netlist, design, dev, pins, where)
    _check_pin_map(design, chip, pm, netlist, where)
    return Programmed(chip, pm, tt)


def verify(
    jed: Jedec,
    netlist: Netlist,
    pins: dict[str, int] | None = None,
    device: str | None = None,
    seed: int = 0,
    lanes: int = 64,
    ticks: int = 200,
) -> Verdict:
    """Simulate the chip ``jed`` programs and hold it against ``netlist`` (see the module docstring).

    ``pins`` (``--pins``) replaces the file's ``N PIN`` notes; a file with
    neither takes the netlist's pal line.  A mismatch is a :class:`Verdict`
    with ``ok=False``; a file that cannot be checked at all (unknown device,
    fuse count of another chip, pins that cannot carry their signals, a
    signal with no pin) raises :class:`JedecError` before any simulation.
    """
    if seed < 0:  # numpy takes no negative seed; refused as ``simulate --seed`` refuses it
        raise LogicbotsError(f"--seed must be >= 0, got {seed}")
    programmed = program(jed, netlist, pins, device)
    chip, tt, pm = programmed.chip, programmed.table, programmed.pins
    if chip.loop is not None:
        return Verdict(False, 0, f"the chip does not compute '{netlist.name}': {chip.loop}")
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


def _pin_map(
    notes: PinMap, netlist: Netlist, design: Collapsed, dev: Device, pins: dict[str, int] | None, where: SourceLoc
) -> PinMap:
    """The pins to check: ``--pins``, else the file's notes, else the netlist's pal line.

    Only the notes say which registers a pin holds inverted; for the other
    two the fitter's rule applies (a register whose ``init`` is not the
    chip's power-up value), which is what export-pal and GALasm files hold.
    """
    if not pins and notes.pins:
        return notes
    if pins:
        given, how, locs = dict(pins), "--pins", {}
    else:
        block = netlist.pins
        hint = "give every pin with --pins NAME=PIN,..."
        if block is None:
            raise JedecError(f"the file has no N PIN notes and '{netlist.name}' has no pal line; {hint}", where)
        if block.device.upper() != dev.name:
            raise JedecError(f"the file has no N PIN notes and the pal line of '{netlist.name}' is for the "
                             f"{block.device}, not the {dev.name}; {hint}", where)
        # As export-pal reads the pal line: inputs no output needs have no pin.
        given = {n: p for n, p in block.pins if n not in design.unused}
        how, locs = "pal line", ({n: block.loc for n in given} if block.loc else {})
    inverted = frozenset(r.name for r in design.registers if stored_inverted(dev, r))
    return PinMap(given, inverted, notes.device, notes.netlist, how, locs)


def _check_pin_map(design: Collapsed, chip: Chip, pm: PinMap, netlist: Netlist, where: SourceLoc) -> None:
    """Refuse pins that cannot be right before simulating, so a bad pin is not reported as a mismatch.

    First the checks export-pal makes of given pins (:func:`~.fit.check_pins`,
    in the mode the fuses select); then every signal the outputs need has a
    pin; then each pin against what the fuses make of its cell.
    """
    dev = chip.device
    hint = _other_netlist(pm, netlist)
    try:
        check_pins(design, dev, chip.mode, pm.pins, {n: pm.how for n in pm.pins}, pm.where)
    except FitError as err:
        raise JedecError(err.message + hint, err.loc) from None
    needed = ([("output", r.name) for r in design.outputs] + [("register", r.name) for r in design.registers]
              + [("input" if s.kind == "input" else "random bit", s.name) for s in design.sources if s.kind != "state"])
    for what, signal in needed:
        if signal not in pm.pins:
            raise JedecError(f"{what} '{signal}' has no pin in {pm.origin}; "
                             f"give every pin with --pins NAME=PIN,...{hint}", where)
    inputs = {s.name for s in design.sources if s.kind != "state"}
    registers = {r.name for r in design.registers}
    for signal, pin in pm.pins.items():
        if pin not in dev.cell_pins:
            continue  # a dedicated input pin: check_pins has seen to it
        cell = chip.cell(pin)
        made = {"reg": "a registered output", "comb": "a combinational output", "input": "an input"}[cell.kind]
        always_out = cell.kind == "reg" or (cell.kind == "comb" and cell.enable_row is None)
        if signal in inputs and always_out:
            problem = f"input '{signal}'"
        elif signal in registers and cell.kind != "reg":
            problem = f"register '{signal}'"
        elif signal not in inputs and signal not in registers and cell.kind == "input":
            problem = f"output '{signal}'"
        else:
            continue
        mode = f" ({chip.mode} mode)" if chip.mode else ""
        raise JedecError(f"pin {pin} for {problem} ({pm.how}): the fuses make pin {pin} {made}{mode}{hint}",
                         pm.where.get(signal, where))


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
            got, driven = tick.values[pin], tick.driven[pin]
            wrong = ~driven | (got != expect[i]) | ~tick.settled
            if wrong.any():
                lane = int(np.argmax(wrong))
                shown = "not driven" if not driven[lane] else str(int(got[lane]))
                return lane, f"output '{name}' (pin {pin}): netlist {int(expect[i][lane])}, chip {shown}"
        else:
            reg = name[:-1]
            pin = pm.pins[reg]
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


def random_ticks(netlist: Netlist, seed: int, lanes: int, ticks: int):
    """Seeded random sequences from power-up: ``(tick, {source name: bits}, netlist outputs)`` per tick.

    Every input and random bit is 1 with probability 1/2 on every lane;
    the netlist's outputs come from the compiled evaluator stepping from reset.
    One generator for every checker that holds hardware against the netlist over time.
    """
    rng = np.random.default_rng(seed)
    ev = Evaluator(netlist, lanes)
    in_names = [s.name for s in netlist.inputs]
    rand_names = [netlist.net_names[n] for n in netlist.rand_nets]
    for t in range(ticks):
        ins = rng.random((len(in_names), lanes)) < 0.5
        rnd = rng.random((len(rand_names), lanes)) < 0.5
        want = ev.step(ins, rnd).outputs
        sources = {n: ins[j] for j, n in enumerate(in_names)}
        sources.update({n: rnd[j] for j, n in enumerate(rand_names)})
        yield t, sources, want


def _sequences(chip: Chip, netlist: Netlist, pm: PinMap, seed: int, lanes: int, ticks: int) -> str | None:
    q = chip.powerup(lanes)
    for t, sources, want in random_ticks(netlist, seed, lanes, ticks):
        inputs = {pm.pins[n]: v for n, v in sources.items() if n in pm.pins}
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
