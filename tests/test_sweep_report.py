"""``logicbots sweep report``: our Tables 2 and 3 beside the paper's, Spearman's rho and its bootstrap.

The results files here are made directly through the store's API with
synthetic trial rows (the numbers chosen per cell), so every value the
report prints can be checked against a hand count.
"""

from __future__ import annotations

import csv
import importlib.resources
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from logicbots.cli import main
from logicbots.sweep import report as rep
from logicbots.sweep.grid import Job
from logicbots.sweep.paper import PaperTables, paper_tables
from logicbots.sweep.report import build_report, json_report, load_results, text_report, write_report
from logicbots.sweep.stats import average_ranks, bootstrap_spearman, percentile_interval, spearman
from logicbots.sweep.store import open_store

ROOT = Path(__file__).resolve().parent.parent
PAPER = paper_tables()
LIMIT = 1000


def make_results(path: Path, trials: dict, others: dict | None = None, grid: dict | None = None) -> Path:
    """A results file whose cell (quality, robots) holds ``trials[(q, n)]``: a list of steps, None = failed.

    ``others`` adds scenario axes: {key: [values]}, every cell repeated for each value (the same trials).
    """
    others = others or {}
    qualities = sorted({q for q, _ in trials}, reverse=True)
    robots = sorted({n for _, n in trials})
    spec = {"netlists": ["netlists/aln_box_pushing.net"], "scenario": None, "aln": {"arbiters": "per-trial"},
            "grid": grid or {"aln_quality": qualities, "robots": robots, **others},
            "trials": max(map(len, trials.values())), "steps": LIMIT, "seed": 0}
    axes = ("netlist", "aln_quality", "robots", *others)
    combos = [()]
    for key, values in others.items():
        combos = [c + ((key, v),) for c in combos for v in values]
    with open_store(path, spec, axes, resume=False) as store:
        store.db.execute("PRAGMA synchronous=OFF")  # a test file: no fsync per row (1,320 rows)
        for (q, n), steps in trials.items():
            for combo in combos:
                cell = (("netlist", "aln_box_pushing.net"), ("aln_quality", q), ("robots", n), *combo)
                for t, s in enumerate(steps):
                    result = {"finished": s is not None, "steps": LIMIT if s is None else s,
                              "box_displacement": 1.0, "events": {}}
                    store.add(Job(0, cell, t, 1000 + t, {}), result, 0.01, "0.1.0+test")
    return path


def with_failures(failures, trials: int = 15, steps: int = 400) -> dict:
    """The paper's grid, cell (q, n) failing ``failures(q, n)`` of ``trials`` (the first ones), the rest finishing."""
    return {key: [None] * failures(*key) + [steps] * (trials - failures(*key)) for key in PAPER.failures}


def report_of(path: Path, **kw) -> rep.Report:
    spec, rows = load_results(path)
    return build_report(str(path), spec, rows, made_by=rep.load_provenance(path), **kw)


# ---- Spearman ----------------------------------------------------------------------------------

def test_average_ranks_share_the_mean_of_the_ranks_a_tie_spans():
    assert average_ranks(np.array([10, 20, 20, 30])).tolist() == [1, 2.5, 2.5, 4]
    assert average_ranks(np.array([[3, 1, 1, 1], [5, 4, 3, 2]])).tolist() == [[4, 2, 2, 2], [4, 3, 2, 1]]


def test_spearman_of_a_hand_computed_example_with_ties():
    # ranks (1, 2.5, 2.5, 4) and (1, 3, 2, 4); deviations (-1.5, 0, 0, 1.5) and (-1.5, .5, -.5, 1.5):
    # sum of products 4.5, sums of squares 4.5 and 5 -> 4.5 / sqrt(22.5) = 3 / sqrt(10)
    assert spearman(np.array([1, 2, 2, 3]), np.array([1, 3, 2, 4])) == pytest.approx(3 / math.sqrt(10))
    # y's ranks (1, 2, 3.5, 5, 3.5): deviations from 3 are (-2, -1, .5, 2, .5) against (-2, -1, 0, 1, 2)
    assert spearman(np.array([1, 2, 3, 4, 5]), np.array([5, 6, 7, 8, 7])) == pytest.approx(8 / math.sqrt(10 * 9.5))
    assert math.isnan(spearman(np.array([2, 2, 2]), np.array([1, 2, 3])))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.integers(0, 4), min_size=5, max_size=5), min_size=1, max_size=6))
def test_average_ranks_equal_the_definition(rows):
    """Rank = values below + (values equal, itself included, + 1) / 2 — counted, not sorted."""
    x = np.array(rows)
    naive = [[sum(v < a for v in r) + (sum(v == a for v in r) + 1) / 2 for a in r] for r in rows]
    assert average_ranks(x).tolist() == naive


def test_bootstrap_rows_are_rho_of_each_resample_and_the_interval_is_central():
    rng = np.random.default_rng(3)
    outcomes = [np.array([1, 0, 0]), np.array([1, 1, 0, 0]), np.array([0, 0, 1])]
    boot = bootstrap_spearman(outcomes, np.array([2.0, 3.0, 1.0]), 400, rng)
    assert boot.shape == (400,) and np.nanmax(boot) <= 1 and np.nanmin(boot) >= -1
    rng = np.random.default_rng(3)  # the same draws, redone one resample by hand
    picks = [rng.integers(0, len(o), size=(400, len(o))) for o in outcomes]
    hand = [spearman(np.array([o[p[i]].mean() for o, p in zip(outcomes, picks)]), np.array([2.0, 3.0, 1.0]))
            for i in range(400)]
    assert np.allclose(boot, hand, equal_nan=True) and 100 < np.isfinite(boot).sum() < 400
    assert percentile_interval(np.array([np.nan, *range(101)])) == pytest.approx((2.5, 97.5))
    assert percentile_interval(np.array([np.nan])) is None


# ---- the paper's tables ------------------------------------------------------------------------

def test_the_shipped_paper_tables_are_docs_paper_and_read_whole():
    for name in ("table2_avg_steps.csv", "table3_failures_of_15.csv"):
        shipped = (importlib.resources.files("logicbots.sweep") / "paper" / name).read_bytes()
        assert shipped == (ROOT / "docs" / "paper" / name).read_bytes()
    assert PAPER.qualities == tuple(range(32, 21, -1)) and PAPER.robots == (5, 7, 9, 11, 13, 15, 17, 19)
    assert len(PAPER.failures) == len(PAPER.mean_steps) == 88
    assert PAPER.mean_steps[(32, 5)] == 399 and PAPER.mean_steps[(26, 5)] is None and PAPER.failures[(22, 13)] == 11
    assert all((PAPER.mean_steps[k] is None) == (PAPER.failures[k] == 15) for k in PAPER.failures)


# ---- the tables ----------------------------------------------------------------------------------

def test_a_cells_mean_is_over_its_finished_trials_and_na_when_all_failed(tmp_path):
    path = make_results(tmp_path / "r.sqlite", {(32, 5): [100, 300, None], (32, 7): [None, None, None],
                                                (31, 5): [250, 251, 252], (31, 7): [None, 90, None]})
    report = report_of(path, resamples=0)
    (table,) = report.tables
    assert table.qualities == (32, 31) and table.robots == (5, 7)
    assert table.cells[(32, 5)].mean_steps == 200 and table.cells[(32, 5)].failures == 1
    assert table.cells[(32, 7)].mean_steps is None and table.cells[(32, 7)].failures == 3
    assert table.cells[(31, 7)].mean_steps == 90 and table.cells[(31, 5)].mean_steps == 251
    text = text_report(report)
    lines = [line.split() for line in text.splitlines()]
    assert ["32", "200", "N/A", "|", "32", "399", "372"] in lines  # ours | the paper's, row 32
    assert "undefined over 4 shared cells" in text  # the paper's four cells are all 0 failures
    assert "Table 3: failures in 3 trials" in text
    out = tmp_path / "out"
    write_report(report, out)
    with open(out / "table2.csv") as fh:
        assert list(csv.reader(fh)) == [["aln_quality", "n5", "n7"], ["32", "200.0", "NA"], ["31", "251.0", "90.0"]]
    with open(out / "table3.csv") as fh:
        assert list(csv.reader(fh)) == [["aln_quality", "n5", "n7"], ["32", "1", "3"], ["31", "0", "2"]]


def test_rho_is_1_when_our_failures_are_the_papers_and_minus_1_when_reversed(tmp_path):
    same = report_of(make_results(tmp_path / "same.sqlite", with_failures(lambda q, n: PAPER.failures[(q, n)])),
                     resamples=200)
    (a,) = [t.agreement for t in same.tables]
    assert a.cells == 88 and a.rho == pytest.approx(1.0)
    assert a.interval[0] <= a.interval[1] <= 1.0
    rev = report_of(make_results(tmp_path / "rev.sqlite", with_failures(lambda q, n: 15 - PAPER.failures[(q, n)])),
                    resamples=0)
    assert rev.tables[0].agreement.rho == pytest.approx(-1.0) and rev.tables[0].agreement.interval is None


def test_a_permuted_table_gives_the_textbook_rho(tmp_path):
    """Distinct reference values, two adjacent ranks swapped: rho = 1 - 6 * 2 / (n (n^2 - 1))."""
    keys = [(q, n) for q in (32, 31, 30) for n in (5, 7)]
    paper = PaperTables((32, 31, 30), (5, 7), {k: 300.0 for k in keys}, dict(zip(keys, range(6))))
    ours = dict(zip(keys, [0, 1, 2, 3, 5, 4]))
    path = make_results(tmp_path / "r.sqlite", {k: [None] * f + [400] * (15 - f) for k, f in ours.items()})
    spec, rows = load_results(path)
    a = build_report(str(path), spec, rows, resamples=0, paper=paper).tables[0].agreement
    assert a.rho == pytest.approx(1 - 12 / (6 * 35))


def test_a_cell_that_ran_other_than_15_trials_enters_scaled_to_15(tmp_path):
    trials = with_failures(lambda q, n: PAPER.failures[(q, n)])
    trials[(27, 9)] = [None] * 16 + [400] * 14  # 30 trials, 16 failures: 8 of 15, the paper's count
    trials[(32, 5)] = [400] * 7  # a sweep still running: 7 trials so far
    report = report_of(make_results(tmp_path / "r.sqlite", trials), resamples=0)
    table = report.tables[0]
    assert table.agreement.rho == pytest.approx(1.0)
    assert table.uniform_trials() is None
    cell = next(c for c in json_report(report)["tables"][0]["cells"] if (c["aln_quality"], c["robots"]) == (27, 9))
    assert (cell["failures"], cell["trials"], cell["failures_per_15"], cell["paper_failures"]) == (16, 30, 8, 8)
    text = text_report(report)
    assert "Table 3: failures of the trials run (failures/trials)" in text and "16/30" in text


def test_the_bootstrap_is_reproducible_and_its_interval_is_central_in_the_resamples(tmp_path):
    rng = np.random.default_rng(11)  # our failures: the paper's, plus or minus up to 2
    noisy = {k: int(np.clip(f + rng.integers(-2, 3), 0, 15)) for k, f in PAPER.failures.items()}
    path = make_results(tmp_path / "r.sqlite", with_failures(lambda q, n: noisy[(q, n)]))
    a = report_of(path, resamples=500, seed=7).tables[0].agreement
    again = report_of(path, resamples=500, seed=7).tables[0].agreement
    other = report_of(path, resamples=500, seed=8).tables[0].agreement
    assert a == again and a.interval != other.interval
    assert a.rho == pytest.approx(spearman(np.array([noisy[k] for k in PAPER.failures], dtype=float),
                                           np.array(list(PAPER.failures.values()), dtype=float)))
    low, high = a.interval
    assert -1 <= low < a.median < high <= 1 and a.resamples == 500 and a.undefined == 0


def test_resampling_attenuates_rho_so_the_percentile_interval_sits_below_it(tmp_path):
    """What the report warns of: trials drawn from the paper's own failure rates, rho above the whole interval."""
    rng = np.random.default_rng(0)
    trials = {k: [None if rng.random() < f / 15 else 400 for _ in range(15)] for k, f in PAPER.failures.items()}
    a = report_of(make_results(tmp_path / "r.sqlite", trials), resamples=1000).tables[0].agreement
    assert a.rho > 0.9 and a.median < a.rho and a.interval[1] < a.rho


def test_a_sweep_still_running_shows_its_whole_grid_with_the_cells_not_run_yet(tmp_path):
    path = make_results(tmp_path / "r.sqlite", {(32, 5): [100, None]},
                        grid={"aln_quality": [32, 31], "robots": [5, 7]})
    (table,) = report_of(path).tables
    assert table.qualities == (32, 31) and table.robots == (5, 7) and list(table.cells) == [(32, 5)]
    lines = [line.split() for line in text_report(report_of(path)).splitlines()]
    assert ["32", "100", "-", "|", "32", "399", "372"] in lines and ["31", "-", "-", "|", "31", "0", "0"] in lines


def test_other_axes_give_a_table_per_value_and_their_own_files(tmp_path):
    path = make_results(tmp_path / "r.sqlite", {(32, 5): [100, None], (31, 5): [None, None]},
                        others={"box.friction": [10, 40]})
    report = report_of(path, resamples=50)
    assert [t.group for t in report.tables] == [(("netlist", "aln_box_pushing.net"), ("box.friction", 10)),
                                                (("netlist", "aln_box_pushing.net"), ("box.friction", 40))]
    assert rep.report_files(report) == ["sweep_report.md", *(f"{s}_box.friction={v}.{e}" for v in (10, 40)
                                                             for s, e in (("table2", "csv"), ("table3", "csv"),
                                                                          ("trials", "csv"), ("table2", "png"),
                                                                          ("table3", "png")))]
    assert "== netlist=aln_box_pushing.net, box.friction=40 ==" in text_report(report)


def test_a_sweep_without_aln_quality_has_one_row_per_netlist_and_no_comparison(tmp_path):
    spec = {"netlists": ["netlists/subsumption.net"], "scenario": None, "aln": None,
            "grid": {"robots": [3, 5]}, "trials": 2, "steps": 60, "seed": 0}
    with open_store(tmp_path / "r.sqlite", spec, ("netlist", "robots"), resume=False) as store:
        for n in (3, 5):
            for t in range(2):
                store.add(Job(0, (("netlist", "subsumption.net"), ("robots", n)), t, t, {}),
                          {"finished": t == 0, "steps": 30 if t == 0 else 60, "box_displacement": 0.0,
                           "events": {}}, 0.01, "v")
    report = report_of(tmp_path / "r.sqlite")
    (table,) = report.tables
    assert table.agreement is None and table.qualities == (None,)
    assert table.cells[(None, 5)].mean_steps == 30 and table.cells[(None, 5)].failures == 1
    text = text_report(report)
    assert "this sweep has no aln_quality axis" in text and "Spearman" not in text
    assert ["subsumption.net", "30", "30"] in [line.split() for line in text.splitlines()]


# ---- the command -------------------------------------------------------------------------------

def test_sweep_report_prints_the_tables_and_only_them(tmp_path, capsys):
    path = make_results(tmp_path / "r.sqlite", with_failures(lambda q, n: PAPER.failures[(q, n)]))
    assert main(["sweep", "report", str(path), "--bootstrap", "100"]) == 0
    out, err = capsys.readouterr()
    assert out == text_report(report_of(path, resamples=100)) and err == ""
    assert "over 88 cells: 1.000" in out
    assert main(["sweep", "report", str(path), "--json", "--bootstrap", "100", "--bootstrap-seed", "5"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc == json.loads(json.dumps(json_report(report_of(path, resamples=100, seed=5))))
    assert doc["tables"][0]["spearman"]["rho"] == pytest.approx(1.0) and len(doc["tables"][0]["cells"]) == 88


def test_sweep_report_writes_its_files_together_and_checks_the_folder_first(tmp_path, capsys, monkeypatch):
    path = make_results(tmp_path / "r.sqlite", {(32, 5): [100, None], (31, 5): [None, None]})
    out = tmp_path / "out"
    assert main(["sweep", "report", str(path), "-o", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    names = ["sweep_report.md", "table2.csv", "table3.csv", "trials.csv", "table2.png", "table3.png"]
    assert sorted(p.name for p in out.iterdir()) == sorted(names)
    assert doc["files"] == [str(out / n) for n in names]
    assert all((out / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names if n.endswith(".png"))
    page = (out / "sweep_report.md").read_text()
    assert "![Table 3, ours beside the paper's](table3.png)" in page and "| 32 | 200 |" not in page
    assert "| 32 | 100 |" in page and "| 31 | N/A |" in page
    before = {n: (out / n).read_bytes() for n in names}

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(rep, "plot_heatmaps", broken)
    assert main(["sweep", "report", str(path), "-o", str(out)]) == 1
    assert "No space left on device" in capsys.readouterr().err
    assert {n: (out / n).read_bytes() for n in names} == before  # old report whole, no temporary left
    assert sorted(p.name for p in out.iterdir()) == sorted(names)
    (tmp_path / "afile").write_text("x")
    assert main(["sweep", "report", str(path), "-o", str(tmp_path / "afile")]) == 1
    assert "cannot write to" in capsys.readouterr().err


@pytest.mark.parametrize("setup, message", [
    (lambda d: d / "missing.sqlite", "no such file"),
    (lambda d: (d / "x.sqlite").write_text("not sqlite") and d / "x.sqlite", "not a sweep results file"),
])
def test_what_is_not_a_results_file_is_one_line_and_exit_1(tmp_path, capsys, setup, message):
    assert main(["sweep", "report", str(setup(tmp_path))]) == 1
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_an_empty_results_file_and_bad_options_are_refused(tmp_path, capsys):
    spec = {"netlists": ["a.net"], "scenario": None, "aln": None, "grid": {"robots": [3]}, "trials": 1,
            "steps": 10, "seed": 0}
    open_store(tmp_path / "e.sqlite", spec, ("netlist", "robots"), resume=False).close()
    assert main(["sweep", "report", str(tmp_path / "e.sqlite")]) == 1
    assert "no trials yet" in capsys.readouterr().err
    path = make_results(tmp_path / "r.sqlite", {(32, 5): [100]})
    assert main(["sweep", "report", str(path), "--bootstrap", "100001"]) == 1
    assert "--bootstrap must be 0 to 100,000, got 100,001" in capsys.readouterr().err
    assert main(["sweep", "report", str(path), "--bootstrap-seed", "-1"]) == 1
    assert "--bootstrap-seed must be >= 0" in capsys.readouterr().err
