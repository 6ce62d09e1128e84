"""The fuse-level equations of a board of chips as BLIF, and berkeley-abc's proof against the netlist.

Why: a split set of subsumption has 45 sources, too many to enumerate, so
``verify-jedec`` proves it instead: every chip's AND array, OR, XOR fuse,
output enable and register is written as BLIF straight from the decoded
fuses (:class:`~.chipsim.Chip`'s view of them: nothing of the fitter), the
chips joined by the board's wires, and ``abc`` decides whether that model
equals the netlist's own BLIF (:func:`~logicbots.export.blif.write_blif`):
``cec`` for combinational designs, ``dsec`` (sequential equivalence from
the initial states) with registers.  Both models carry an extra output
``chip_enables``: the AND of the output enables of every pin that drives a
wire or a motor in the board model, constant 1 in the netlist's, so a pin
that would float in some reachable state is a mismatch too.

A board with a combinational loop through its pins (a wrong fuse can
make one: :mod:`.boardloop`) is not equivalent, and abc is not asked: it
refuses to read a looped network, and the loop is the finding.

Register contents power up 0, as in the simulator; a 16V8's registered pin
is /Q (its /OE pin tied low by the board), a 22V10's Q or /Q by S0, and
feedback is /Q on both.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from ..errors import LogicbotsError
from ..export.blif import CLOCK, blif_names, sanitise, write_blif
from ..ir import Netlist
from .boardsim import BoardChips
from .chipsim import Chip
from .devices import G22_AR_ROW, G22_SP_ROW, GAL16V8

ENABLES = "chip_enables"
#: The "command" of a proof refused before abc: the chips' pins make a combinational loop.
LOOP_CHECK = "combinational loop check (abc not run)"
#: Seconds abc may take for one proof before we call it undecided.
ABC_TIMEOUT = 900


def _names(ins: list[str], out: str, rows: list[str]) -> list[str]:
    return [f".names {' '.join([*ins, out])}", *rows]


def chip_lines(chip: Chip, prefix: str, external: dict[int, str]) -> tuple[list[str], dict[int, str]]:
    """BLIF of one chip's fuses; ``external[pin]`` is the wire an input pin reads (absent: tied low).

    Returns the lines and, for every cell pin, ``(pin → enable net)``; the
    pin's value is the net ``{prefix}p{pin}``.
    """
    dev = chip.device
    lines: list[str] = []
    zero = f"{prefix}zero"
    lines += _names([], zero, [])
    regs = set(chip.registered_pins)
    cell_pins = set(dev.cell_pins)
    col_pin = {}
    for pin, col in chip.cols.items():
        col_pin[col], col_pin[col + 1] = (pin, True), (pin, False)

    def column_value(pin: int) -> str:
        if pin in regs:
            return f"{prefix}qn{pin}"  # feedback is /Q on both GALs
        if pin in cell_pins:
            return f"{prefix}p{pin}"
        return external.get(pin, zero)

    def row(r: int) -> str | None:
        """The net of product row ``r`` (None: the row is FALSE)."""
        if not chip.row_enabled[r]:
            return None
        lits: dict[int, bool] = {}
        for c in range(dev.n_cols):
            if chip.connected[r, c]:
                pin, positive = col_pin[c]
                if lits.get(pin, positive) != positive:
                    return None  # x and /x: FALSE
                lits[pin] = positive
        out = f"{prefix}r{r}"
        pins = sorted(lits)
        lines.extend(_names([column_value(p) for p in pins], out, ["".join("1" if lits[p] else "0" for p in pins)
                                                                    + (" 1" if pins else "1")]))
        return out

    def any_of(nets: list[str], out: str) -> str:
        k = len(nets)
        lines.extend(_names(nets, out, ["-" * i + "1" + "-" * (k - i - 1) + " 1" for i in range(k)]))
        return out

    enables: dict[int, str] = {}
    for cell in chip.cells:
        p = cell.pin
        pin = f"{prefix}p{p}"
        ext = external.get(p, zero)
        if cell.kind == "input":
            lines += _names([ext], pin, ["1 1"])
            continue
        s = any_of([n for n in (row(r) for r in cell.rows) if n], f"{prefix}s{p}")
        if cell.enable_row is None:
            en = f"{prefix}en{p}"
            lines += _names([], en, ["1"])  # always driven (16V8 simple; registers: /OE tied low)
        else:
            en = row(cell.enable_row) or zero
        enables[p] = en
        out = f"{prefix}o{p}"
        if cell.kind == "reg":
            q, qn, d = f"{prefix}q{p}", f"{prefix}qn{p}", f"{prefix}d{p}"
            lines += _names([q], qn, ["0 1"])
            if dev is GAL16V8:
                lines += _names([s], d, ["0 1" if cell.xor else "1 1"])  # pin = /Q = sum when XOR = 1
                lines += _names([q], out, ["0 1"])
            else:
                sp, ar = row(G22_SP_ROW), row(G22_AR_ROW)
                sp_net, ar_net = sp or zero, ar or zero
                lines += _names([s, sp_net, ar_net], d, ["1-0 1", "-10 1"])
                lines += _names([q], out, ["1 1" if cell.xor else "0 1"])
            lines.append(f".latch {d} {q} re {CLOCK} 0")
        else:
            lines += _names([s], out, ["1 1" if cell.xor else "0 1"])
        lines += _names([en, out, ext], pin, ["11- 1", "0-1 1"])
    return lines, enables


def board_blif(board: BoardChips, netlist: Netlist) -> str:
    """The board of chips as one BLIF model with the netlist's inputs and outputs (plus ``chip_enables``)."""
    names = blif_names(netlist)
    spec = board.spec
    wire: dict[str, str] = {}
    for s in netlist.inputs:
        wire[s.name] = names.net[s.net]
    for n in netlist.rand_nets:
        wire[netlist.net_names[n]] = names.net[n]
    taken = set(names.net) | set(names.outputs) | {CLOCK, ENABLES}
    for k, net in enumerate(spec.nets):
        if net.name not in wire:
            base = f"w{k}_{sanitise(net.name)}"
            while base in taken:
                base += "_"
            taken.add(base)
            wire[net.name] = base
    lines = [".model board", ".inputs " + " ".join(names.inputs),
             ".outputs " + " ".join([*names.outputs, ENABLES])]
    used_enables: list[str] = []
    chip_enables: list[dict[int, str]] = []
    for k, chip in enumerate(board.chips):
        prefix = f"u{k + 1}_"
        external = {pin: wire[w] for pin, w in board.inputs[k]}
        body, enables = chip_lines(chip, prefix, external)
        chip_enables.append(enables)
        lines += body
        for pin, w in board.driven[k]:
            lines += _names([f"{prefix}p{pin}"], wire[w], ["1 1"])
            used_enables.append(enables.get(pin, f"{prefix}zero"))
    for (name, p, _), out in zip(spec.outputs, names.outputs):
        lines += _names([f"u{p.chip + 1}_p{p.pin}"], out, ["1 1"])
        used_enables.append(chip_enables[p.chip].get(p.pin, f"u{p.chip + 1}_zero"))
    ens = sorted(set(used_enables))
    lines += _names(ens, ENABLES, ["1" * len(ens) + " 1"] if ens else ["1"])
    lines.append(".end")
    return "\n".join(lines) + "\n"


def reference_blif(netlist: Netlist) -> str:
    """The netlist's BLIF with the constant-1 ``chip_enables`` output the board model has."""
    text = write_blif(netlist)
    lines = text.splitlines()
    out = []
    for line in lines:
        if line.startswith(".outputs"):
            line = f"{line} {ENABLES}" if line != ".outputs" else f".outputs {ENABLES}"
        if line == ".end":
            out += _names([], ENABLES, ["1"])
        out.append(line)
    return "\n".join(out) + "\n"


@dataclass(frozen=True)
class Proof:
    """abc's answer: equivalent, not, or undecided, with the command and its time.

    For a board with a combinational loop, ``equivalent`` is False, ``command``
    names the loop check (abc is not run) and ``output`` is the loop.
    """

    equivalent: bool | None
    command: str
    seconds: float
    output: str


def abc_binary() -> str | None:
    """The berkeley-abc executable, if installed."""
    return shutil.which("berkeley-abc") or shutil.which("abc")


def prove(board: BoardChips, netlist: Netlist) -> Proof:
    """Run abc ``cec`` (no registers) or ``dsec`` on the board model against the netlist's BLIF."""
    import time

    abc = abc_binary()
    if board.loop is not None:
        return Proof(False, LOOP_CHECK, 0.0, str(board.loop))
    if abc is None:
        raise LogicbotsError("berkeley-abc is not installed: the chip set cannot be proved (apt install berkeley-abc)")
    with tempfile.TemporaryDirectory(prefix="logicbots-proof-") as tmp:
        a, b = Path(tmp) / "board.blif", Path(tmp) / "netlist.blif"
        a.write_text(board_blif(board, netlist))
        b.write_text(reference_blif(netlist))
        sequential = bool(netlist.dff_nets)
        cmds = [f"dsec {a} {b}", f"dsec -r -m {a} {b}"] if sequential else [f"cec {a} {b}"]
        start = time.monotonic()
        out = ""
        for cmd in cmds:
            try:
                proc = subprocess.run([abc, "-c", cmd], capture_output=True, text=True, timeout=ABC_TIMEOUT)
            except subprocess.TimeoutExpired:
                return Proof(None, cmd, time.monotonic() - start, f"abc did not finish in {ABC_TIMEOUT} s")
            out = proc.stdout + proc.stderr
            if sequential and "Aig_ManRegNum(p) > 0" in out:
                continue  # dsec's retiming swept every register, then asserted: the same proof without retiming
            break
        seconds = time.monotonic() - start
        verdict = None
        if re.search(r"NOT EQUIVALENT|are NOT", out):
            verdict = False
        elif "Networks are equivalent" in out:
            verdict = True
        return Proof(verdict, cmd.replace(str(a), "board.blif").replace(str(b), "netlist.blif"), seconds, out)
