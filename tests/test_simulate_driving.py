"""``simulate.driving_behavior``: the behaviour it names is the one whose bits reach the motors.

Every behaviour in these netlists sends its own motor command pair, and its
``active`` is a random bit, so each tick the wheels themselves say who won;
``driving_behavior`` must agree with them, through chains declared in another
order than their priority, nested suppressors, inhibitors, chains whose
default member is inactive (it still drives), and random arbitration trees.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from logicbots.lang import load_netlist, lower_text, parse_netlist
from logicbots.simulate import driving_behavior, motor_sources, prepare

ROOT = Path(__file__).resolve().parent.parent

WORDS = {0: "stop", 1: "slow", 2: "fast", 3: "reverse"}


def behavior(name: str, left: int, right: int, p: float = 0.4) -> str:
    return (
        f"behavior {name}\n  active = random({p})\n"
        f"  left = {WORDS[left]}\n  right = {WORDS[right]}\nend\n"
    )


#: Declared find, goal, avoid; chained avoid > goal > find.
REORDERED = (
    "robot reordered\n"
    + behavior("find", 1, 1)
    + behavior("goal", 2, 2)
    + behavior("avoid", 3, 3)
    + "suppress drive : avoid > goal > find\n"
    "motor left = drive.left\nmotor right = drive.right\n"
)

#: outer : a > d > calm, calm = inner inhibited by estop, inner : b > c.
#: The arbiters are declared outermost first (forward references).
NESTED = (
    "robot nested\n"
    "suppress outer : a > d > calm\n"
    "inhibit calm : inner by estop\n"
    "suppress inner : b > c\n"
    + behavior("c", 3, 0)
    + behavior("b", 2, 0)
    + behavior("d", 0, 1)
    + behavior("a", 1, 0)
    + "wire estop = random(0.3)\n"
    "motor left = outer.left\nmotor right = outer.right\n"
)

TRUTH = {
    "reordered": {(1, 1): "find", (2, 2): "goal", (3, 3): "avoid"},
    "nested": {(1, 0): "a", (2, 0): "b", (3, 0): "c", (0, 1): "d", (0, 0): "-"},
}


def drive_and_compare(path: Path, truth: dict, evaluator: str, ticks: int = 80) -> dict[str, int]:
    """Run; every tick every robot's named driver must be the one its wheels show."""
    sim, _ = prepare(path, robots=5, seed=8, steps=ticks, evaluator=evaluator)
    c = sim.controllers[0]
    inactive_default = 0
    seen = {name: 0 for name in truth.values()}
    for _ in range(ticks):
        rec = sim.tick()
        driving = driving_behavior(sim, rec)
        for robot in range(sim.world.n_robots):
            want = truth[(int(rec.left[robot]), int(rec.right[robot]))]
            assert driving[robot] == want, (rec.tick, robot)
            seen[want] += 1
        actives = {b.name: rec.probes[0][k] for k, b in enumerate(c.netlist.behaviors)}
        if "find" in actives:
            inactive_default += int((~actives["find"] & ~actives["goal"] & ~actives["avoid"]).sum())
    if "find" in seen:
        assert inactive_default > 0  # find drove while its own active was 0
    return seen


@pytest.mark.parametrize("evaluator", ["compiled", "interpreter"])
@pytest.mark.parametrize("name, text", [("reordered", REORDERED), ("nested", NESTED)])
def test_driver_is_what_the_wheels_show(tmp_path, name, text, evaluator):
    path = tmp_path / f"{name}.net"
    path.write_text(text)
    seen = drive_and_compare(path, TRUTH[name], evaluator)
    assert all(count > 0 for count in seen.values()), seen  # every outcome happened


def test_lowered_text_keeps_the_arbitration(tmp_path):
    """``lower``'s output runs with the same drivers: the chain order survives lowering."""
    path = tmp_path / "nested.net"
    path.write_text(lower_text(parse_netlist(NESTED)))
    assert "suppress outer : a > d > calm\ninhibit calm : inner by estop\n" in path.read_text()
    drive_and_compare(path, TRUTH["nested"], "compiled", ticks=40)


def test_motor_sources():
    assert motor_sources(parse_netlist(NESTED)) == ("outer",)
    assert motor_sources(parse_netlist(REORDERED)) == ("drive",)
    assert motor_sources(load_netlist(ROOT / "netlists" / "subsumption.net")) == ("drive",)
    assert motor_sources(load_netlist(ROOT / "netlists" / "seek_light.net")) == ()
    lone = "robot r\n" + behavior("only", 2, 1) + behavior("idle", 0, 0) + "motor left = only.left\nmotor right = only.right\n"
    assert motor_sources(parse_netlist(lone)) == ("only",)
    # an inner chain bound to one wheel and the outer to the other: the outer one counts
    split = NESTED.replace("motor left = outer.left", "motor left = inner.left")
    assert motor_sources(parse_netlist(split)) == ("outer",)


def test_a_lone_behaviour_drives_even_when_inactive(tmp_path):
    path = tmp_path / "lone.net"
    path.write_text("robot r\n" + behavior("only", 2, 1, p=0.0) + "motor left = only.left\nmotor right = only.right\n")
    sim, _ = prepare(path, robots=2, seed=1, steps=1)
    assert driving_behavior(sim, sim.tick()) == ["only", "only"]


def test_no_behaviour_feeding_the_motors_is_a_dash(tmp_path):
    path = tmp_path / "fixed.net"
    path.write_text("robot r\n" + behavior("b", 2, 1, p=1.0) + "motor left = fast\nmotor right = stop\n")
    sim, _ = prepare(path, robots=2, seed=1, steps=1)
    assert driving_behavior(sim, sim.tick()) == ["-", "-"]


PAIRS = [(left, right) for left in range(4) for right in range(4) if (left, right) != (0, 0)]


@st.composite
def arbitration(draw) -> tuple[str, dict]:
    """A random tree of suppressors and inhibitors over uniquely-wired behaviours.

    Returns the netlist text (statements in a random order) and the wheel
    command pair → driver table.
    """
    k = draw(st.integers(2, 6))
    pairs = draw(st.permutations(PAIRS))[:k]
    leaves = [f"b{j}" for j in range(k)]
    statements = [behavior(name, *pair, p=draw(st.sampled_from([0.0, 0.3, 0.7]))) for name, pair in zip(leaves, pairs)]
    counter = iter(range(100))

    def tree(names: list[str], depth: int = 0) -> str:
        inhibit = depth < 2 and draw(st.integers(0, 3)) == 0
        if len(names) == 1 and not inhibit:
            return names[0]
        if inhibit:
            name = f"i{next(counter)}"
            statements.append(f"wire {name}_sig = random(0.3)\ninhibit {name} : {tree(names, depth + 1)} by {name}_sig\n")
            return name
        cut = sorted(draw(st.sets(st.integers(1, len(names) - 1), min_size=1, max_size=min(2, len(names) - 1))))
        parts = [names[a:b] for a, b in zip([0, *cut], [*cut, len(names)])]
        name = f"s{next(counter)}"
        statements.append(f"suppress {name} : {' > '.join(tree(p, depth) for p in parts)}\n")
        return name

    top = tree(draw(st.permutations(leaves)))
    statements = draw(st.permutations(statements))
    text = "robot random_tree\n" + "".join(statements) + f"motor left = {top}.left\nmotor right = {top}.right\n"
    return text, {**dict(zip(pairs, leaves)), (0, 0): "-"}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(arbitration())
def test_random_arbitration_trees(tmp_path, case):
    text, truth = case
    path = tmp_path / "tree.net"
    path.write_text(text)
    drive_and_compare(path, truth, "compiled", ticks=12)
