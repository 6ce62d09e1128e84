"""Our netlist re-creations of the paper's controllers: what each behaviour does, tick by tick.

Behaviour-level tests drive the reference interpreter with named input bits
(the thresholders' outputs) and read the motor words; end-to-end tests run
the pymunk world with fixed seeds.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from logicbots.cli import main
from logicbots.experiment import run_trial
from logicbots.ir import MOTOR_COMMANDS, Netlist
from logicbots.lang import load_netlist
from logicbots.sim import Interpreter, evaluate

ROOT = Path(__file__).resolve().parent.parent
AGF = ROOT / "netlists" / "avoid_goal_find.net"
SUB = ROOT / "netlists" / "subsumption.net"
SEEK = ROOT / "netlists" / "seek_light.net"
PROGRESS = ROOT / "netlists" / "progress_monitor.net"
STAGNATION = ROOT / "scenarios" / "stagnation.yaml"

CLEAR = dict(ir_l=1, ir_r=1)  # IR bits are logic low on reflection


def input_bits(n: Netlist, bits: dict[str, int]) -> list[int]:
    """Input vector from names; an inline comparison is named by its sensor."""
    out = []
    for spec in n.inputs:
        key = spec.sensor if spec.name.startswith("$") else spec.name
        out.append(int(bits.get(key, 0)))
    unknown = set(bits) - {s.sensor if s.name.startswith("$") else s.name for s in n.inputs}
    assert not unknown, unknown
    return out


def rand_bits(n: Netlist, side: int = 0, other: int = 0) -> list[int]:
    """The side-choice bit (p = 0.5) and any other random bit."""
    return [side if n.cells[r].param == 0.5 else other for r in n.rand_nets]


def wheels(n: Netlist, values) -> tuple[str, str]:
    def word(side: str) -> str:
        return MOTOR_COMMANDS[2 * values[n.output(f"{side}.1")] + values[n.output(f"{side}.0")]]

    return word("left"), word("right")


def once(n: Netlist, **bits: int) -> tuple[str, str]:
    return wheels(n, evaluate(n, input_bits(n, bits), rand_bits(n)))


@pytest.fixture(scope="module")
def agf() -> Netlist:
    return load_netlist(AGF)


@pytest.fixture(scope="module")
def sub() -> Netlist:
    return load_netlist(SUB)


# ---------------------------------------------------------------- avoid_goal_find


def test_agf_is_the_hardware_robot(agf):
    assert agf.dff_nets == () and agf.rand_nets == ()  # pure combinational
    assert [b.name for b in agf.behaviors] == ["avoid", "goal", "find"]
    assert len(agf.inputs) <= 10 and len(agf.outputs) <= 8
    ir = [s for s in agf.sensors if s.kind == "infrared"]
    assert [s.range for s in ir] == [1.5, 1.5]


def test_agf_exports_to_a_gal16v8(tmp_path, capsys):
    assert main(["export-pal", str(AGF), "-o", str(tmp_path), "--format", "jedec"]) == 0
    assert (tmp_path / "avoid_goal_find.jed").exists()


@pytest.mark.parametrize("netlist", ["agf", "sub"])
def test_obstacle_on_the_left_only_steers_away_and_overrides_goal(netlist, request):
    n = request.getfixturevalue(netlist)
    # box seen on the right (goal would turn right), a dark obstacle on the left
    assert once(n, ir_l=0, ir_r=1, lit_r=1, amb_l=1, amb_r=1) == ("fast forward", "stop")
    assert once(n, ir_l=1, ir_r=0, lit_l=1, amb_l=1, amb_r=1) == ("stop", "fast forward")


@pytest.mark.parametrize("netlist", ["agf", "sub"])
def test_both_photocells_lit_drives_straight_at_the_box(netlist, request):
    n = request.getfixturevalue(netlist)
    assert once(n, **CLEAR, lit_l=1, lit_r=1, amb_l=1, amb_r=1) == ("fast forward", "fast forward")
    assert once(n, **CLEAR, lit_l=1, amb_l=1, amb_r=1) == ("stop", "fast forward")  # box left: turn left


@pytest.mark.parametrize("netlist", ["agf", "sub"])
def test_the_lit_box_is_not_an_obstacle_and_is_pushed(netlist, request):
    n = request.getfixturevalue(netlist)
    both = dict(ir_l=0, ir_r=0, lit_l=1, lit_r=1, amb_l=1, amb_r=1)
    assert once(n, **both, near_l=1, near_r=1) == ("fast forward", "fast forward")  # square on: push
    assert once(n, **both, near_r=1) == ("fast forward", "stop")  # normal on the right: square up
    assert once(n, ir_l=0, ir_r=0) == ("fast forward", "reverse")  # a wall head on: spin away


def test_agf_pushed_backward_turns_away(agf):
    assert once(agf, **CLEAR, pushed=1, lit_l=1, lit_r=1) == ("reverse", "stop")


def test_agf_find_wanders_on_the_photocell_flicker(agf):
    assert once(agf, **CLEAR) == ("slow forward", "slow forward")
    assert once(agf, **CLEAR, amb_l=1) == ("slow forward", "fast forward")  # veer toward the brighter side
    assert once(agf, **CLEAR, amb_l=1, amb_r=1) == ("fast forward", "fast forward")


# ---------------------------------------------------------------- subsumption


def stepper(n: Netlist):
    it = Interpreter(n)

    def step(side: int = 0, **bits: int) -> tuple[str, str]:
        it.step(input_bits(n, bits), rand_bits(n, side))
        return wheels(n, it.values)

    return it, step


def test_stagnation_counter_fires_after_60_still_ticks_and_progress_resets_it(sub):
    it, step = stepper(sub)
    panic = sub.net("panic")
    lit = dict(CLEAR, lit_l=1, lit_r=1, near_l=1, near_r=1, amb_l=1, amb_r=1)
    for _ in range(59):
        assert step(**lit) == ("fast forward", "fast forward")  # pushing a box that does not move
    step(**lit, moving=1)  # forward motion: positive feedback resets the counter
    for _ in range(60):
        step(**lit)
        assert it.values[panic] == 0
    step(**lit)
    assert it.values[sub.net("stall.done")] == 1
    step(**lit)
    assert it.values[panic] == 1


def sidestep(sub: Netlist, side: int) -> list[tuple[str, str]]:
    it, step = stepper(sub)
    lit = dict(CLEAR, lit_l=1, lit_r=1, near_l=1, near_r=1)
    step(side=side, **lit, pushed=1)  # pushed backward: start the sidestep
    return [step(side=side, **lit) for _ in range(40)]


@pytest.mark.parametrize("side, out, back", [(1, ("fast forward", "reverse"), ("reverse", "fast forward")),
                                              (0, ("reverse", "fast forward"), ("fast forward", "reverse"))])
def test_sidestep_backs_off_turns_steps_and_turns_back(sub, side, out, back):
    seq = sidestep(sub, side)
    rev = ("reverse", "reverse")
    fwd = ("fast forward", "fast forward")
    assert seq[:36] == [rev] * 8 + [out] * 4 + [fwd] * 20 + [back] * 4
    assert seq[36:] == [fwd] * 4  # back to the box: pushing again


def test_the_random_side_is_drawn_once_per_sidestep(sub):
    it = Interpreter(sub)
    lit = dict(CLEAR, lit_l=1, lit_r=1, near_l=1, near_r=1)
    it.step(input_bits(sub, dict(lit, pushed=1)), rand_bits(sub, side=1))
    words = []
    for k in range(12):  # the random bit flips every tick; the latched side must not
        it.step(input_bits(sub, lit), rand_bits(sub, side=k % 2))
        words.append(wheels(sub, it.values))
    assert words[8:12] == [("fast forward", "reverse")] * 4


def test_follow_narrows_its_view_while_following(sub):
    it, step = stepper(sub)
    # not following: the wide cone sees a robot on the left -> veer left
    assert step(**CLEAR, rob_wl=1, amb_l=1, amb_r=1) == ("slow forward", "fast forward")
    assert it.values[sub.net("following")] == 0
    # following: the narrow cone keeps it (robot ahead-left, in both cones) ...
    assert step(**CLEAR, rob_wl=1, rob_nl=1, amb_l=1, amb_r=1) == ("slow forward", "fast forward")
    assert it.values[sub.net("following")] == 1
    # ... and the wide cone alone no longer counts
    assert step(**CLEAR, rob_wl=1, amb_l=1, amb_r=1) == ("fast forward", "fast forward")


def test_slow_turns_fast_into_slow_when_neighbours_are_near(sub):
    assert once(sub, **CLEAR, amb_l=1, amb_r=1) == ("fast forward", "fast forward")
    assert once(sub, **CLEAR, amb_l=1, amb_r=1, crowd=1) == ("slow forward", "slow forward")
    # slow does not outrank goal or avoid
    assert once(sub, **CLEAR, lit_l=1, lit_r=1, crowd=1) == ("fast forward", "fast forward")
    assert once(sub, ir_l=0, ir_r=1, crowd=1) == ("fast forward", "stop")


def test_suppressor_priority_order(sub):
    assert [b.name for b in sub.behaviors] == ["unstick", "avoid", "goal", "herd", "follow", "find"]


def test_cycle_detector_fires_after_40_ticks_turning_one_way(sub):
    it, step = stepper(sub)
    for t in range(40):
        if t == 20:  # one right veer alone does not clear the count ...
            assert step(**CLEAR, moving=1, lit_r=1) == ("fast forward", "stop")
        assert step(**CLEAR, moving=1, lit_l=1) == ("stop", "fast forward")  # goal: turning left
        assert it.values[sub.net("panic")] == 0
    step(**CLEAR, moving=1, lit_l=1)
    assert it.values[sub.net("cycling")] == 1


def test_cycle_detector_is_cleared_by_turning_back(sub):
    it, step = stepper(sub)
    for t in range(100):
        step(**CLEAR, moving=1, lit_l=1)
        if t % 30 == 29:  # ... but two in a row do
            step(**CLEAR, moving=1, lit_r=1)
            step(**CLEAR, moving=1, lit_r=1)
        assert it.values[sub.net("cycling")] == 0


def test_switch_variants_disable_the_monitor(sub):
    off = load_netlist(SUB, switches={"monitor_on": 0, "cycle_on": 0})
    it = Interpreter(off)
    lit = dict(CLEAR, lit_l=1, lit_r=1, near_l=1, near_r=1)
    for _ in range(200):
        it.step(input_bits(off, lit), rand_bits(off))
        assert it.values[off.net("panic")] == 0


# ---------------------------------------------------------------- Figs 2 and 4


def test_seek_light_is_a_crossed_braitenberg_vehicle():
    n = load_netlist(SEEK)
    assert n.dff_nets == () and n.rand_nets == ()
    assert once(n, light_l=1) == ("stop", "fast forward")
    assert once(n, light_r=1) == ("fast forward", "stop")
    assert once(n, light_l=1, light_r=1) == ("fast forward", "fast forward")
    assert once(n) == ("stop", "stop")


def test_progress_monitor_becomes_active_without_motion_and_resets_on_progress():
    n = load_netlist(PROGRESS)
    it = Interpreter(n)
    active = next(b.active for b in n.behaviors if b.name == "progress")
    fired = []
    for t in range(40):
        it.step(input_bits(n, {}), [1] * len(n.rand_nets))
        fired.append(it.values[active])
    assert fired.index(1) == 30 and all(fired[30:])
    it.step(input_bits(n, {"moving": 1}), [1] * len(n.rand_nets))
    it.step(input_bits(n, {}), [1] * len(n.rand_nets))
    assert it.values[active] == 0


# ---------------------------------------------------------------- end to end


@pytest.mark.parametrize("netlist", [AGF, SUB])
def test_one_robot_alone_never_moves_the_box(netlist):
    r = run_trial(netlist, None, 1, 1, 1000)
    assert not r["finished"]
    assert r["box_displacement"] < 0.05


def test_subsumption_breaks_the_stagnation_the_monitor_off_variant_does_not():
    on = run_trial(SUB, STAGNATION, None, 2, 1000)
    off = run_trial(SUB, STAGNATION, None, 2, 1000, switches={"monitor_on": 0, "cycle_on": 0})
    assert on["finished"] and on["events"]["stall.done"] > 0
    assert not off["finished"] and off["box_displacement"] < 1.0


# Seeds pinned in the default world (fast 0.2 d/tick): seed 2 finishes in 304
# steps with avoid_goal_find.net and 439 with subsumption.net.
@pytest.mark.parametrize("netlist, seed", [(AGF, 2), (SUB, 2)])
def test_five_robots_push_the_box_off_the_edge(netlist, seed):
    r = run_trial(netlist, None, 5, seed, 1000)
    assert r["finished"], r
    assert r["box_displacement"] >= 17.5  # the centre left the 40 d arena from its middle
