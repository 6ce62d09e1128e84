"""Suppressors and inhibitors are recorded in the IR (``Netlist.arbiters``) and survive lowering."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from logicbots.errors import NetlistError
from logicbots.ir import ArbiterSpec, BehaviorSpec, NetlistBuilder, Op
from logicbots.lang import load_netlist, lower_text, parse_netlist

from test_lang import lowered_round_trip  # tests/ is on sys.path

ROOT = Path(__file__).resolve().parent.parent

NESTED = """\
robot nested
sensor s = switch(ahead)
wire x = s > 0.5
behavior find
  active = 1
  left = slow
end
behavior goal
  active = ~x
  left = fast
end
behavior avoid
  active = x
  left = reverse
end
suppress outer : avoid > calm
inhibit calm : inner by x & goal.active
suppress inner : goal > find
inhibit quiet : outer by avoid
motor left = quiet.left
"""


def strip(arbiters):
    return [replace(a, loc=None) for a in arbiters]


def test_chain_order_not_declaration_order():
    path = ROOT / "netlists" / "subsumption.net"
    n = load_netlist(path)
    assert [b.name for b in n.behaviors] == ["unstick", "avoid", "goal", "herd", "follow", "find"]
    assert [(a.name, a.kind, a.members) for a in n.arbiters] == [
        ("wander", "suppress", ("follow", "find")),
        ("drive", "suppress", ("unstick", "avoid", "goal", "herd", "wander")),
    ]
    drive = n.arbiters[1]
    assert drive.active == n.net("drive.active") and drive.signal is None
    assert drive.outputs == tuple((f"{p}.{k}", n.net(f"drive.{p}.{k}")) for p in ("left", "right") for k in (1, 0))
    chain_line = next(
        k for k, line in enumerate(path.read_text().splitlines(), 1) if line.startswith("suppress drive :")
    )
    assert drive.loc.line == chain_line


def test_nested_suppressors_and_inhibitors():
    n = parse_netlist(NESTED, "nested.net")
    specs = {a.name: a for a in n.arbiters}
    assert [a.name for a in n.arbiters] == ["outer", "calm", "inner", "quiet"]  # declaration order
    assert specs["outer"].members == ("avoid", "calm") and specs["inner"].members == ("goal", "find")
    calm, quiet = specs["calm"], specs["quiet"]
    assert (calm.kind, calm.members) == ("inhibit", ("inner",))
    assert n.cells[calm.signal].op is Op.AND  # the expression x & goal.active
    assert quiet.signal == n.behaviors[2].active == n.net("x")  # a behaviour inhibits by its active bit
    assert quiet.active == n.net("quiet.active")
    assert quiet.outputs == (("left.1", n.net("quiet.left.1")), ("left.0", n.net("quiet.left.0")))


def test_lowered_text_records_the_arbiters_and_parses_back():
    n = parse_netlist(NESTED, "nested.net")
    text = lower_text(n)
    lines = text.splitlines()
    signal = n.net_names[{a.name: a for a in n.arbiters}["calm"].signal]
    assert signal.startswith("$")
    i = lines.index("suppress outer : avoid > calm")
    assert lines[i:i + 4] == [
        "suppress outer : avoid > calm",
        f"inhibit calm : inner by {signal}",
        "suppress inner : goal > find",
        "inhibit quiet : outer by x",
    ]
    again = lowered_round_trip(n)
    assert strip(again.arbiters) == strip(n.arbiters)
    assert again.arbiters[0].loc.file == "lowered.net"
    assert len(again.cells) == len(n.cells)  # the lowered arbiter lines made no cells


def test_a_wire_clashing_with_a_suppressor_port_is_still_an_error():
    src = NESTED + "wire inner.active = x\n"
    with pytest.raises(NetlistError, match="'inner.active' is defined twice"):
        parse_netlist(src)


def builder_with_behaviour() -> tuple[NetlistBuilder, int]:
    b = NetlistBuilder("r")
    one = b.add(Op.CONST, (), 1)
    b.behaviors.append(BehaviorSpec("b", one, ()))
    b.behaviors.append(BehaviorSpec("c", one, ()))
    return b, one


@pytest.mark.parametrize(
    "specs, message",
    [
        ([ArbiterSpec("s", "priority", ("b", "c"), 0)], "kind must be suppress or inhibit"),
        ([ArbiterSpec("s", "suppress", ("b",), 0)], "at least 2 members"),
        ([ArbiterSpec("i", "inhibit", ("b",), 0)], "1 member and a signal"),
        ([ArbiterSpec("s", "suppress", ("b", "nobody"), 0)], "'nobody' is not a behaviour or arbiter"),
        ([ArbiterSpec("s", "suppress", ("b", "c"), 7)], "out of range"),
        (
            [ArbiterSpec("s", "suppress", ("b", "t"), 0), ArbiterSpec("t", "inhibit", ("s",), 0, signal=0)],
            r"'s' contains itself \(s -> t -> s\)",
        ),
    ],
)
def test_builder_checks_arbiters(specs, message):
    b, _ = builder_with_behaviour()
    b.arbiters.extend(specs)
    with pytest.raises(NetlistError, match=message):
        b.build()


def test_builder_keeps_arbiters_and_defaults_to_none():
    b, one = builder_with_behaviour()
    assert b.build().arbiters == ()
    spec = ArbiterSpec("s", "suppress", ("b", "c"), one)
    b.arbiters.append(spec)
    assert b.build().arbiters == (spec,)
