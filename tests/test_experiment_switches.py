"""Switch variants: a netlist's constant wires set when it is read (``logicbots.lang.switches``), not in a text copy."""

from __future__ import annotations

from pathlib import Path

import pytest

from logicbots.errors import LogicbotsError, NetlistError
from logicbots.experiment import STAGNATION_VARIANTS, Variants, run_grid, variant_grid
from logicbots.ir import Op
from logicbots.lang import load_netlist, parse_netlist
from logicbots.simulate import load_population
from logicbots.world import load_scenario

ROOT = Path(__file__).resolve().parent.parent
SUB = str(ROOT / "netlists" / "subsumption.net")
STAGNATION = str(ROOT / "scenarios" / "stagnation.yaml")


def const(netlist, name: str) -> int:
    cell = netlist.cells[netlist.net(name)]
    assert cell.op is Op.CONST
    return cell.param


def structure(netlist) -> tuple:
    """Everything the back ends read of the cells, without source locations."""
    return tuple((c.op, c.args, c.param) for c in netlist.cells), tuple(netlist.net_names)


def test_a_switch_set_changes_the_constant_and_nothing_else():
    plain = load_netlist(SUB)
    off = load_netlist(SUB, switches={"monitor_on": 0})
    assert (const(plain, "monitor_on"), const(plain, "cycle_on")) == (1, 1)
    assert (const(off, "monitor_on"), const(off, "cycle_on")) == (0, 1)
    # The netlist whose text says the value (the old text copy) is the same netlist.
    text = Path(SUB).read_text(encoding="utf-8")
    assert text.count("wire monitor_on = 1") == 1
    written = parse_netlist(text.replace("wire monitor_on = 1", "wire monitor_on = 0"), SUB)
    assert structure(off) == structure(written) != structure(plain)
    assert structure(load_netlist(SUB, switches={"monitor_on": 1})) == structure(plain)


def test_a_name_that_is_not_a_constant_wire_is_refused_naming_it():
    with pytest.raises(NetlistError, match=r"no switch 'bogus' to set .*this netlist's switches: monitor_on, cycle_on"):
        load_netlist(SUB, switches={"bogus": 0})
    with pytest.raises(NetlistError, match=r"no switch 'monitr_on' to set \(did you mean 'monitor_on'\?\)"):
        load_netlist(SUB, switches={"monitr_on": 0})
    with pytest.raises(NetlistError, match="'moving' is not a switch: its wire is not a constant 0 or 1") as err:
        load_netlist(SUB, switches={"moving": 0})
    assert err.value.loc.line == 77 and "wire moving" in err.value.loc.text
    with pytest.raises(NetlistError, match="'stall' is not a switch: it is not a wire"):
        load_netlist(SUB, switches={"stall": 1})
    with pytest.raises(NetlistError, match="switch 'monitor_on' set to 2: a switch is 0 or 1"):
        load_netlist(SUB, switches={"monitor_on": 2})


def test_a_variant_grid_refuses_an_undeclared_switch_before_any_trial():
    bad = Variants("x", "x", "x", (("ok", {"monitor_on": 0}), ("bad", {"bogus": 1})))
    with pytest.raises(NetlistError, match="no switch 'bogus'"):
        variant_grid(bad, SUB, 2, 1, 10, 0, None)


def test_switches_on_a_scenario_whose_groups_name_their_own_netlists_are_refused(tmp_path):
    path = tmp_path / "own.yaml"
    path.write_text(f"robots:\n  - {{netlist: {SUB}, count: 2}}\n", encoding="utf-8")
    scenario = load_scenario(path)
    assert load_population(scenario, SUB, switches={})[0].name == load_netlist(SUB).name
    with pytest.raises(LogicbotsError, match="switches monitor_on=0 are set on the command line's netlist, but every robot"):
        load_population(scenario, SUB, switches={"monitor_on": 0})


#: The stagnation variants, 8 robots, base seed 3, 2 trials of 400 steps, as the
#: text-copy variants (experiment.netlist_variant, before switches were set at
#: load) made them: (label, netlist recorded, seed, box travel, collisions,
#: (stall.done, cycling, panic), cyclic windows).
TEXT_COPY_TRIALS = (
    ("monitor off", "subsumption.monitor_on0.cycle_on0.net", 2005500343, 6e-06, 8, (0, 0, 0), 0),
    ("monitor off", "subsumption.monitor_on0.cycle_on0.net", 3643674155, 6e-06, 8, (0, 0, 0), 0),
    ("monitor on", "subsumption.monitor_on1.cycle_on0.net", 2005500343, 18.875305, 66, (17, 0, 19), 0),
    ("monitor on", "subsumption.monitor_on1.cycle_on0.net", 3643674155, 1.050908, 76, (15, 0, 24), 1),
    ("monitor + cycle detector", "subsumption.monitor_on1.cycle_on1.net", 2005500343, 18.875305, 66, (17, 0, 19), 0),
    ("monitor + cycle detector", "subsumption.monitor_on1.cycle_on1.net", 3643674155, 1.050908, 76, (15, 1, 25), 1),
)


def test_variant_trials_are_the_text_copies_trials_bit_for_bit():
    grid = variant_grid(STAGNATION_VARIANTS, SUB, 8, 2, 400, 3, STAGNATION)
    sub = grid.record()["netlists"][0].split(" [")[0]
    assert grid.record()["netlists"] == [f"{sub} [monitor_on=0 cycle_on=0]", f"{sub} [monitor_on=1 cycle_on=0]",
                                         f"{sub} [monitor_on=1 cycle_on=1]"]
    assert grid.record()["seed_key"] == "subsumption.net"
    expected = [
        {"netlist": netlist, "scenario": "stagnation.yaml", "robots": 8, "seed": seed, "steps_limit": 400,
         "finished": False, "steps": 400, "box_displacement": travel, "box_displacement_at_404": travel,
         "collisions": collisions, "events": dict(zip(("stall.done", "cycling", "panic"), events)),
         "cyclic_windows": cyclic, "windows": 32, "label": label}
        for label, netlist, seed, travel, collisions, events, cyclic in TEXT_COPY_TRIALS
    ]
    assert run_grid(grid, workers=2) == expected  # switches go to the pool's workers as a plain argument
