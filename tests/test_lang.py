"""The .net language: golden lowering, and what each construct means.

Semantics are checked by evaluating the elaborated IR with the reference
interpreter (``logicbots.sim``), so these tests say what a netlist *does*,
not only what it prints.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from pathlib import Path

import pytest

from logicbots.ir import MOTOR_COMMANDS, Netlist, Op
from logicbots.lang import load_netlist, lower_text, parse_netlist
from logicbots.sim import Interpreter, evaluate

ROOT = Path(__file__).resolve().parent.parent
AGF = ROOT / "netlists" / "avoid_goal_find.net"

GOLDEN_AGF = """\
robot avoid_goal_find
sensor ir_l = infrared(60, fov=90, range=1.5)
sensor ir_r = infrared(-60, fov=90, range=1.5)
sensor photo_l = light(25, fov=30, range=6, noise=0.05)
sensor photo_r = light(-25, fov=30, range=6, noise=0.05)
sensor near_l = light(25, fov=30, range=0.5)
sensor near_r = light(-25, fov=30, range=0.5)
sensor pushed = switch(180, fov=90, range=1)
wire ir_l = ir_l < 0.05
wire ir_r = ir_r < 0.05
wire lit_l = photo_l > 0.3
wire lit_r = photo_r > 0.3
wire amb_l = photo_l > 0.15
wire amb_r = photo_r > 0.15
wire near_l = near_l > 1.1
wire near_r = near_r > 1.1
wire pushed = pushed > 0.5
wire $9 = not(ir_l)
wire $10 = not(lit_l)
wire obst_l = and($9, $10)
wire $12 = not(ir_r)
wire $13 = not(lit_r)
wire obst_r = and($12, $13)
wire avoid.active = or(obst_l, obst_r, pushed)
wire $16 = 1
wire avoid.left.1 = mux(pushed, $16, obst_l)
wire avoid.left.0 = buf(pushed)
wire $19 = 0
wire $20 = mux(obst_r, obst_l, $19)
wire $21 = 0
wire avoid.right.1 = mux(pushed, $21, obst_r)
wire $23 = 0
wire avoid.right.0 = mux(pushed, $23, $20)
wire goal.active = or(lit_l, lit_r)
wire $26 = or(near_l, near_r)
wire goal.left.1 = mux($26, near_r, lit_r)
wire goal.left.0 = 0
wire $29 = or(near_l, near_r)
wire goal.right.1 = mux($29, near_l, lit_l)
wire goal.right.0 = 0
wire find.active = 1
wire find.left.0 = not(amb_r)
wire find.left.1 = buf(amb_r)
wire find.right.0 = not(amb_l)
wire find.right.1 = buf(amb_l)
wire $37 = not(avoid.active)
wire $38 = not(goal.active)
wire $39 = and(avoid.active, avoid.left.1)
wire $40 = and($37, goal.active, goal.left.1)
wire $41 = and($37, $38, find.left.1)
wire drive.left.1 = or($39, $40, $41)
wire $43 = and(avoid.active, avoid.left.0)
wire $44 = and($37, goal.active, goal.left.0)
wire $45 = and($37, $38, find.left.0)
wire drive.left.0 = or($43, $44, $45)
wire $47 = and(avoid.active, avoid.right.1)
wire $48 = and($37, goal.active, goal.right.1)
wire $49 = and($37, $38, find.right.1)
wire drive.right.1 = or($47, $48, $49)
wire $51 = and(avoid.active, avoid.right.0)
wire $52 = and($37, goal.active, goal.right.0)
wire $53 = and($37, $38, find.right.0)
wire drive.right.0 = or($51, $52, $53)
wire drive.active = or(avoid.active, goal.active, find.active)
behavior avoid
  active = avoid.active
  left = [avoid.left.1, avoid.left.0]
  right = [avoid.right.1, avoid.right.0]
end
behavior goal
  active = goal.active
  left = [goal.left.1, goal.left.0]
  right = [goal.right.1, goal.right.0]
end
behavior find
  active = find.active
  left = [find.left.1, find.left.0]
  right = [find.right.1, find.right.0]
end
suppress drive : avoid > goal > find
motor left = [drive.left.1, drive.left.0]
motor right = [drive.right.1, drive.right.0]
pal GAL16V8 pins ir_l=2 ir_r=3 lit_l=4 lit_r=5 amb_l=6 amb_r=7 pushed=8 near_l=1 near_r=11 left.0=19 left.1=18 right.0=17 right.1=16
"""


def run(netlist: Netlist, **bits: int) -> list[int]:
    """Every net's value for one tick, inputs given by name (missing = 0)."""
    unknown = set(bits) - {s.name for s in netlist.inputs}
    assert not unknown, unknown
    return evaluate(netlist, [bits.get(s.name, 0) for s in netlist.inputs], [0] * len(netlist.rand_nets))


def motor(netlist: Netlist, values: list[int], side: str) -> str:
    code = 2 * values[netlist.output(f"{side}.1")] + values[netlist.output(f"{side}.0")]
    return MOTOR_COMMANDS[code]


def test_golden_lower_of_avoid_goal_find():
    assert lower_text(load_netlist(AGF)) == GOLDEN_AGF


def test_avoid_goal_find_declares_the_hardware_robot():
    n = load_netlist(AGF)
    assert [(s.name, s.kind, s.direction, s.fov, s.range) for s in n.sensors] == [
        ("ir_l", "infrared", 60.0, 90.0, 1.5),
        ("ir_r", "infrared", -60.0, 90.0, 1.5),
        ("photo_l", "light", 25.0, 30.0, 6.0),
        ("photo_r", "light", -25.0, 30.0, 6.0),
        ("near_l", "light", 25.0, 30.0, 0.5),
        ("near_r", "light", -25.0, 30.0, 0.5),
        ("pushed", "switch", 180.0, 90.0, 1.0),
    ]
    assert [(i.name, i.sensor, i.compare, i.threshold) for i in n.inputs] == [
        ("ir_l", "ir_l", "<", 0.05),
        ("ir_r", "ir_r", "<", 0.05),
        ("lit_l", "photo_l", ">", 0.3),
        ("lit_r", "photo_r", ">", 0.3),
        ("amb_l", "photo_l", ">", 0.15),
        ("amb_r", "photo_r", ">", 0.15),
        ("near_l", "near_l", ">", 1.1),
        ("near_r", "near_r", ">", 1.1),
        ("pushed", "pushed", ">", 0.5),
    ]
    assert [b.name for b in n.behaviors] == ["avoid", "goal", "find"]
    assert [o.name for o in n.outputs] == ["left.1", "left.0", "right.1", "right.0"]
    assert [(a.name, a.kind, a.side, a.bits) for a in n.actuators] == [
        ("left", "motor", "left", ("left.1", "left.0")),
        ("right", "motor", "right", ("right.1", "right.0")),
    ]
    assert n.pins.device == "GAL16V8"
    assert dict(n.pins.pins)["left.0"] == 19
    assert n.dff_nets == () and n.rand_nets == ()


CLEAR = dict(ir_l=1, ir_r=1)  # IR bits are logic low on reflection


@pytest.mark.parametrize(
    "bits, left, right",
    [
        (dict(CLEAR), "slow forward", "slow forward"),  # find: dark, creep forward
        (dict(CLEAR, amb_l=1), "slow forward", "fast forward"),  # find: brighter left, veer left
        (dict(CLEAR, amb_l=1, amb_r=1), "fast forward", "fast forward"),  # find: bright, run
        (dict(CLEAR, lit_l=1, lit_r=1, amb_l=1, amb_r=1), "fast forward", "fast forward"),  # goal ahead
        (dict(CLEAR, lit_l=1, amb_l=1, amb_r=1), "stop", "fast forward"),  # goal left: turn left
        (dict(CLEAR, lit_r=1, amb_l=1, amb_r=1), "fast forward", "stop"),  # goal right: turn right
        (dict(ir_l=0, ir_r=1, lit_r=1, amb_r=1), "fast forward", "stop"),  # obstacle left beats goal
        (dict(ir_l=1, ir_r=0, lit_l=1), "stop", "fast forward"),  # obstacle right: turn left
        (dict(ir_l=0, ir_r=0), "fast forward", "reverse"),  # wall head on: spin right
        (dict(ir_l=0, ir_r=0, lit_l=1, lit_r=1), "fast forward", "fast forward"),  # box head on: push
        (dict(ir_l=0, ir_r=1, lit_l=1), "stop", "fast forward"),  # the lit box is no obstacle
        (dict(CLEAR, pushed=1, lit_l=1, lit_r=1), "reverse", "stop"),  # pushed back: turn away
        (dict(ir_l=0, ir_r=0, pushed=1), "reverse", "stop"),
        (dict(CLEAR, lit_l=1, lit_r=1, near_r=1), "fast forward", "stop"),  # at the face: square up
        (dict(CLEAR, lit_l=1, lit_r=1, near_l=1, near_r=1), "fast forward", "fast forward"),  # push
    ],
)
def test_avoid_goal_find_behaviour(bits, left, right):
    n = load_netlist(AGF)
    values = run(n, **bits)
    assert (motor(n, values, "left"), motor(n, values, "right")) == (left, right)


def test_avoid_goal_find_priority_is_exhaustive():
    """Over all 128 input patterns the motors show the highest active behaviour."""
    n = load_netlist(AGF)
    behaviors = {b.name: b for b in n.behaviors}
    for combo in itertools.product((0, 1), repeat=len(n.inputs)):
        values = evaluate(n, combo, [])
        chosen = next(
            (b for b in ("avoid", "goal") if values[behaviors[b].active]), "find"
        )
        want = [values[net] for _, net in behaviors[chosen].outputs]
        assert [values[net] for net in n.output_nets] == want


def lowered_round_trip(n: Netlist) -> Netlist:
    text = lower_text(n)
    again = parse_netlist(text, "lowered.net")
    assert lower_text(again) == text
    assert [(c.op, c.args, c.param) for c in again.cells] == [(c.op, c.args, c.param) for c in n.cells]
    assert again.net_names == n.net_names
    strip = lambda xs: [replace(x, loc=None) for x in xs]  # noqa: E731
    for field in ("sensors", "inputs", "outputs", "actuators", "behaviors", "arbiters"):
        assert strip(getattr(again, field)) == strip(getattr(n, field)), field
    assert (again.pins and replace(again.pins, loc=None)) == (n.pins and replace(n.pins, loc=None))
    return again


def test_avoid_goal_find_lowers_and_parses_back():
    lowered_round_trip(load_netlist(AGF))


EVERYTHING = """\
robot everything
sensor photo = light(ahead, fov=60, range=6)
sensor speed = motion()
sensor ir = infrared(left 20, range=1.5, fov=30, noise=0.02) > 0.3
sensor bump = switch(back, fov=90, threshold=0.02)
wire moving = speed > 0.01
wire backward = speed < -0.01
wire hit = bump > 0.5
counter stall @tick : count ~moving, reset moving, limit 5
counter blink @tick : count 1, limit 2, wrap
reg seen @tick = bright | seen init 0
wire bright = photo > (seen ? 0.8 : 0.4)
wire coin = random(p=0.25)
aln a0 = or(and(ir, ~bright), left(coin, moving))
behavior wander
  active = stall.done
  left = coin ? fast : reverse
  right = [coin, ~coin]
  grip = a0
end
behavior seek
  active = bright
  left = slow
  right = fast
  grip = xnor(hit, backward, blink.done)
end
suppress drive : wander > seek
inhibit safe : drive by ir
motor left = safe.left
motor right = safe.right
hand grip = safe.grip
output ticks = stall
pal GAL22V10 pins ir=2 hit=3 grip=23
"""


def test_every_construct_lowers_and_parses_back():
    lowered_round_trip(parse_netlist(EVERYTHING, "everything.net"))


def test_sensor_declarations():
    n = parse_netlist(EVERYTHING)
    specs = {s.name: s for s in n.sensors}
    assert specs["ir"].direction == 20.0 and specs["ir"].options == (("noise", 0.02),)
    assert specs["bump"].direction == 180.0 and specs["bump"].options == (("threshold", 0.02),)
    assert specs["photo"].direction == 0.0 and specs["photo"].fov == 60.0
    assert specs["speed"].kind == "motion"
    text = "robot r\n" + "".join(
        f"sensor s{k} = sonar({d}) > 0.5\noutput o{k} = s{k}\n"
        for k, d in enumerate(["left", "right", "back", "ahead", "right 45", "-10", "left 0.5"])
    )
    dirs = [s.direction for s in parse_netlist(text).sensors]
    assert dirs == [90.0, -90.0, 180.0, 0.0, -45.0, -10.0, 0.5]


def test_threshold_driven_by_a_signal_is_two_comparators_and_a_mux():
    n = parse_netlist(EVERYTHING)
    photo = [(i.compare, i.threshold) for i in n.inputs if i.sensor == "photo"]
    assert photo == [(">", 0.8), (">", 0.4)]
    bright = n.cells[n.net("bright")]
    assert bright.op is Op.MUX and bright.args[0] == n.net("seen")
    hi, lo = bright.args[1:]
    assert {n.inputs[k].net for k in range(len(n.inputs)) if n.inputs[k].sensor == "photo"} == {hi, lo}
    by_net = {i.net: i.threshold for i in n.inputs}
    assert (by_net[hi], by_net[lo]) == (0.8, 0.4)


def test_gates_and_expressions_truth_tables():
    src = """robot g
sensor s = switch(ahead) > 0.5
sensor t = switch(back) > 0.5
sensor u = switch(left) > 0.5
wire e_and = s & t & u
wire e_or = s | t
wire e_xor = s ^ t ^ u
wire e_not = ~s
wire e_mux = s ? t : u
wire f_nand = nand(s, t, u)
wire f_nor = nor(s, t)
wire f_xnor = xnor(s, t)
wire f_buf = buf(s)
wire f_mux = mux(s, t, u)
wire prec = s | t & ~u ^ s
wire paren = (s | t) & u
wire c1 = 1
wire c0 = 0
"""
    n = parse_netlist(src)
    assert n.cells[n.net("e_and")].op is Op.AND and len(n.cells[n.net("e_and")].args) == 3
    for s, t, u in itertools.product((0, 1), repeat=3):
        v = run(n, s=s, t=t, u=u)
        got = {name: v[n.net(name)] for name in n.net_names if not name.startswith("$")}
        assert got["e_and"] == (s & t & u)
        assert got["e_or"] == (s | t)
        assert got["e_xor"] == (s ^ t ^ u)
        assert got["e_not"] == 1 - s
        assert got["e_mux"] == (t if s else u) == got["f_mux"]
        assert got["f_nand"] == 1 - (s & t & u)
        assert got["f_nor"] == 1 - (s | t)
        assert got["f_xnor"] == 1 - (s ^ t)
        assert got["f_buf"] == s
        assert got["prec"] == (s | ((t & (1 - u)) ^ s))
        assert got["paren"] == ((s | t) & u)
        assert (got["c1"], got["c0"]) == (1, 0)


def counter_net(extra: str) -> Netlist:
    return parse_netlist(
        "robot c\nsensor go = switch(ahead) > 0.5\nsensor clr = switch(back) > 0.5\n"
        f"counter k @tick : {extra}\noutput done = k.done\noutput value = k\n"
    )


def counter_trace(n: Netlist, pattern: list[tuple[int, int]]) -> list[tuple[int, int]]:
    it = Interpreter(n)
    it.reset()
    out = []
    names = [s.name for s in n.inputs]
    for go, clr in pattern:
        bits = {"go": go, "clr": clr}
        outs = it.step([bits[x] for x in names])
        value = int("".join(str(b) for b in outs[1:]), 2)
        out.append((outs[0], value))
    return out


def test_counter_saturates_at_limit_and_resets():
    n = counter_net("count go, reset clr, limit 5")
    assert len(n.dff_nets) == 3  # 5 needs three bits
    trace = counter_trace(n, [(1, 0)] * 7 + [(0, 0), (1, 1), (1, 0)])
    # outputs show the present state of each tick (before that tick's update)
    assert [v for _, v in trace] == [0, 1, 2, 3, 4, 5, 5, 5, 5, 0]
    assert [d for d, _ in trace] == [0, 0, 0, 0, 0, 1, 1, 1, 1, 0]


def test_counter_wraps_after_limit():
    n = counter_net("count go, limit 2, wrap")
    trace = counter_trace(n, [(1, 0)] * 7)
    assert [v for _, v in trace] == [0, 1, 2, 0, 1, 2, 0]
    assert [d for d, _ in trace] == [0, 0, 1, 0, 0, 1, 0]


def test_counter_holds_when_not_counting():
    n = counter_net("count go, limit 3")
    trace = counter_trace(n, [(1, 0), (0, 0), (0, 0), (1, 0), (1, 0), (1, 0)])
    assert [v for _, v in trace] == [0, 1, 1, 1, 2, 3]


def test_register_is_one_tick_of_memory():
    n = parse_netlist(
        "robot r\nsensor s = switch(ahead) > 0.5\nreg q @tick = s init 1\n"
        "reg t @tick = ~t\noutput o = q\noutput p = t\n"
    )
    it = Interpreter(n)
    it.reset()
    outs = [it.step([x]) for x in (0, 1, 1, 0, 0)]
    assert [o[0] for o in outs] == [1, 0, 1, 1, 0]  # init 1, then last tick's s
    assert [o[1] for o in outs] == [0, 1, 0, 1, 0]  # a toggle through its own register


def test_random_bit_is_a_rand_cell():
    n = parse_netlist("robot r\nwire a = random(p=0.25)\nwire b = random(0.9)\nwire c = random()\noutput o = [a, b, c]\n")
    assert [n.cells[k].param for k in n.rand_nets] == [0.25, 0.9, 0.5]
    assert [n.net_names[k] for k in n.rand_nets] == ["a", "b", "c"]


def test_aln_tree_left_right_pass_their_child():
    n = parse_netlist(
        "robot r\nsensor x = switch(ahead) > 0.5\nsensor y = switch(back) > 0.5\n"
        "sensor z = switch(left) > 0.5\n"
        "aln t = or(and(x, ~y), right(x, left(z, y)))\naln u = left(~x, y)\noutput o = [t, u]\n",
        warn=lambda w: None,
    )
    ops = sorted(c.op.value for c in n.cells if c.op not in (Op.INPUT,))
    assert ops == ["and", "not", "not", "or"]  # LEFT/RIGHT leave no cells
    for x, y, z in itertools.product((0, 1), repeat=3):
        v = run(n, x=x, y=y, z=z)
        assert v[n.net("t")] == ((x & (1 - y)) | z)
        assert v[n.net("u")] == 1 - x


def test_inhibitor_forces_outputs_to_stop():
    src = """robot r
sensor go = switch(ahead) > 0.5
sensor halt = switch(back) > 0.5
behavior run
  active = go
  left = fast
  right = reverse
end
behavior idle
  active = 1
  left = slow
  right = slow
end
suppress drive : run > idle
inhibit safe : drive by halt
motor left = safe.left
motor right = safe.right
"""
    n = parse_netlist(src)
    for go, halt in itertools.product((0, 1), repeat=2):
        v = run(n, go=go, halt=halt)
        want = ("stop", "stop") if halt else (("fast forward", "reverse") if go else ("slow forward",) * 2)
        assert (motor(n, v, "left"), motor(n, v, "right")) == want
        assert v[n.net("safe.active")] == (1 - halt)


def test_inhibitor_by_a_behaviour_uses_its_active():
    src = """robot r
sensor a = switch(ahead) > 0.5
behavior calm
  active = a
  left = stop
end
behavior go
  active = 1
  left = fast
end
inhibit g : go by calm
output l = g.left
"""
    n = parse_netlist(src)
    assert [run(n, a=a)[n.output("l.1")] for a in (0, 1)] == [1, 0]


def test_suppressor_lowering_is_the_documented_sum_of_products():
    n = load_netlist(AGF)
    bit = n.cells[n.net("drive.left.1")]
    assert bit.op is Op.OR and len(bit.args) == 3
    rows = [n.cells[a] for a in bit.args]
    assert all(r.op is Op.AND for r in rows)
    act = {b.name: b.active for b in n.behaviors}
    not_of = {n.cells[k].args[0]: k for k, c in enumerate(n.cells) if c.op is Op.NOT}
    assert rows[0].args == (act["avoid"], n.net("avoid.left.1"))
    assert rows[1].args == (not_of[act["avoid"]], act["goal"], n.net("goal.left.1"))
    assert rows[2].args == (not_of[act["avoid"]], not_of[act["goal"]], n.net("find.left.1"))


def test_cells_carry_their_source_location():
    n = load_netlist(AGF)
    lines = AGF.read_text().splitlines()
    for c in n.cells:
        assert c.loc is not None and c.loc.file == str(AGF)
        assert c.loc.text == lines[c.loc.line - 1]
    act = n.cells[n.net("avoid.active")].loc
    assert lines[act.line - 1].strip().startswith("active = obst_l | obst_r | pushed")


def test_unused_sensor_and_input_warn():
    seen = []
    parse_netlist(
        "robot r\nsensor a = switch(ahead) > 0.5\nsensor b = light(left)\n"
        "sensor c = light(right)\nwire x = c > 0.2\noutput o = x\n",
        "w.net",
        warn=seen.append,
    )
    assert [w.render().splitlines()[0] for w in seen] == [
        "w.net:3:1: warning: sensor 'b' is never read",
        "w.net:2:26: warning: input 'a' is never read",
    ]


def test_motor_words_follow_the_command_table():
    src = "robot r\n" + "".join(
        f"output w{k} = {word}\n" for k, word in enumerate(["stop", "slow", "fast", "forward", "reverse"])
    )
    n = parse_netlist(src)
    v = evaluate(n, [], [])
    codes = [2 * v[n.output(f"w{k}.1")] + v[n.output(f"w{k}.0")] for k in range(5)]
    assert [MOTOR_COMMANDS[c] for c in codes] == [
        "stop", "slow forward", "fast forward", "fast forward", "reverse"
    ]


def test_names_may_be_used_before_they_are_defined():
    n = parse_netlist("robot r\noutput o = b\nwire b = ~a\nwire a = s > 0.5\nsensor s = light(ahead)\n")
    assert [run(n, a=a)[n.output("o")] for a in (0, 1)] == [1, 0]


def test_bom_and_crlf_are_accepted():
    n = parse_netlist("\ufeffrobot r\r\nsensor s = switch(ahead) > 0.5\r\noutput o = s\r\n")
    assert n.name == "r" and n.outputs[0].name == "o"


README = ROOT / "netlists" / "README.md"


def readme_blocks() -> list[str]:
    import re

    return re.findall(r"```\n(.*?)```", README.read_text(), re.S)


def test_readme_examples_are_real():
    blocks = readme_blocks()
    full = [b for b in blocks if b.startswith("robot ")]
    assert full, "the README shows a complete robot"
    for b in full:
        parse_netlist(b, "README.md")
    # the stagnation timer snippet, completed with a motion sensor
    stagnation = next(b for b in blocks if b.startswith("counter stall   @tick"))
    n = parse_netlist(
        "robot s\nsensor speed = motion()\nwire moving = speed > 0.01\n" + stagnation
        + "motor left = unstick.left\nmotor right = unstick.right\n"
    )
    assert len(n.dff_nets) == 6 + 5
    # the lowered suppressor and counter shown are what `lower` prints
    chain = lower_text(parse_netlist(next(b for b in blocks if b.startswith("robot chain")))).splitlines()
    shown = next(b for b in blocks if b.startswith("wire $9 = not(ir)"))
    assert all(line in chain for line in shown.splitlines())
    counter = lower_text(parse_netlist(
        "robot c\nsensor speed = motion()\nwire moving = speed > 0.01\n"
        "counter stall @tick : count ~moving, reset moving, limit 2\noutput stuck = stall.done\n"
    )).splitlines()
    shown = next(b for b in blocks if b.startswith("reg stall.0 @tick"))
    assert [line.split("#")[0].rstrip() for line in shown.splitlines()] == [
        line for line in counter[2:-1] if not line.startswith("wire moving")
    ]
    # the error example is what the compiler says
    err = next(b for b in blocks if b.startswith("avoid.net:"))
    src = "robot avoid\nsensor ir_l = infrared(left) < 0.05\nwire obst_l = ~ir_l\nbehavior avoid\n  active = obst_l | obst_lft\n  left = fast\nend\n"
    with pytest.raises(Exception) as info:
        parse_netlist(src, "avoid.net")
    assert info.value.render() == err.rstrip("\n")


@pytest.mark.parametrize("path", sorted((ROOT / "netlists").glob("*.net")), ids=lambda p: p.name)
def test_every_shipped_netlist_checks_cleanly_and_round_trips(path):
    warnings = []
    n = load_netlist(path, warn=warnings.append)
    assert [w.render() for w in warnings] == []
    assert n.outputs, "a robot drives something"
    lowered_round_trip(n)
