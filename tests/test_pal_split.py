"""export-pal --split: a netlist over several chips equals the netlist, and the proof catches a wrong fuse.

The chips are read back from their written ``.jed`` files through the board
file, so what is checked is what a builder burns and wires.  Random
netlists too large for one chip are checked exhaustively (every source
combination) and on random sequences from power-up by the fuse-level
simulator; berkeley-abc's proof (skipped when abc is absent) must agree with
exhaustive simulation on one-fuse mutants (a mutant that closes a
combinational loop through the pins is refused by both), and must catch a
mutant of the committed subsumption set.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from strategies import netlists

from logicbots.lang import load_netlist
from logicbots.pal.board import load_board
from logicbots.pal.boardsim import BoardChips, read_chips
from logicbots.pal.boardverify import exhaustive, sequences, verify_board
from logicbots.pal.chipsim import Chip
from logicbots.pal.devices import DEVICES
from logicbots.pal.export import ALL_FORMATS, export_netlist
from logicbots.pal.fuseblif import abc_binary, prove
from logicbots.pal.split import chip_netlist, lower_bound
from logicbots.pal.splitexport import export_split

ROOT = Path(__file__).resolve().parents[1]
SUBSUMPTION = ROOT / "netlists" / "subsumption.net"
COMMITTED = ROOT / "pal" / "subsumption"
needs_abc = pytest.mark.skipif(abc_binary() is None, reason="berkeley-abc is not installed")

SETTINGS = settings(max_examples=8, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                           HealthCheck.function_scoped_fixture])


def cells_needed(nl) -> int:
    dffs = set(nl.dff_nets)
    return len(dffs) + len({o.net for o in nl.outputs if o.net not in dffs})


def write_set(result, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in result.files.items():
        (folder / name).write_bytes(data)
    return folder / f"{result.board.netlist}.board.json"


def too_big():
    """Random netlists with more output cells than a GAL16V8 has (8)."""
    return netlists(max_inputs=5, max_cells=24, max_outputs=13, max_registers=4, max_rand=1).filter(
        lambda nl: cells_needed(nl) > 8)


@pytest.mark.slow
@SETTINGS
@given(nl=too_big(), device=st.sampled_from(["GAL16V8", "GAL22V10"]))
def test_random_split_equals_its_netlist(tmp_path_factory, nl, device):
    n_cells = len(DEVICES[device].cells)
    assume(cells_needed(nl) > n_cells)
    result = export_split(nl, device, limits=(8,))
    assert result.plan is not None  # more cells than one chip: it must be split
    board_file = write_set(result, tmp_path_factory.mktemp("set"))
    board = read_chips(load_board(board_file))
    assert exhaustive(board, nl) is None
    assert sequences(board, nl, seed=3, lanes=32, ticks=40) is None
    bound = lower_bound(nl, device, result.plan)
    assert len(result.chips) >= bound.chips >= -(-cells_needed(nl) // n_cells)


def _mutants(board: BoardChips, rng: np.random.Generator, n: int):
    """Boards with one fuse flipped in a product row that is not FALSE (a link removed or added)."""
    live = []
    for k, chip in enumerate(board.chips):
        for cell in chip.cells:
            if cell.kind == "input":
                continue
            for r in cell.rows:
                cols = np.flatnonzero(chip.connected[r])
                pins = {c // 2 for c in cols}
                if len(pins) == len(cols):  # no x * /x: a row that can be TRUE
                    live.append((k, r))
    for _ in range(n):
        k, r = live[rng.integers(len(live))]
        chip = board.chips[k]
        fuses = chip.fuses.copy()
        fuses[r * chip.device.n_cols + int(rng.integers(chip.device.n_cols))] ^= 1
        chips = list(board.chips)
        chips[k] = Chip(chip.device, fuses)
        yield BoardChips(board.spec, tuple(chips))


@pytest.mark.slow
@needs_abc
@settings(SETTINGS, max_examples=20)  # 60 mutants, about 40 s on the 2-core VM
@given(nl=too_big())
def test_abc_proof_agrees_with_exhaustive_simulation_on_mutants(tmp_path_factory, nl):
    """A mutant whose fuses close a combinational loop through the pins is a failure on both sides
    (tests/test_pal_board_faults.py holds the loop finder against abc's own reader)."""
    result = export_split(nl, "GAL16V8", limits=(8,))
    board = read_chips(load_board(write_set(result, tmp_path_factory.mktemp("set"))))
    assert board.loop is None and exhaustive(board, nl) is None
    assert prove(board, nl).equivalent is True
    for mutant in _mutants(board, np.random.default_rng(len(nl.cells)), 3):
        differs = exhaustive(mutant, nl) is not None
        if nl.dff_nets and differs:
            continue  # a one-step difference may lie in unreachable states: only the other way is a theorem
        assert prove(mutant, nl).equivalent is (not differs)


def test_a_netlist_that_fits_one_chip_is_not_split():
    nl = load_netlist(ROOT / "netlists" / "avoid_goal_find.net")
    result = export_split(nl)
    assert result.plan is None and result.board is None
    assert result.files == export_netlist(nl, "GAL16V8").files


def test_cli_split_says_it_did_not_split(tmp_path):
    out = subprocess.run([sys.executable, "-m", "logicbots", "export-pal", "netlists/avoid_goal_find.net",
                          "--split", "-o", str(tmp_path), "--json"], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["split"] is False and doc["chips"] == 1


@pytest.mark.slow
def test_committed_subsumption_set_is_up_to_date():
    result = export_split(load_netlist(SUBSUMPTION), formats=ALL_FORMATS)  # what the CLI writes, the build too
    stale = [n for n, data in result.files.items()
             if not (COMMITTED / n).exists() or (COMMITTED / n).read_bytes() != data]
    assert not stale, (f"pal/subsumption/ is out of date ({', '.join(stale)}): run `logicbots export-pal "
                       "netlists/subsumption.net --split -o pal/subsumption` and commit it")
    extra = sorted(p.name for p in COMMITTED.iterdir() if p.name not in result.files)
    assert not extra, f"pal/subsumption/ holds files export-pal --split no longer writes: {extra}"
    assert len(result.chips) >= result.bound.chips


def test_committed_subsumption_set_is_at_least_its_bound():
    spec = load_board(COMMITTED / "subsumption.board.json")
    nl = load_netlist(SUBSUMPTION)
    assert len(spec.chips) >= lower_bound(nl, spec.chips[0].device).chips
    assert {name for name, _, _ in spec.outputs} == {o.name for o in nl.outputs}


@needs_abc
def test_committed_subsumption_set_is_proved():
    verdict = verify_board(load_board(COMMITTED / "subsumption.board.json"), load_netlist(SUBSUMPTION),
                           lanes=16, ticks=50)
    assert verdict.ok, verdict.message
    assert "abc proves" in verdict.message


@needs_abc
def test_abc_catches_one_fuse_of_one_chip_of_subsumption():
    spec = load_board(COMMITTED / "subsumption.board.json")
    nl = load_netlist(SUBSUMPTION)
    board = read_chips(spec)
    name, p, _ = spec.outputs[0]  # a motor bit: remove one link from its cell's first product
    chip = board.chips[p.chip]
    cell = chip.cell(p.pin)
    row = next(r for r in cell.rows if chip.connected[r].any()
               and len({c // 2 for c in np.flatnonzero(chip.connected[r])}) == chip.connected[r].sum())
    fuses = chip.fuses.copy()
    fuses[row * chip.device.n_cols + int(np.flatnonzero(chip.connected[row])[0])] = 1
    chips = list(board.chips)
    chips[p.chip] = Chip(chip.device, fuses)
    assert prove(BoardChips(spec, tuple(chips)), nl).equivalent is False


def test_verify_jedec_takes_the_board_file():
    out = subprocess.run([sys.executable, "-m", "logicbots", "verify-jedec",
                          str(COMMITTED / "subsumption.board.json"), str(SUBSUMPTION), "--json"],
                         capture_output=True, text=True, cwd=ROOT)
    if abc_binary() is None:
        assert out.returncode == 1 and "berkeley-abc" in out.stderr
        return
    assert out.returncode == 0, out.stdout + out.stderr
    assert json.loads(out.stdout)["ok"] is True


def test_verify_jedec_refuses_a_broken_board_file(tmp_path):
    bad = tmp_path / "x.board.json"
    bad.write_text('{"format": "logicbots-board 1", "chips": [\n')
    out = subprocess.run([sys.executable, "-m", "logicbots", "verify-jedec", str(bad), str(SUBSUMPTION)],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 1
    assert "Traceback" not in out.stderr and "x.board.json:2" in out.stderr


def test_board_of_another_netlist_is_refused():
    out = subprocess.run([sys.executable, "-m", "logicbots", "verify-jedec",
                          str(COMMITTED / "subsumption.board.json"), "netlists/avoid_goal_find.net"],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 1 and "is for 'subsumption'" in out.stderr


@pytest.mark.slow
def test_subsumption_set_drives_the_simulation_with_the_netlists_trace(tmp_path):
    """``simulate --chip`` with the committed board file: the same per-tick trace as the netlist alone."""
    traces = []
    for extra, name in (([], "netlist.jsonl"), (["--chip", str(COMMITTED / "subsumption.board.json")], "chips.jsonl")):
        out = subprocess.run([sys.executable, "-m", "logicbots", "simulate", str(SUBSUMPTION), "--steps", "400",
                              "--seed", "5", "--trace", str(tmp_path / name), *extra],
                             capture_output=True, text=True, cwd=ROOT)
        assert out.returncode == 0, out.stderr
        traces.append((tmp_path / name).read_bytes())
    assert traces[0] == traces[1] and len(traces[0]) > 1000


def test_each_chip_of_a_split_set_is_what_jedutil_reads(tmp_path):
    """MAME's jedutil decodes every chip's .jed to equations equal to that chip's own netlist."""
    from test_pal_jedutil import JEDUTIL, prove_equal

    if JEDUTIL is None:
        pytest.skip("jedutil is not installed")
    from logicbots.ir import NetlistBuilder, Op, OutputSpec, SensorSpec

    b = NetlistBuilder("wide", source="<test>")
    b.sensors.append(SensorSpec("s", "light"))
    x = [b.add_input(f"x{i}", "s", ">", 0.1 * i) for i in range(4)]
    for k in range(11):  # 11 outputs: more cells than a GAL16V8 or a GAL22V10 has
        b.outputs.append(OutputSpec(f"o{k}", b.add(Op.XOR if k % 2 else Op.AND, (x[k % 4], x[(k + 1) % 4]))))
    nl = b.build()
    result = export_split(nl, "GAL16V8", limits=(8,))
    assert len(result.chips) == 2 == lower_bound(nl, "GAL16V8").chips
    for k, exp in enumerate(result.chips):
        prove_equal(chip_netlist(result.plan, k), exp, "GAL16V8", tmp_path)


def test_a_netlist_past_the_gate_cap_is_refused_with_the_numbers(tmp_path):
    from logicbots.errors import FitError
    from logicbots.ir import NetlistBuilder, Op, OutputSpec, SensorSpec
    from logicbots.pal.split import MAX_GATES

    b = NetlistBuilder("huge", source="<test>")
    b.sensors.append(SensorSpec("s", "light"))
    x = [b.add_input(f"x{i}", "s", ">", 0.5) for i in range(3)]
    net = x[0]
    for k in range(MAX_GATES + 1):
        net = b.add(Op.XOR, (net, x[1 + k % 2]))
    for k in range(12):
        b.outputs.append(OutputSpec(f"o{k}", b.add(Op.AND, (net, x[k % 3]))))
    with pytest.raises(FitError, match=rf"at most {MAX_GATES} two-input gates.*'huge' has {MAX_GATES + 13}"):
        export_split(b.build(), "GAL16V8")
