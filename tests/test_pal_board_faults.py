"""Two faults the abc-vs-simulation property on one-fuse mutants found (issue 12), each as a fixed example.

1. A chip of a split set that reads no pin and holds no register (a chip of
   constants) was simulated as one lane; its wires then sat beside the other
   chips' many lanes and ``Chip.evaluate`` raised ValueError building its
   column array.  The unmutated set failed too: the property only ever
   simulated mutants.
2. One added AND-array link can close a combinational loop through the
   chips' pins (one chip's output into another's input and back).  abc
   cannot read such a network, so the proof answered "undecided".  The loop
   is now found from the fuses (:mod:`logicbots.pal.boardloop`) and is a
   failure of its own, named pin by pin, on every path: the proof, the
   enumeration, the random sequences, ``verify-jedec`` and ``simulate --chip``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from test_pal_split import _mutants, too_big, write_set

from logicbots.errors import JedecError
from logicbots.ir import NetlistBuilder, Op, OutputSpec
from logicbots.lang import load_netlist
from logicbots.pal.board import load_board
from logicbots.pal.boardsim import BoardChips, read_chips
from logicbots.pal.boardverify import exhaustive, sequences, verify_board
from logicbots.pal.chipsim import Chip
from logicbots.pal.devices import GAL16V8, GAL22V10
from logicbots.pal.fuseblif import LOOP_CHECK, abc_binary, board_blif, prove
from logicbots.pal.inloop import load_chips
from logicbots.pal.jedec import load_jedec, write_jedec
from logicbots.pal.splitexport import export_split
from logicbots.pal.verify import verify

ROOT = Path(__file__).resolve().parents[1]
SUBSUMPTION = ROOT / "netlists" / "subsumption.net"
COMMITTED = ROOT / "pal" / "subsumption"
AGF = ROOT / "netlists" / "avoid_goal_find.net"
AGF_JED = ROOT / "pal" / "avoid_goal_find.jed"
#: The loop the fixed subsumption mutant closes: U5's 'unstick.left.0' made to read 'left.0', which U1
#: computes from 'unstick.left.0'.
SUBSUMPTION_LOOP = "U1 pin 15 -> U1 pin 20 -[left.0]-> U5 pin 8 -> U5 pin 21 -[unstick.left.0]-> U1 pin 15"


# --- 1. a chip that reads no pin ---------------------------------------------------------------


def constant_chip_netlist():
    """Nine output cells over two GAL16V8s; the constant 'on' lands alone on U2, which reads no pin."""
    b = NetlistBuilder("constchip", source="<test>")
    r = b.add(Op.RAND, (), 0.5, name="r")
    one = b.add(Op.CONST, (), 1, name="one")
    b.add(Op.DFF, (r,), 0, name="q0")
    b.add(Op.DFF, (b.add(Op.AND, (r, one)),), 0, name="q1")
    for k in range(6):
        b.outputs.append(OutputSpec(f"o{k}", b.add(Op.BUF, (r,))))
    b.outputs.append(OutputSpec("on", one))
    return b.build()


def test_a_chip_that_reads_no_pin_answers_for_every_lane(tmp_path):
    nl = constant_chip_netlist()
    board = read_chips(load_board(write_set(export_split(nl, "GAL16V8", limits=(8,)), tmp_path)))
    lone = [k for k, chip in enumerate(board.chips) if not board.inputs[k] and not chip.registered_pins]
    assert lone and any(net.driver and net.driver.chip in lone and net.loads for net in board.spec.nets), \
        "the example no longer has a chip of constants that another chip reads: it tests nothing"
    assert exhaustive(board, nl) is None  # raised ValueError (inhomogeneous lanes)
    assert sequences(board, nl, seed=1, lanes=9, ticks=20) is None
    tick = board.evaluate({"r": np.array([0, 1, 1, 0, 1], bool)}, board.powerup(5))
    assert all(v.shape == (5,) for v in (*tick.wires.values(), *tick.outputs.values(), tick.settled))
    assert tick.outputs["on"].all() and tick.settled.all()


@pytest.mark.parametrize("device", [GAL16V8, GAL22V10])
def test_chipsim_answers_for_the_lanes_asked_and_widens_one_lane(device):
    chip = Chip(device, np.ones(device.n_fuses, dtype=np.uint8))  # no link: every row TRUE (16V8: complex mode)
    tick = chip.evaluate({}, {}, lanes=7)
    assert all(v.shape == (7,) for v in (*tick.values.values(), *tick.driven.values(), tick.settled))
    assert all(v.shape == (7,) for v in tick.next_q.values())
    pin = device.cell_pins[0]
    wide = chip.evaluate({2: np.array([True]), 3: np.array([0, 1, 0], bool)}, {})
    assert wide.values[pin].shape == (3,)


# --- 2. a combinational loop through the pins ---------------------------------------------------


def _link(board: BoardChips, ref: str, drives: str, reads: str) -> BoardChips:
    """``board`` with one link added: chip ``ref``'s cell driving wire ``drives`` reads wire ``reads``."""
    spec = board.spec
    k = next(i for i, c in enumerate(spec.chips) if c.ref == ref)
    net = {n.name: n for n in spec.nets}
    out_pin = net[drives].driver.pin
    in_pin = next(p.pin for p in net[reads].loads if p.chip == k)
    chip = board.chips[k]
    row = next(r for r in chip.cell(out_pin).rows if chip.connected[r].any()
               and not (chip.connected[r, 0::2] & chip.connected[r, 1::2]).any())
    fuses = chip.fuses.copy()
    fuses[row * chip.device.n_cols + chip.cols[in_pin]] = 0  # 0: connected
    chips = list(board.chips)
    chips[k] = Chip(chip.device, fuses)
    return BoardChips(spec, tuple(chips))


@pytest.fixture(scope="module")
def looped():
    """The committed subsumption set with one link added in U5: a loop through U1 and U5."""
    board = read_chips(load_board(COMMITTED / "subsumption.board.json"))
    assert board.loop is None
    return _link(board, "U5", "unstick.left.0", "left.0")


def test_the_loop_is_found_and_named_pin_by_pin(looped):
    assert looped.loop is not None
    assert SUBSUMPTION_LOOP in str(looped.loop)
    assert "\n" not in str(looped.loop)


def test_a_looped_board_is_not_equivalent_and_abc_is_not_asked(looped):
    nl = load_netlist(SUBSUMPTION)
    proof = prove(looped, nl)  # was equivalent=None: abc cannot read a looped network
    assert proof.equivalent is False and proof.command == LOOP_CHECK and SUBSUMPTION_LOOP in proof.output
    for found in (exhaustive(looped, nl), sequences(looped, nl, seed=0, lanes=4, ticks=3)):
        assert found == f"the chips do not compute 'subsumption': {looped.loop}"


def test_a_looped_board_settles_no_lane(looped):
    q = looped.powerup(6)
    tick = looped.evaluate({}, q)
    assert tick.settled.shape == (6,) and not tick.settled.any()


@pytest.fixture()
def looped_files(looped, tmp_path):
    """The looped set as files: the committed set with U5's .jed rewritten."""
    for f in COMMITTED.iterdir():
        if f.suffix in (".json", ".jed"):
            shutil.copy(f, tmp_path / f.name)
    spec = load_board(tmp_path / "subsumption.board.json")
    k = next(i for i, c in enumerate(spec.chips) if c.ref == "U5")
    path = Path(spec.jedec_path(k))
    jed = load_jedec(path)
    path.write_bytes(write_jedec(GAL22V10, looped.chips[k].fuses, jed.header, list(jed.notes)))
    return tmp_path / "subsumption.board.json"


def test_verify_board_reports_the_loop(looped_files):
    verdict = verify_board(load_board(looped_files), load_netlist(SUBSUMPTION))
    assert not verdict.ok and SUBSUMPTION_LOOP in verdict.message


def test_cli_verify_jedec_says_so_in_one_line(looped_files):
    out = subprocess.run([sys.executable, "-m", "logicbots", "verify-jedec", str(looped_files), str(SUBSUMPTION)],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "Traceback" not in out.stderr and out.stderr.count("\n") == 1
    assert "MISMATCH: the chips do not compute 'subsumption': combinational loop" in out.stderr
    assert SUBSUMPTION_LOOP in out.stderr


def test_simulate_refuses_a_looped_set(looped_files):
    with pytest.raises(JedecError, match="cannot be simulated") as err:
        load_chips([looped_files], load_netlist(SUBSUMPTION))
    assert SUBSUMPTION_LOOP in err.value.message
    out = subprocess.run([sys.executable, "-m", "logicbots", "simulate", str(SUBSUMPTION), "--steps", "3",
                          "--chip", str(looped_files)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 1 and "Traceback" not in out.stderr and out.stderr.count("\n") == 1, out.stderr
    assert SUBSUMPTION_LOOP in out.stderr


def test_a_loop_inside_one_chip_is_found_by_verify_and_refused_by_simulate(tmp_path):
    """avoid_goal_find's chip with one output's first product row made to read that output's own pin."""
    jed = load_jedec(AGF_JED)
    chip = Chip(GAL16V8, jed.fuses)
    assert chip.loop is None
    pin = next(c.pin for c in chip.cells if c.kind == "comb" and c.pin in chip.cols)  # a pin the array reads back
    fuses = jed.fuses.copy()
    fuses[chip.cell(pin).rows[0] * GAL16V8.n_cols + chip.cols[pin]] = 0
    path = tmp_path / "looped.jed"
    path.write_bytes(write_jedec(GAL16V8, fuses, jed.header, list(jed.notes)))
    looped = load_jedec(path)
    assert f"no register on it: pin {pin} -> pin {pin} (" in str(Chip(GAL16V8, looped.fuses).loop)
    nl = load_netlist(AGF)
    verdict = verify(looped, nl)
    assert not verdict.ok and verdict.message.startswith("the chip does not compute 'avoid_goal_find': combinational")
    with pytest.raises(JedecError, match=f"pin {pin} -> pin {pin}"):
        load_chips([path], nl)


@pytest.mark.slow
@pytest.mark.skipif(abc_binary() is None, reason="berkeley-abc is not installed")
@settings(max_examples=6, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                 HealthCheck.function_scoped_fixture])
@given(nl=too_big())
def test_the_loop_finder_sees_exactly_the_loops_abc_refuses(tmp_path_factory, nl):
    """On random one-fuse mutants: our loop (from the fuses) iff abc's reader finds a loop in the board's BLIF."""
    folder = tmp_path_factory.mktemp("set")
    board = read_chips(load_board(write_set(export_split(nl, "GAL16V8", limits=(8,)), folder)))
    for mutant in _mutants(board, np.random.default_rng(len(nl.cells)), 12):
        blif = folder / "board.blif"
        blif.write_text(board_blif(mutant, nl))
        out = subprocess.run([abc_binary(), "-c", f"read_blif {blif}"], capture_output=True, text=True)
        assert ("combinational loop" in out.stdout + out.stderr) == (mutant.loop is not None), mutant.loop
