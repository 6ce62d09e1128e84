"""``logicbots experiment``: seeding, the process pool, reports, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from logicbots.cli import main
from logicbots.errors import LogicbotsError
from logicbots.experiment import (
    Grid,
    box_push_table,
    fig6_comparison,
    run_grid,
    run_trial,
    summarise,
    trial_seed,
    write_box_push_report,
)

ROOT = Path(__file__).resolve().parent.parent
AGF = str(ROOT / "netlists" / "avoid_goal_find.net")
SUB = str(ROOT / "netlists" / "subsumption.net")


def test_trial_seeds_are_deterministic_and_distinct():
    assert trial_seed(0, "a.net", 5, 0) == trial_seed(0, "/elsewhere/a.net", 5, 0)  # the name, not the path
    seeds = {trial_seed(b, nl, n, t) for b in (0, 1) for nl in ("a.net", "b.net") for n in (5, 7) for t in range(5)}
    assert len(seeds) == 2 * 2 * 2 * 5
    assert all(0 <= s < 2**32 for s in seeds)


def test_run_trial_is_a_pure_function_of_its_arguments():
    a = run_trial(SUB, None, 3, 42, 120)
    b = run_trial(SUB, None, 3, 42, 120)
    assert a == b
    assert a["steps"] == 120 and a["robots"] == 3 and not a["finished"]
    assert set(a["events"]) == {"stall.done", "cycling", "panic"}
    assert run_trial(AGF, None, 3, 42, 120)["events"] == {}  # no monitor nets in the hardware robot


def test_the_pool_gives_the_same_results_as_one_process():
    grid = Grid((AGF, SUB), (2, 3), 2, 60, base_seed=5)
    assert len(grid.jobs()) == 2 * 2 * 2
    one = run_grid(grid, workers=1)
    two = run_grid(grid, workers=2)
    assert one == two
    assert [(r["netlist"], r["robots"]) for r in one[:4]] == [("avoid_goal_find.net", 2)] * 2 + [("avoid_goal_find.net", 3)] * 2


def test_summary_counts_finishes_and_averages_finished_steps_only():
    rs = [
        {"netlist": "x.net", "robots": 5, "finished": True, "steps": 300, "box_displacement": 20.0, "events": {"panic": 2}},
        {"netlist": "x.net", "robots": 5, "finished": True, "steps": 500, "box_displacement": 21.0, "events": {"panic": 0}},
        {"netlist": "x.net", "robots": 5, "finished": False, "steps": 1000, "box_displacement": 3.0, "events": {"panic": 4}},
    ]
    (cell,) = summarise(rs)
    assert (cell.finished, cell.trials, cell.mean_steps) == (2, 3, 400.0)
    assert cell.events == {"panic": 2.0} and cell.rate == pytest.approx(2 / 3)
    table = box_push_table([cell], 1000)
    assert "| 5 | 2/3 (67%) | 400 | 399 |" in table  # with the paper's Table 2 (32/32) beside it


def test_fig6_comparison_converts_units():
    rs = [{"netlist": "x.net", "robots": 5, "box_displacement_at_404": 6.5, "finished": False, "steps": 1000},
          {"netlist": "x.net", "robots": 5, "box_displacement_at_404": 7.5, "finished": True, "steps": 300},
          {"netlist": "x.net", "robots": 7, "box_displacement_at_404": 99.0, "finished": True, "steps": 100}]
    f = fig6_comparison(rs, 10.0)
    assert f["paper_diameters"] == 13.0
    assert f["ours"] == {"x.net": {"runs": 2, "mean_diameters": 7.0, "median_diameters": 7.0,
                                   "mean_units": 70.0, "finished_by_404": 1}}


def test_report_writes_table_plot_and_json(tmp_path):
    grid = Grid((AGF,), (2,), 2, 40, base_seed=1)
    results = run_grid(grid, workers=1)
    write_box_push_report(results, tmp_path, grid, 10.0)
    md = (tmp_path / "box_push.md").read_text()
    assert "| 2 | 0/2 (0%) | — |  |" in md and "box_push.png" in md
    assert (tmp_path / "box_push.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((tmp_path / "box_push.json").read_text())
    assert len(data["trials"]) == 2


def test_cli_box_push_small(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["experiment", "box-push", "--robots", "2", "--seeds", "1", "--steps", "30", "--workers", "1",
                 "--netlists", AGF, "-o", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["cells"][0]["robots"] == 2 and data["cells"][0]["trials"] == 1
    assert (out / "box_push.md").exists() and (out / "box_push.png").exists()


def test_cli_rejects_bad_robot_lists(capsys):
    with pytest.raises(SystemExit):
        main(["experiment", "box-push", "--robots", "5,x"])
    assert "comma-separated whole numbers" in capsys.readouterr().err


def test_cli_stagnation_small(tmp_path, capsys):
    assert main(["experiment", "stagnation", "--seeds", "1", "--steps", "30", "--workers", "1",
                 "-o", str(tmp_path)]) == 0
    md = (tmp_path / "stagnation.md").read_text()
    assert "| monitor off | 8 |" in md and "| monitor on | 8 |" in md


def test_cli_cycles_small(tmp_path, capsys):
    assert main(["experiment", "cycles", "--robots", "2", "--seeds", "1", "--steps", "120", "--workers", "1",
                 "-o", str(tmp_path)]) == 0
    md = (tmp_path / "cycles.md").read_text()
    assert "| cycle detector off | 2 |" in md and "| cycle detector on | 2 |" in md


def test_trial_reports_the_cyclic_window_metric():
    r = run_trial(SUB, None, 2, 3, 300)
    assert r["windows"] == 2 * 3 and 0 <= r["cyclic_windows"] <= r["windows"]
