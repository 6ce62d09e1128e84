"""The committed paper-tables results (docs/results/paper_tables/) replay, and the README says what they hold.

Each results file is ``logicbots sweep paper-tables -o FILE --seed S``: the
paper's grid (ALN quality 32-22 × 5-19 robots × 15 trials, 1,000 steps)
with our controller and an arbiter trained per trial.  A sample of its
trials is rerun here one at a time (``run_trial``: the lone run, not the
batches that made the file), the committed report must be what ``sweep
report`` makes of the file now, and every figure the README quotes from it
(ρ for each base seed, the failures at 32/32 in every population) is
recomputed from the file.
"""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path

import pytest

from logicbots.provenance import differences
from logicbots.resources import resolve_spec
from logicbots.sweep.paper import paper_tables
from logicbots.sweep.report import build_report, load_provenance, load_results, text_report, write_report
from logicbots.sweep.spec import load_spec, normalised
from logicbots.sweep.trial import run_trial

ROOT = Path(__file__).resolve().parent.parent
FOLDER = ROOT / "docs" / "results" / "paper_tables"
README = ROOT / "README.md"
#: The committed results files, by base seed, and the folders of their reports (``sweep report FILE -o FOLDER``).
SEEDS = {0: FOLDER / "seed0.sqlite", 1: FOLDER / "seed1.sqlite"}
REPORTS = {0: FOLDER, 1: FOLDER / "seed1"}
#: (quality, robots) cells whose first two trials are replayed from each file.
REPLAYED = ((32, 5), (31, 19), (27, 11), (22, 7))

PAPER = paper_tables()

pytestmark = pytest.mark.skipif(not FOLDER.is_dir(), reason="docs/ is not shipped: run from the checkout")


@cache
def _results(seed: int) -> tuple[dict, list[dict]]:
    return load_results(SEEDS[seed])


def _report(seed: int, resamples: int = 0):
    spec, rows = _results(seed)
    return build_report(str(SEEDS[seed].relative_to(ROOT)), spec, rows, resamples, made_by=load_provenance(SEEDS[seed]))


def _samples() -> list[tuple[int, int, int, int]]:
    return [(seed, q, n, t) for seed in SEEDS for q, n in REPLAYED for t in (0, 1)]


@cache
def _jobs(seed: int) -> dict:
    """The built-in spec's jobs from base seed ``seed`` by (quality, robots, trial); its record must be the file's."""
    spec = load_spec(resolve_spec("paper-tables")).with_seed(seed)
    assert normalised(spec) == _results(seed)[0], f"{SEEDS[seed].name} was not made by the built-in paper-tables spec"
    return {(j.params["aln_quality"], j.params["robots"], j.trial): j for j in spec.grid.jobs()}


@pytest.mark.parametrize(("seed", "quality", "robots", "trial"), _samples(),
                         ids=[f"seed{s}-q{q}-n{n}-t{t}" for s, q, n, t in _samples()])
def test_a_committed_paper_tables_trial_replays_alone(seed, quality, robots, trial):
    _, rows = _results(seed)
    (row,) = [r for r in rows if (r["aln_quality"], r["robots"], r["trial"]) == (quality, robots, trial)]
    recorded = json.loads(row["result"])
    job = _jobs(seed)[(quality, robots, trial)]
    assert job.seed == row["seed"]
    got = run_trial(**job.kwargs)
    if got != recorded:
        changed = "; ".join(f"{k} recorded {recorded.get(k)!r}, now {got.get(k)!r}"
                            for k in sorted(set(recorded) | set(got)) if recorded.get(k) != got.get(k))
        versions = differences(load_provenance(SEEDS[seed]))
        pytest.fail(f"{SEEDS[seed].name}: trial {trial} of (quality {quality}, {robots} robots) no longer replays: "
                    f"{changed}. " + ("Versions that differ: " + "; ".join(versions) if versions
                                      else "No recorded version differs: the code's behaviour changed."))


def test_the_files_hold_the_whole_grid_under_the_pinned_pymunk():
    pin = re.search(r'"pymunk==([^"]+)"', (ROOT / "pyproject.toml").read_text(encoding="utf-8")).group(1)
    for seed, path in SEEDS.items():
        spec, rows = _results(seed)
        assert spec["seed"] == seed and spec["trials"] == 15 and spec["steps"] == 1000
        assert len(rows) == 11 * 8 * 15
        assert load_provenance(path)["pymunk"] == pin


@pytest.mark.parametrize("seed", sorted(SEEDS))
def test_the_committed_report_is_what_sweep_report_makes_of_the_file(seed, tmp_path):
    # The page (but its last line: which code wrote it) and the CSV tables, byte for byte; not the PNGs,
    # whose bytes depend on matplotlib's version.
    page = (REPORTS[seed] / "sweep_report.md").read_text(encoding="utf-8")
    resamples = int(re.search(r"(\d+) resamples", page).group(1))
    written = write_report(_report(seed, resamples), tmp_path)
    for name in (Path(w).name for w in written):
        if name.endswith(".csv"):
            assert (tmp_path / name).read_bytes() == (REPORTS[seed] / name).read_bytes(), name
    made = (tmp_path / "sweep_report.md").read_text(encoding="utf-8")
    assert made.rsplit("Report made by", 1)[0] == page.rsplit("Report made by", 1)[0]


def test_the_readme_quotes_the_files_rho_and_failures():
    text = README.read_text(encoding="utf-8")
    for seed in SEEDS:
        rho = _report(seed).tables[0].agreement.rho
        assert f"ρ = {rho:.3f} (base seed {seed})" in text, f"README does not quote seed {seed}'s rho {rho:.3f}"
    populations = (5, 7, 9, 11, 13, 15, 17, 19)
    at_32 = {seed: [_report(seed).tables[0].cells[(32, n)].failures for n in populations] for seed in SEEDS}
    assert at_32[0] == [0] * 8  # "no trial fails in any population with base seed 0"
    assert at_32[1] == [1, 1, 0, 0, 0, 0, 0, 0]  # "one of 15 fails at 5 robots and one at 7"
    assert "no trial fails in any population with base seed 0" in text and "one of 15 fails at 5 robots and one at 7" in text


def test_the_readme_shows_seed_0s_table_3_as_the_report_prints_it():
    text = README.read_text(encoding="utf-8")
    printed = text_report(_report(0))
    block = printed[printed.index("Table 3: failures in 15 trials"):].split("\n")[1:14]
    for line in block:
        assert line in text, f"README's Table 3 lacks the report's line {line!r}"


def test_the_readme_says_where_ours_differ_with_the_files_figures():
    cells = _report(0).tables[0].cells
    populations = (5, 7, 9, 11, 13, 15, 17, 19)
    low = [cells[(q, n)].failures for q in (22, 23) for n in populations]
    paper_low = [PAPER.failures[(q, n)] for q in (22, 23) for n in populations]
    text = README.read_text(encoding="utf-8")
    assert f"ours\n  {min(low)}–{max(low)} of 15, the paper's {min(paper_low)}–{max(paper_low)}" in text
    assert [cells[(q, 5)].failures for q in (31, 30)] == [5, 8] and [PAPER.failures[(q, 5)] for q in (31, 30)] == [0, 2]
    assert round(cells[(32, 5)].mean_steps) == 526 and PAPER.mean_steps[(32, 5)] == 399
    steps = [c.mean_steps for c in cells.values() if c.mean_steps is not None]
    assert (round(min(steps)), round(max(steps))) == (340, 750)
    ratio = {n: cells[(32, n)].mean_steps / PAPER.mean_steps[(32, n)] for n in populations}
    assert min(ratio, key=ratio.get) == 17 and round(1 - ratio[17], 2) == 0.06
    assert max(ratio, key=ratio.get) == 15 and round(ratio[15] - 1, 2) == 0.45
