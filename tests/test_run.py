"""The tick loop (logicbots.run): thresholders, motor decode, evaluators, mixed populations."""

from __future__ import annotations

import hashlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from logicbots.lang import load_netlist, parse_netlist
from logicbots.run import Simulation, Thresholders
from logicbots.simulate import TraceWriter, VcdRecorder, driving_behavior, prepare
from logicbots.world import default_scenario, parse_scenario

NETLISTS = Path(__file__).resolve().parent.parent / "netlists"
AGF = NETLISTS / "avoid_goal_find.net"
SUBSUMPTION = NETLISTS / "subsumption.net"


def forced(left: str, right: str) -> str:
    """A robot whose motors always get the given command words."""
    return f"robot force_{left}_{right}\nmotor left = {left}\nmotor right = {right}\n"


def lone_robot(netlist_text: str, pose: str = "[8, 8, 0]") -> Simulation:
    """One robot far from the box and the walls, running ``netlist_text``."""
    scenario = parse_scenario(f"robots:\n  - poses: [{pose}]\n")
    return Simulation(scenario, [parse_netlist(netlist_text)], np.random.default_rng(0))


def trace_hash(sim: Simulation, ticks: int) -> str:
    out = io.StringIO()
    sim.run(ticks, on_tick=TraceWriter(sim, out), stop_when_finished=False)
    return hashlib.sha256(out.getvalue().encode()).hexdigest()


# ---------------------------------------------------------------- thresholders


def test_thresholders_compare_strictly_against_hand_readings():
    nl = parse_netlist(
        "robot t\n"
        "sensor ir = infrared(ahead, fov=30, range=1.5) < 0.05\n"
        "sensor eye = light(left 30, fov=60, range=6)\n"
        "wire bright = eye > 0.35\n"
        "wire dim = eye < 0.2\n"
        "motor left = ir & bright ? fast : stop\n"
        "motor right = dim ? slow : stop\n"
    )
    th = Thresholders.of(nl)
    names = [i.name for i in nl.inputs]
    # rows: ir, eye; columns: five robots
    readings = np.array([
        [0.0, 0.05, 0.049, 0.8, 0.051],
        [0.1, 0.35, 0.351, 0.2, 0.199],
    ])
    bits = th(readings)
    want = {
        "ir": [1, 0, 1, 0, 0],  # ir < 0.05, strictly
        "bright": [0, 0, 1, 0, 0],  # eye > 0.35, strictly
        "dim": [1, 0, 0, 0, 1],  # eye < 0.2, strictly
    }
    assert bits.dtype == bool and bits.shape == (3, 5)
    for name, row in want.items():
        assert bits[names.index(name)].astype(int).tolist() == row, name


def test_thresholders_read_the_world_through_the_loop():
    """A robot facing the lit box sees it: the bit the loop hands on matches its own reading."""
    nl = parse_netlist(
        "robot t\nsensor eye = light(ahead, fov=60, range=6) > 0.35\n"
        "motor left = eye ? stop : slow\nmotor right = eye ? stop : slow\n"
    )
    # box centre (20, 20), side 5: one robot faces it from 3 d off its face, one looks away
    scenario = parse_scenario("robots:\n  - poses: [[14.5, 20, 0], [14.5, 10, 180]]\nambient: {variation: 0}\n")
    sim = Simulation(scenario, [nl], np.random.default_rng(0))
    rec = sim.tick()
    eye = rec.readings[0][0]
    # photocell: ambient 0.2 plus the box's light 1 - gap/6 in view (gap: centre distance 3 - radius)
    assert eye[0] == pytest.approx(0.2 + 1 - 2.5 / 6, abs=1e-9)
    assert eye[1] == pytest.approx(0.2, abs=1e-9)
    assert rec.bits[0][0].tolist() == [True, False]
    assert rec.left.tolist() == [0, 1] and rec.right.tolist() == [0, 1]


# ---------------------------------------------------------------- motor decode


SPEEDS = default_scenario().speeds


@pytest.mark.parametrize(
    ("word", "code", "speed"),
    [("stop", 0, 0.0), ("slow", 1, SPEEDS.slow), ("fast", 2, SPEEDS.fast), ("reverse", 3, SPEEDS.reverse)],
)
def test_motor_code_table_gives_the_scenarios_wheel_speeds(word, code, speed):
    sim = lone_robot(forced(word, word))
    assert sim.scenario.speeds.table()[code] == speed
    for _ in range(40):
        rec = sim.tick()
    assert rec.left.tolist() == [code] and rec.right.tolist() == [code]
    x0 = sim.world.positions[0].copy()
    for _ in range(10):
        sim.tick()
    moved = sim.world.positions[0] - x0
    assert moved[0] == pytest.approx(10 * speed, abs=0.01)  # heading +x
    assert moved[1] == pytest.approx(0.0, abs=1e-6)
    assert sim.world.forward_speed()[0] == pytest.approx(speed, abs=1e-3)


def test_fast_on_both_wheels_moves_forward_the_fast_speed_per_tick():
    sim = lone_robot(forced("fast", "fast"), pose="[8, 8, 90]")
    for _ in range(30):
        sim.tick()
    y0 = sim.world.positions[0, 1]
    sim.tick()
    assert sim.world.positions[0, 1] - y0 == pytest.approx(SPEEDS.fast, abs=1e-3)
    assert sim.world.headings[0] == pytest.approx(math.pi / 2, abs=1e-6)


@pytest.mark.parametrize(("left", "right", "sign"), [("fast", "stop", -1), ("stop", "fast", +1)])
def test_one_wheel_turns_away_from_it(left, right, sign):
    """Left wheel only turns right (clockwise), right only turns left, at fast/axle rad a tick."""
    sim = lone_robot(forced(left, right))
    for _ in range(30):
        sim.tick()
    h0 = sim.world.headings[0]
    sim.tick()
    turn = sim.world.headings[0] - h0
    assert turn == pytest.approx(sign * SPEEDS.fast / sim.scenario.robot.axle, rel=0.05)


def test_a_netlist_without_motors_stands_still():
    sim = lone_robot("robot idle\nsensor s = infrared(fov=30, range=1) > 0.5\noutput o = s\n")
    start = sim.world.positions.copy()
    for _ in range(20):
        rec = sim.tick()
    assert rec.left.tolist() == [0] and rec.right.tolist() == [0]
    assert np.allclose(sim.world.positions, start, atol=1e-9)


# ---------------------------------------------------------------- evaluators agree


@pytest.mark.parametrize("path", [AGF, SUBSUMPTION], ids=lambda p: p.stem)
def test_compiled_and_interpreter_give_the_same_run(path, tmp_path):
    """The fast (compiled, all robots as lanes) and naive (per-robot interpreter) paths, end to end.

    With sensor noise, so both must also draw from the one Generator in the same order.
    """
    noisy = tmp_path / "noisy.yaml"
    noisy.write_text("robots: 8\nnoise: 0.02\n")
    hashes = {}
    for evaluator in ("compiled", "interpreter"):
        sim, _ = prepare(path, noisy, seed=11, evaluator=evaluator)
        hashes[evaluator] = trace_hash(sim, 300)
    assert hashes["compiled"] == hashes["interpreter"]


@pytest.mark.parametrize("path", [AGF, SUBSUMPTION], ids=lambda p: p.stem)
def test_same_seed_same_trace_other_seed_another(path):
    runs = [trace_hash(prepare(path, seed=s, steps=200)[0], 200) for s in (5, 5, 6)]
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


# ---------------------------------------------------------------- populations


def mixed_scenario(tmp_path: Path, counts: tuple[int, int] = (3, 2)) -> Path:
    (tmp_path / "spin.net").write_text(forced("fast", "stop"))
    (tmp_path / "agf.net").write_text(AGF.read_text())
    path = tmp_path / "mixed.yaml"
    path.write_text(
        "robots:\n"
        f"  - {{netlist: agf.net, count: {counts[0]}}}\n"
        f"  - {{netlist: spin.net, count: {counts[1]}}}\n"
    )
    return path


def test_mixed_population_runs_each_groups_netlist(tmp_path):
    sim, _ = prepare(None, mixed_scenario(tmp_path), seed=3, steps=50)
    out = io.StringIO()
    sim.run(on_tick=TraceWriter(sim, out))
    lines = [json.loads(line) for line in out.getvalue().splitlines()]
    assert len(lines) == 50
    last = lines[-1]["robots"]
    assert [r["netlist"] for r in last] == ["avoid_goal_find"] * 3 + ["force_fast_stop"] * 2
    assert all(r["left"] == "fast forward" and r["right"] == "stop" for r in last[3:])
    assert set(last[0]["sensors"]) == {s.name for s in load_netlist(AGF).sensors}
    assert last[3]["sensors"] == {} and last[3]["active"] == []
    assert sim.summary(3).netlists == ["avoid_goal_find", "force_fast_stop"]


def test_relative_scenario_path_finds_its_netlists(tmp_path, monkeypatch):
    """Netlist paths resolve against the scenario's folder once, however the scenario is named."""
    sub = tmp_path / "sub"
    sub.mkdir()
    mixed_scenario(sub)
    monkeypatch.chdir(tmp_path)
    sim, _ = prepare(None, "sub/mixed.yaml", seed=1, steps=1)
    assert [c.netlist.name for c in sim.controllers] == ["avoid_goal_find", "force_fast_stop"]


def test_an_empty_group_keeps_records_aligned(tmp_path):
    """A group with no robots still has its (empty) place in every TickRecord list."""
    path = mixed_scenario(tmp_path, counts=(0, 2))
    sim, _ = prepare(None, path, seed=2, steps=5, vcd_robot=1)
    vcd = VcdRecorder(sim, 1)
    out = io.StringIO()
    rec = sim.tick()
    assert len(rec.readings) == len(rec.bits) == len(rec.probes) == 2
    assert rec.readings[0].shape == (len(sim.controllers[0].netlist.sensors), 0)
    assert driving_behavior(sim, rec) == ["-", "-"]
    TraceWriter(sim, out)(rec)
    vcd(rec)
    robots = json.loads(out.getvalue())["robots"]
    assert [r["netlist"] for r in robots] == ["force_fast_stop"] * 2
    assert vcd.group == 1 and vcd.lane == 1
    assert vcd.values[0].tolist() == [1, 0, 0, 0]  # left.1 left.0 right.1 right.0 = fast, stop


def test_driving_behavior_is_the_first_active_in_priority_order():
    nl = load_netlist(AGF)
    sim, _ = prepare(AGF, seed=4, steps=0)
    names = [b.name for b in nl.behaviors]
    assert names == ["avoid", "goal", "find"]  # declared in the chain's order (avoid > goal > find)
    c = sim.controllers[0]
    for _ in range(100):
        rec = sim.tick()
        driving = driving_behavior(sim, rec)
        for lane, robot in enumerate(c.robots):
            active = [names[k] for k in range(3) if rec.probes[0][k, lane]]
            assert driving[robot] == active[0]  # find is always active: someone drives
