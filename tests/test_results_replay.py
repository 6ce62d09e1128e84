"""The committed results replay: a sample of docs/results/ trials, rerun here, must match exactly.

A trial is a pure function of its arguments for one set of versions only:
pymunk 7.3.1 and 7.4.0 give different 9-, 11- and 19-robot trials (7.4.0's
Munk2D updates its shape tree in another order, so the contact solver sums in
another order).  Each results file records the versions that made it
(``logicbots.provenance``); a replay that differs fails naming the recorded
versions this environment does not have.  The sample is the cheapest trials
of each file, and in ``box_push.json`` of the 9-, 11- and 19-robot cells those
that 7.3.1 and 7.4.0 play differently, so the test tells those releases apart.
"""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path

import pytest

from logicbots.experiment import run_trial
from logicbots.provenance import FIELDS, differences

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "results"
FILES = ("box_push.json", "stagnation.json", "cycles.json", "paper_notes_speeds/box_push.json",
         "paper_notes_speeds/stagnation.json", "paper_notes_speeds/cycles.json")

#: (results file, label or netlist, robots, seed) of the trials replayed.
SAMPLE = (
    ("box_push.json", "subsumption.net", 5, 600546294),
    ("box_push.json", "avoid_goal_find.net", 9, 2062726360),
    ("box_push.json", "subsumption.net", 9, 2817936517),
    ("box_push.json", "avoid_goal_find.net", 11, 389347988),
    ("box_push.json", "subsumption.net", 11, 1440263842),
    ("box_push.json", "avoid_goal_find.net", 19, 3490906395),
    ("box_push.json", "subsumption.net", 19, 1589745505),
    ("stagnation.json", "monitor on", 8, 981674226),
    ("cycles.json", "cycle detector on", 5, 2845950167),
    ("paper_notes_speeds/box_push.json", "subsumption.net", 11, 3008269881),
    ("paper_notes_speeds/stagnation.json", "monitor on", 8, 2617589606),
    ("paper_notes_speeds/cycles.json", "cycle detector on", 5, 2845950167),
)


@cache
def _results(name: str) -> dict:
    return json.loads((RESULTS / name).read_text(encoding="utf-8"))


def _trial(record: dict, label: str, robots: int, seed: int) -> dict:
    found = [t for t in record["trials"]
             if (t.get("label") or t["netlist"]) == label and t["robots"] == robots and t["seed"] == seed]
    assert len(found) == 1, f"no single trial ({label}, {robots} robots, seed {seed}) in the file: update SAMPLE"
    return found[0]


def _netlist(grid: dict, trial: dict) -> tuple[str, dict[str, int]]:
    """The netlist the trial ran and its switches: the grid's file, or a variant's ``path [switch=value ...]``."""
    if "label" in trial:
        source = grid["netlists"][grid["labels"].index(trial["label"])]
        path, switches = re.fullmatch(r"(.+) \[(.*)\]", source).groups()
        values = dict(item.split("=") for item in switches.split())
        return str(ROOT / path), {k: int(v) for k, v in values.items()}
    (path,) = [p for p in grid["netlists"] if Path(p).name == trial["netlist"]]
    return str(ROOT / path), {}


@pytest.mark.parametrize(("name", "label", "robots", "seed"), SAMPLE,
                         ids=[f"{n.removesuffix('.json')}-{lab}-{r}-{s}" for n, lab, r, s in SAMPLE])
def test_committed_trial_replays_exactly(name, label, robots, seed):
    record = _results(name)
    trial = _trial(record, label, robots, seed)
    grid = record["summary"]["grid"]
    scenario = str(ROOT / grid["scenario"]) if grid["scenario"] else None
    netlist, switches = _netlist(grid, trial)
    got = run_trial(netlist, scenario, robots, seed, trial["steps_limit"], switches=switches)
    if "label" in trial:
        got["label"] = trial["label"]
    if got != trial:
        changed = "; ".join(f"{k} recorded {trial.get(k)!r}, now {got.get(k)!r}"
                            for k in sorted(set(trial) | set(got)) if trial.get(k) != got.get(k))
        versions = differences(record.get("provenance"))
        pytest.fail(
            f"docs/results/{name}: trial ({label}, {robots} robots, seed {seed}) no longer replays: {changed}. "
            + ("Versions that differ from the ones that made the file: " + "; ".join(versions) if versions
               else "No recorded version differs from this environment: the code's behaviour changed.")
        )


def test_every_results_file_records_what_made_it_under_the_pinned_pymunk():
    pin = re.search(r'"pymunk==([^"]+)"', (ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert pin, "pyproject.toml pins no exact pymunk"
    for name in FILES:
        made = _results(name).get("provenance")
        assert made and set(made) == set(FIELDS), f"docs/results/{name} records no provenance"
        assert made["pymunk"] == pin.group(1), (
            f"docs/results/{name} was made with pymunk {made['pymunk']}, pyproject.toml pins {pin.group(1)}")
