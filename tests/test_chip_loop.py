"""The chip in the loop (``simulate --chip``): fuse maps drive the robots, and the trace says so.

Held against each other: the run whose logic is the compiled netlist
evaluator and the run whose logic is the fuse-level chip simulator reading
the JEDEC bytes (logicbots.pal.inloop.ChipLogic), same scenario and seed.
Equal fuse maps must give byte-identical traces; a fuse that changes what
the chip does must change the run and be named by --step.
"""

from __future__ import annotations

import io
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from strategies import netlists

from logicbots.cli import main
from logicbots.experiment import run_trial
from logicbots.errors import FitError, LogicbotsError
from logicbots.ir import ActuatorSpec, Netlist, SensorSpec
from logicbots.lang import load_netlist
from logicbots.pal.devices import GAL16V8
from logicbots.pal.export import export_netlist
from logicbots.pal.inloop import ChipLogic, ChipSet, OneChip
from logicbots.pal.jedec import load_jedec, read_jedec, write_jedec
from logicbots.pal.verify import program
from logicbots.run import Simulation
from logicbots.simulate import TraceWriter, prepare
from logicbots.world import parse_scenario

ROOT = Path(__file__).resolve().parents[1]
AGF = ROOT / "netlists" / "avoid_goal_find.net"
AGF_JED = ROOT / "pal" / "avoid_goal_find.jed"
#: The XOR (polarity) fuse of pin 19 on a GAL16V8: flipping it inverts left.0 on every tick.
XOR_PIN19 = 2048


def trace(sim: Simulation, ticks: int) -> str:
    out = io.StringIO()
    sim.run(ticks, on_tick=TraceWriter(sim, out), stop_when_finished=False)
    return out.getvalue()


def write_map(path: Path, fuses: np.ndarray, notes: list[str]) -> Path:
    path.write_bytes(write_jedec(GAL16V8, fuses, "test map", notes))
    return path


def agf_notes() -> list[str]:
    return list(load_jedec(AGF_JED).notes)


def chip_logic(sim: Simulation) -> ChipLogic:
    logic = sim.controllers[0].logic
    assert isinstance(logic, ChipLogic)
    return logic


# ------------------------------------------------------------ the shipped designs


def test_avoid_goal_find_chip_trace_is_byte_identical_to_the_netlist_run(tmp_path):
    plain, chip = tmp_path / "netlist.jsonl", tmp_path / "chip.jsonl"
    common = [str(AGF), "--seed", "7", "--steps", "400", "--json"]
    assert main(["simulate", *common, "--trace", str(plain)]) == 0
    assert main(["simulate", *common, "--trace", str(chip), "--chip", str(AGF_JED)]) == 0
    text = plain.read_bytes()
    assert text.count(b"\n") == 400 and b'"left":"fast forward"' in text  # a real run, the motors moving
    assert chip.read_bytes() == text


def test_avoid_goal_find_chip_run_reports_no_disagreement(capsys):
    assert main(["simulate", str(AGF), "--seed", "2", "--steps", "120", "--chip", str(AGF_JED), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["chip"] == {"files": [str(AGF_JED)], "robot_ticks": 600, "disagreeing_robot_ticks": 0,
                               "first_disagreement": None}


def test_the_chip_drives_the_motors_not_the_netlist():
    """The outputs the tick loop decodes are the chip simulator's, from the fuse map's pins."""
    sim, _ = prepare(AGF, steps=30, seed=5, chips=[AGF_JED])
    logic = chip_logic(sim)
    seen = []
    sim.run(on_tick=lambda record: seen.append((record.left.copy(), logic.chip_outputs.copy())))
    where = [logic.chips.part.where(o.name) for o in logic.chips.netlist.outputs]
    assert where == ["pin 18", "pin 19", "pin 16", "pin 17"]  # left.1, left.0, right.1, right.0 as the pal line says
    for left, outputs in seen:
        np.testing.assert_array_equal(left, 2 * outputs[0] + outputs[1])


def test_a_map_without_notes_takes_the_pins_from_the_pal_line(tmp_path):
    bare = write_map(tmp_path / "bare.jed", load_jedec(AGF_JED).fuses, [])
    netlist_run, _ = prepare(AGF, steps=150, seed=11)
    chip_run, _ = prepare(AGF, steps=150, seed=11, chips=[bare])
    assert chip_logic(chip_run).chips.part.pins.how == "pal line"
    assert trace(chip_run, 150) == trace(netlist_run, 150)


def test_a_registered_shipped_design_on_a_gal22v10_gives_the_netlist_trace(tmp_path):
    """progress_monitor.net: five registers (a counter) and random bits, on a GAL22V10."""
    nl_path = ROOT / "netlists" / "progress_monitor.net"
    exp = export_netlist(load_netlist(nl_path), device="GAL22V10", formats=("jedec",))
    jed = tmp_path / "pm.jed"
    jed.write_bytes(exp.files["progress_monitor.jed"])
    netlist_run, _ = prepare(nl_path, steps=300, seed=4)
    chip_run, _ = prepare(nl_path, steps=300, seed=4, chips=[jed])
    assert trace(chip_run, 300) == trace(netlist_run, 300)
    assert chip_logic(chip_run).disagreeing == 0


# ------------------------------------------------------------ random netlists that fit


def with_motors(netlist: Netlist, directions: list[float]) -> Netlist:
    """The netlist with out0..out3 as the two motors and its inputs reading light sensors the world varies."""
    sensors = tuple(
        SensorSpec(s.name, "light", direction=d, fov=90.0, range=6.0) for s, d in zip(netlist.sensors, directions)
    )
    inputs = tuple(replace(i, threshold=0.2) for i in netlist.inputs)
    motors = (ActuatorSpec("left", "motor", "left", ("out0", "out1")),
              ActuatorSpec("right", "motor", "right", ("out2", "out3")))
    return replace(netlist, sensors=sensors, inputs=inputs, actuators=motors)


def chips_of(netlist: Netlist, jed_bytes: bytes) -> ChipSet:
    p = program(read_jedec(jed_bytes), netlist)
    return ChipSet(netlist, OneChip("<hypothesis>", p.chip, p.pins, netlist))


def runs(netlist: Netlist, chips: ChipSet, seed: int, ticks: int = 40) -> tuple[str, str, ChipLogic]:
    scenario = parse_scenario("robots:\n  - count: 3\n")
    a = Simulation(scenario, [netlist], np.random.default_rng(seed))
    b = Simulation(scenario, [netlist], np.random.default_rng(seed), evaluator=chips.logic)
    return trace(a, ticks), trace(b, ticks), chip_logic(b)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(
    netlists(max_inputs=4, max_cells=12, max_outputs=4, max_registers=3, max_rand=1, min_inputs=1),
    st.lists(st.floats(-180, 180), min_size=4, max_size=4),
    st.integers(0, 2**32 - 1),
)
def test_random_registered_netlists_on_a_gal16v8_give_the_netlist_trace(raw, directions, seed):
    assume(len(raw.outputs) == 4 and raw.dff_nets)
    netlist = with_motors(raw, directions)
    try:
        exp = export_netlist(netlist, device="GAL16V8", formats=("jedec",))
    except FitError:
        assume(False)
    assert exp.fit.mode == "registered"
    plain, chip, logic = runs(netlist, chips_of(netlist, exp.files[f"{netlist.name}.jed"]), seed)
    assert logic.disagreeing == 0 and logic.ticks_compared == 3 * 40
    assert chip == plain


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(
    netlists(max_inputs=6, max_cells=14, max_outputs=4, registers=False, max_rand=2, min_inputs=1),
    st.lists(st.floats(-180, 180), min_size=6, max_size=6),
    st.integers(0, 2**32 - 1),
)
def test_random_combinational_netlists_on_a_gal16v8_give_the_netlist_trace(raw, directions, seed):
    assume(len(raw.outputs) == 4)
    netlist = with_motors(raw, directions)
    try:
        exp = export_netlist(netlist, device="GAL16V8", formats=("jedec",))
    except FitError:
        assume(False)
    plain, chip, logic = runs(netlist, chips_of(netlist, exp.files[f"{netlist.name}.jed"]), seed)
    assert logic.disagreeing == 0
    assert chip == plain


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.integers(0, 31), st.integers(0, 2**32 - 1))
def test_a_flipped_logic_fuse_changes_the_run_exactly_when_the_chip_disagrees(pick, col, seed):
    """avoid_goal_find is combinational and all its outputs are motor bits: a different trace iff a disagreement.

    The fuse is one of a product row in use (an unused row has every link
    connected, x & /x: one opened link leaves it FALSE).
    """
    fuses = load_jedec(AGF_JED).fuses.copy()
    used = [r for r in range(64) if fuses[r * 32 : (r + 1) * 32].any()]
    fuses[used[pick % len(used)] * 32 + col] ^= 1
    netlist = load_netlist(AGF)
    chips = chips_of(netlist, write_jedec(GAL16V8, fuses, "flipped", agf_notes()))
    if chips.part.chip.loop is not None:  # e.g. a row of pin 19 made to read pin 19: no one value to run
        event("a combinational loop: simulate --chip refuses the map (tests/test_pal_board_faults.py)")
        return
    plain, chip, logic = runs(netlist, chips, seed, ticks=60)
    event("the chip disagreed" if logic.disagreeing else "the chip agreed")
    assert (chip != plain) == (logic.disagreeing > 0)


# ------------------------------------------------------------ a wrong fuse, seen


def test_a_flipped_polarity_fuse_gives_a_different_run(tmp_path):
    fuses = load_jedec(AGF_JED).fuses.copy()
    fuses[XOR_PIN19] ^= 1
    flipped = write_map(tmp_path / "flipped.jed", fuses, agf_notes())
    netlist_run, _ = prepare(AGF, steps=100, seed=3)
    chip_run, _ = prepare(AGF, steps=100, seed=3, chips=[flipped])
    assert trace(chip_run, 100) != trace(netlist_run, 100)
    logic = chip_logic(chip_run)
    assert logic.disagreeing == logic.ticks_compared == 500  # left.0 inverted on every robot, every tick
    tick, first = logic.first
    assert (tick, first.output, first.where, first.chip, first.netlist) == (0, "left.0", "pin 19", 1, 0)


def test_step_names_the_disagreeing_output_chip_beside_netlist(tmp_path, monkeypatch, capsys):
    fuses = load_jedec(AGF_JED).fuses.copy()
    fuses[XOR_PIN19] ^= 1
    flipped = write_map(tmp_path / "flipped.jed", fuses, agf_notes())
    monkeypatch.setattr("sys.stdin", io.StringIO("\nq\n"))
    assert main(["simulate", str(AGF), "--seed", "3", "--steps", "50", "--robots", "2", "--step",
                 "--chip", str(flipped)]) == 0
    captured = capsys.readouterr()
    named = [line.strip() for line in captured.err.splitlines() if "chip != netlist" in line]
    assert len(named) == 4  # 2 robots, 2 ticks, one output each
    assert set(named) <= {"chip != netlist: left.0 (pin 19): chip 1, netlist 0",
                          "chip != netlist: left.0 (pin 19): chip 0, netlist 1"}
    assert "outputs differ from the netlist's on 4 of 4 robot-ticks" in captured.out
    assert "(first at tick 0: left.0 (pin 19): chip " in captured.out


def test_step_with_the_right_chip_names_nothing(monkeypatch, capsys):
    monkeypatch.setattr("sys.stdin", io.StringIO("\n\nq\n"))
    assert main(["simulate", str(AGF), "--seed", "3", "--steps", "50", "--step", "--chip", str(AGF_JED)]) == 0
    captured = capsys.readouterr()
    assert captured.err.count("tick ") == 3 and "chip != netlist" not in captured.err
    assert "outputs equal the netlist's on all 15 robot-ticks" in captured.out


# ------------------------------------------------------------ refused before the run


def refused(argv: list[str], capsys, trace_file: Path) -> str:
    assert main(["simulate", *argv, "--steps", "20", "--seed", "1", "--trace", str(trace_file)]) == 1
    captured = capsys.readouterr()
    assert not trace_file.exists() and captured.out == "" and "Traceback" not in captured.err
    return captured.err.splitlines()[0]


def test_a_map_of_another_netlist_is_refused(tmp_path, capsys):
    twin = tmp_path / "twin.net"
    twin.write_text(AGF.read_text().replace("robot avoid_goal_find", "robot twin"))
    jed = tmp_path / "twin.jed"
    jed.write_bytes(export_netlist(load_netlist(twin), formats=("jedec",)).files["twin.jed"])
    line = refused([str(AGF), "--chip", str(jed)], capsys, tmp_path / "t.jsonl")
    assert line.startswith(f"{jed}:") and "error: the fuse map was exported from 'twin'" in line
    assert "not from 'avoid_goal_find'" in line


def test_a_map_of_another_design_names_a_foreign_signal_and_says_whose_it_is(tmp_path, capsys):
    seek = ROOT / "netlists" / "seek_light.net"
    jed = tmp_path / "seek.jed"
    jed.write_bytes(export_netlist(load_netlist(seek), formats=("jedec",)).files["seek_light.jed"])
    line = refused([str(AGF), "--chip", str(jed)], capsys, tmp_path / "t.jsonl")
    assert "error: JEDEC note names 'light_l'" in line and "exported from 'seek_light'" in line


def test_a_missing_pin_is_refused(tmp_path, capsys):
    notes = [n for n in agf_notes() if not n.startswith("PIN 4 ")]  # lit_l's pin
    jed = write_map(tmp_path / "no_lit_l.jed", load_jedec(AGF_JED).fuses, notes)
    line = refused([str(AGF), "--chip", str(jed)], capsys, tmp_path / "t.jsonl")
    assert "error: input 'lit_l' has no pin in the JEDEC notes" in line


def test_a_chip_that_does_not_carry_an_output_is_refused(tmp_path, capsys):
    notes = [n for n in agf_notes() if "right.1" not in n]
    jed = write_map(tmp_path / "no_right1.jed", load_jedec(AGF_JED).fuses, notes)
    line = refused([str(AGF), "--chip", str(jed)], capsys, tmp_path / "t.jsonl")
    assert "error: output 'right.1' has no pin in the JEDEC notes" in line


def test_several_chips_no_board_joins_and_a_mixed_population_are_refused(tmp_path, capsys):
    line = refused([str(AGF), "--chip", str(AGF_JED), "--chip", str(AGF_JED)], capsys, tmp_path / "t.jsonl")
    assert "error: 2 --chip files: a design over several chips runs from the board file that joins them" in line
    assert "export-pal --split writes the set with its board" in line
    mixed = tmp_path / "mixed.yaml"
    mixed.write_text(f"robots:\n  - count: 2\n    netlist: {AGF}\n"
                     f"  - count: 2\n    netlist: {ROOT / 'netlists' / 'seek_light.net'}\n")
    line = refused(["--scenario", str(mixed), "--chip", str(AGF_JED)], capsys, tmp_path / "t.jsonl")
    assert "--chip needs every robot group to run one netlist" in line and "seek_light" in line


def test_a_file_that_is_no_jedec_is_refused(tmp_path, capsys):
    junk = tmp_path / "junk.jed"
    junk.write_text("not a fuse map\n")
    line = refused([str(AGF), "--chip", str(junk)], capsys, tmp_path / "t.jsonl")
    assert "error: no STX" in line
    line = refused([str(AGF), "--chip", str(tmp_path / "absent.jed")], capsys, tmp_path / "t.jsonl")
    assert "absent.jed" in line and "error:" in line


def test_the_chips_are_for_their_own_netlist_only():
    netlist = load_netlist(AGF)
    chips = chips_of(netlist, AGF_JED.read_bytes())
    with pytest.raises(ValueError, match="resolved for 'avoid_goal_find'"):
        chips.logic(load_netlist(AGF), 2, ())
    with pytest.raises(LogicbotsError):
        prepare(AGF, chips=[AGF_JED, AGF_JED])


# ------------------------------------------------------------ experiment box-push --chip


def test_a_chip_trial_equals_the_netlist_trial_and_names_its_chip():
    plain = run_trial(str(AGF), None, 5, 123, 150)
    chip = run_trial(str(AGF), None, 5, 123, 150, chips=[str(AGF_JED)])
    assert chip.pop("chips") == ["avoid_goal_find.jed"] and chip.pop("chip_disagreements") == 0
    assert chip == plain


def test_box_push_with_a_chip_runs_the_netlist_and_its_chip_on_the_same_seeds(tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["experiment", "box-push", "--netlists", str(AGF), "--robots", "2", "--seeds", "2", "--steps", "30",
                 "--workers", "1", "--chip", str(AGF_JED), "-o", str(out), "--json"]) == 0
    report = json.loads((out / "box_push.json").read_text())
    plain = [t for t in report["trials"] if "chips" not in t]
    chip = [t for t in report["trials"] if "chips" in t]
    assert [t["label"] for t in chip] == ["avoid_goal_find.net on avoid_goal_find.jed"] * 2
    assert [t["seed"] for t in chip] == [t["seed"] for t in plain] and len({t["seed"] for t in plain}) == 2
    assert all(t["chip_disagreements"] == 0 for t in chip)
    strip = ("label", "chips", "chip_disagreements")
    assert [{k: v for k, v in t.items() if k not in strip} for t in chip] == [
        {k: v for k, v in t.items() if k != "label"} for t in plain]
    assert "| avoid_goal_find.net on avoid_goal_find.jed: finished |" in (out / "box_push.md").read_text()


def test_box_push_chip_refusals_come_before_the_sweep(tmp_path, capsys):
    out = tmp_path / "report"
    args = ["experiment", "box-push", "--robots", "2", "--seeds", "1", "--steps", "10", "--workers", "1", "-o", str(out)]
    assert main([*args, "--chip", str(AGF_JED)]) == 1  # the default two netlists
    assert "--chip runs one netlist beside its chips" in capsys.readouterr().err
    notes = [n for n in agf_notes() if "right.1" not in n]
    bad = write_map(tmp_path / "bad.jed", load_jedec(AGF_JED).fuses, notes)
    assert main([*args, "--netlists", str(AGF), "--chip", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "output 'right.1' has no pin in the JEDEC notes" in err and "Traceback" not in err
    assert not out.exists()


# ------------------------------------------------------------ logicbots bench: the chip section


def test_bench_chip_section_puts_the_chip_beside_the_compiled_evaluator(monkeypatch):
    from logicbots.bench import chip as chip_bench

    monkeypatch.setattr(chip_bench, "ROBOTS", (5, 70))  # one word, and past PACKED_FROM
    monkeypatch.setattr(chip_bench, "QUICK_MIN_TIME", 0.01)
    section = chip_bench.chip_section(quick=True)
    assert [r["robots"] for r in section["rows"]] == [5, 70]
    assert {r["design"] for r in section["rows"]} == {"avoid_goal_find, 1 GAL16V8"}
    assert section["not_run"] == [{"what": "subsumption rows (a split set)",
                                   "reason": "splitting subsumption.net takes ~30 s: run without --quick"}]
    for r in section["rows"]:
        assert r["compiled robot-steps/s"] > 0 and r["chip robot-steps/s"] > 0
        assert r["compiled ticks/s"] > 0 and r["chip ticks/s"] > 0
        assert r["logic slowdown"] == round(r["compiled robot-steps/s"] / r["chip robot-steps/s"], 1)
    assert "GAL16V8 JEDEC (simple mode)" in section["notes"][0]


@pytest.mark.slow  # splits subsumption.net (~30 s)
def test_bench_chip_section_measures_the_split_set(monkeypatch):
    from logicbots.bench import chip as chip_bench

    monkeypatch.setattr(chip_bench, "ROBOTS", (5,))
    monkeypatch.setattr(chip_bench, "SPLIT_ROBOTS", (5,))
    monkeypatch.setattr(chip_bench, "FULL_MIN_TIME", 0.01)
    section = chip_bench.chip_section(quick=False)
    assert section["not_run"] == []
    assert [r["design"] for r in section["rows"]] == ["avoid_goal_find, 1 GAL16V8", "subsumption, 5 chips"]
    assert all(r["chip ticks/s"] > 0 for r in section["rows"])
    assert "subsumption.net: export-pal --split's set, 5 chips: U1 GAL22V10" in section["notes"][1]


def test_bench_chip_section_without_the_headline_says_why(monkeypatch):
    from logicbots.bench import chip as chip_bench
    from logicbots.errors import NetlistError, SourceLoc

    def missing(name):
        raise NetlistError("no such file", SourceLoc(f"{name}.net", 1, 1))

    monkeypatch.setattr(chip_bench, "shipped_netlist", missing)
    section = chip_bench.chip_section(quick=True)
    assert section["rows"] == []
    entry = section["not_run"][0]
    assert "needs netlists/avoid_goal_find.net and its fuse map" in entry["what"]
    assert entry["reason"] == "avoid_goal_find.net:1:1: error: no such file"


# ------------------------------------------------------------ a split set (export-pal --split) in the loop

PM = ROOT / "netlists" / "progress_monitor.net"


@pytest.fixture(scope="module")
def pm_set(tmp_path_factory) -> Path:
    """progress_monitor (5 registers, random bits) split over two GAL16V8, as export-pal --split writes it."""
    from logicbots.pal.splitexport import export_split

    folder = tmp_path_factory.mktemp("pm_set")
    result = export_split(load_netlist(PM), device="GAL16V8", formats=("jedec",))
    assert len(result.chips) == 2
    for name, data in result.files.items():
        (folder / name).write_bytes(data)
    return folder


def test_a_split_set_gives_the_netlist_trace_from_its_board_file_or_its_jed_files(pm_set):
    netlist_run, _ = prepare(PM, steps=250, seed=8)
    plain = trace(netlist_run, 250)
    for chips in ([pm_set / "progress_monitor.board.json"],
                  [pm_set / "progress_monitor_2.jed", pm_set / "progress_monitor_1.jed"]):
        chip_run, _ = prepare(PM, steps=250, seed=8, chips=chips)
        assert trace(chip_run, 250) == plain
        logic = chip_logic(chip_run)
        assert logic.disagreeing == 0 and logic.ticks_compared == 5 * 250
        assert logic.chips.part.label.startswith("progress_monitor.board.json (2 chips: U1 GAL16V8, U2 GAL16V8)")


def test_a_wrong_fuse_in_one_chip_of_a_set_is_named_by_chip_and_pin(pm_set, tmp_path):
    import shutil

    from logicbots.pal.board import load_board

    for f in pm_set.iterdir():
        shutil.copy(f, tmp_path / f.name)
    spec = load_board(tmp_path / "progress_monitor.board.json")
    name, out, _ = spec.outputs[0]
    jed_path = tmp_path / spec.chips[out.chip].jedec
    jed = load_jedec(jed_path)
    fuses = jed.fuses.copy()
    fuses[2048 + 19 - out.pin] ^= 1  # the XOR (polarity) fuse of the output's GAL16V8 cell
    jed_path.write_bytes(write_jedec(GAL16V8, fuses, jed.header, list(jed.notes)))
    run, _ = prepare(PM, steps=20, seed=8, chips=[tmp_path / "progress_monitor.board.json"])
    run.run()
    logic = chip_logic(run)
    assert logic.disagreeing == logic.ticks_compared == 100
    assert logic.first[1].output == name and logic.first[1].where == f"{spec.chips[out.chip].ref} pin {out.pin}"


def test_split_sets_refused_before_the_run(pm_set, tmp_path, capsys):
    board = pm_set / "progress_monitor.board.json"
    line = refused([str(AGF), "--chip", str(board)], capsys, tmp_path / "t.jsonl")
    assert "error: the board is for 'progress_monitor', not 'avoid_goal_find'" in line
    line = refused([str(PM), "--chip", str(board), "--chip", str(pm_set / "progress_monitor_1.jed")], capsys,
                   tmp_path / "t.jsonl")
    assert "is a board file, which names every chip of its set: give it alone" in line
    line = refused([str(PM), "--chip", str(pm_set / "progress_monitor_1.jed"), "--chip", str(AGF_JED)], capsys,
                   tmp_path / "t.jsonl")
    assert "2 --chip files: a design over several chips runs from the board file that joins them" in line
    line = refused([str(PM), "--chip", str(pm_set / "progress_monitor_1.jed")], capsys, tmp_path / "t.jsonl")
    assert "has no pin in the JEDEC notes" in line and "exported from 'progress_monitor_1'" in line


@pytest.mark.slow  # ~12 s: most drawn netlists fit one chip and are drawn again
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(
    netlists(max_inputs=4, max_cells=14, max_outputs=4, max_registers=6, max_rand=1, min_inputs=1),
    st.lists(st.floats(-180, 180), min_size=4, max_size=4),
    st.integers(0, 2**32 - 1),
)
def test_random_netlists_split_over_gal16v8s_give_the_netlist_trace(raw, directions, seed):
    """Too many registers and outputs for one GAL16V8: the split set, from its board file, drives the same run."""
    import tempfile

    from logicbots.pal.inloop import load_chips
    from logicbots.pal.splitexport import export_split

    assume(len(raw.outputs) == 4 and len(raw.dff_nets) >= 5)
    netlist = with_motors(raw, directions)
    result = export_split(netlist, device="GAL16V8", formats=("jedec",))
    assume(len(result.chips) > 1)  # the registers the outputs need may fit one chip after all
    with tempfile.TemporaryDirectory() as folder:
        for name, data in result.files.items():
            Path(folder, name).write_bytes(data)
        chips = load_chips([Path(folder, f"{netlist.name}.board.json")], netlist)
        plain, chip, logic = runs(netlist, chips, seed)
    assert logic.disagreeing == 0 and chip == plain
