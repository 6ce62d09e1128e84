"""``run_trial``'s measurements against runs whose answer is known by construction."""

from __future__ import annotations

from pathlib import Path

from logicbots.experiment import run_trial

ROOT = Path(__file__).resolve().parent.parent
SUB = str(ROOT / "netlists" / "subsumption.net")


def one_robot(tmp_path: Path, name: str, left: str, right: str) -> tuple[str, str]:
    """A netlist driving its wheels at fixed commands, and a scenario with that robot alone, mid-floor."""
    net = tmp_path / f"{name}.net"
    net.write_text(f"robot {name}\nmotor left = {left}\nmotor right = {right}\n")
    scenario = tmp_path / f"{name}.yaml"
    # Far from the box (centre 20, 20) and heading along the long free side.
    scenario.write_text("robots:\n  - poses: [[3, 3, 0]]\n")
    return str(net), str(scenario)


def test_circling_is_cyclic_and_driving_straight_is_not(tmp_path):
    # fast/slow wheels: 0.15 d/tick on a circle of radius 1.5 d (0.1 rad/tick), so each
    # 100-tick window travels 15 d (> 40% of 20 d) and ends < 3 d from its start (< 35% of 15 d).
    net, scenario = one_robot(tmp_path, "circle", "fast", "slow")
    r = run_trial(net, scenario, None, 1, 300)
    assert (r["cyclic_windows"], r["windows"]) == (3, 3)
    # Straight at 0.2 d/tick for 100 ticks: 20 d travelled, 20 d away.
    net, scenario = one_robot(tmp_path, "straight", "fast", "fast")
    r = run_trial(net, scenario, None, 1, 100)
    assert (r["cyclic_windows"], r["windows"]) == (0, 1)


def test_events_are_counted_for_the_right_group_when_one_is_empty(tmp_path):
    alone = tmp_path / "alone.yaml"
    alone.write_text(f"robots:\n  - {{netlist: {SUB}, count: 3}}\n")
    with_empty = tmp_path / "with_empty.yaml"
    with_empty.write_text(f"robots:\n  - {{netlist: {SUB}, count: 0}}\n  - {{netlist: {SUB}, count: 3}}\n")
    a = run_trial(None, str(alone), None, 7, 400)
    b = run_trial(None, str(with_empty), None, 7, 400)
    assert sum(a["events"].values()) > 0  # the monitor, detector or sidestep fired
    assert b["events"] == a["events"]
