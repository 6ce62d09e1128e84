"""The docs claim only what the paper says, and say where our choices are ours.

These tests keep the repository self-contained (no citation of notes that are
not in it), keep the paper's Tables 2-3 in ``docs/paper/`` faithful to what
the docs say about them, and keep ``docs/paper_vs_ours.md`` from going stale
when a default, a netlist constant or a scenario key changes.
"""

from __future__ import annotations

import csv
import dataclasses
import re
from pathlib import Path

import pytest
import yaml

from logicbots.experiment import Cell, box_push_table, paper_row
from logicbots.lang import load_netlist
from logicbots.world import default_scenario

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "docs" / "paper"
PAGE = ROOT / "docs" / "paper_vs_ours.md"
QUALITIES = list(range(32, 21, -1))
POPULATIONS = [5, 7, 9, 11, 13, 15, 17, 19]
TEXT_SUFFIXES = {".py", ".md", ".net", ".yaml", ".yml", ".toml", ".txt", ".pld", ".pds", ".cfg"}
SKIP_DIRS = {".git", "build", "dist", "__pycache__", ".pytest_cache", ".hypothesis"}

pytestmark = pytest.mark.skipif(not PAGE.is_file(), reason="docs/ is not shipped: run from the checkout")


def repo_text_files() -> list[Path]:
    """Every text file of the checkout we write ourselves (not this test: it names what it bans)."""
    out = []
    for p in ROOT.rglob("*"):
        parts = set(p.relative_to(ROOT).parts)
        if p.suffix in TEXT_SUFFIXES and p.is_file() and not parts & SKIP_DIRS \
                and not any(part.endswith(".egg-info") for part in parts) and p != Path(__file__).resolve():
            out.append(p)
    return out


def hits(pattern: re.Pattern[str]) -> list[str]:
    found = []
    for p in repo_text_files():
        for n, line in enumerate(p.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if pattern.search(line):
                found.append(f"{p.relative_to(ROOT)}:{n}: {line.strip()}")
    return found


# ---------------------------------------------------------------- self-contained


def test_the_scan_sees_the_repository():
    names = {str(p.relative_to(ROOT)) for p in repo_text_files()}
    assert {"README.md", "netlists/subsumption.net", "logicbots/world/default.yaml", "docs/paper_vs_ours.md"} <= names


def test_no_file_cites_notes_outside_the_repository():
    # The design notes and the paper notes the project started from are not in
    # the repository: a fact is restated with its real source instead.
    banned = re.compile(r"\b(" + "DESIGN" + "|" + "NOTES" + r")(\.md)?\b|" + "shared" + r"/paper")
    assert hits(banned) == []


@pytest.mark.parametrize("phrase", [
    "paper's ~12",            # the paper states no turn rate
    "paper Table 1",          # Table 1 is missing from our copy: the encoding is ours
    "Table 1 reading",
    "the paper's world",      # the sizes are ours
    "paper's box-pushing world",
    "the paper's controllers: `",  # ours are re-creations with additions
    "the_papers_world",
])
def test_claims_that_are_not_the_papers_do_not_return(phrase):
    assert hits(re.compile(re.escape(phrase), re.IGNORECASE)) == []


def test_readme_links_the_comparison_page_and_the_tables():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "(docs/paper_vs_ours.md)" in readme
    assert "(docs/paper/README.md)" in readme
    # The README's comparison column is named for what it is.
    assert "not our controller" in readme and "a fit, not a prediction" in readme


# ---------------------------------------------------------------- the paper's tables


def read_table(name: str) -> tuple[list[str], dict[int, dict[int, int | None]], list[str]]:
    """(header, {quality: {robots: cell or None for NA}}, last row) of a docs/paper CSV."""
    with open(PAPER / name, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    grid = {}
    for row in rows[1:]:
        if row[0].isdigit():
            grid[int(row[0])] = {n: None if v == "NA" else int(v) for n, v in zip(POPULATIONS, row[1:9])}
    return rows[0], grid, rows[-1]


def test_tables_are_the_11_by_8_grid():
    for name in ("table2_avg_steps.csv", "table3_failures_of_15.csv"):
        header, grid, _ = read_table(name)
        assert header[:9] == ["aln_quality"] + [f"n{n}" for n in POPULATIONS], name
        assert list(grid) == QUALITIES, name
        assert all(list(row) == POPULATIONS for row in grid.values()), name
    _, t3, _ = read_table("table3_failures_of_15.csv")
    assert all(v is not None and 0 <= v <= 15 for row in t3.values() for v in row.values())


def test_every_na_in_table2_is_all_15_failed_in_table3():
    _, t2, _ = read_table("table2_avg_steps.csv")
    _, t3, _ = read_table("table3_failures_of_15.csv")
    na = {(q, n) for q in QUALITIES for n in POPULATIONS if t2[q][n] is None}
    all_failed = {(q, n) for q in QUALITIES for n in POPULATIONS if t3[q][n] == 15}
    assert na == all_failed
    assert len(na) == 11
    # No failures at 31-32/32 (Table 3).
    assert all(t3[q][n] == 0 for q in (31, 32) for n in POPULATIONS)


def test_printed_averages_behave_as_docs_paper_readme_says():
    header, t2, last = read_table("table2_avg_steps.csv")
    with open(PAPER / "table2_avg_steps.csv", newline="", encoding="utf-8") as f:
        rows = {r[0]: r for r in csv.reader(f)}
    # Row averages reproduce from the cells (to the paper's rounding).
    for q in QUALITIES:
        cells = [v for v in t2[q].values() if v is not None]
        assert abs(sum(cells) / len(cells) - int(rows[str(q)][9])) <= 0.5 + 1e-9, q
    # Column averages do not, except n = 5; the README gives the recomputed means.
    assert last[0] == "column_average"
    recomputed = []
    for j, n in enumerate(POPULATIONS):
        cells = [t2[q][n] for q in QUALITIES if t2[q][n] is not None]
        mean = sum(cells) / len(cells)
        recomputed.append(round(mean))
        assert (abs(mean - int(last[1 + j])) <= 0.5) == (n == 5), n
    text = (PAPER / "README.md").read_text(encoding="utf-8")
    assert ", ".join(map(str, recomputed[:-1])) + " and " + str(recomputed[-1]) in text


def test_the_32_row_beside_our_results_is_table2s():
    _, t2, _ = read_table("table2_avg_steps.csv")
    assert paper_row() == t2[32] == {5: 399, 7: 372, 9: 343, 11: 296, 13: 306, 15: 308, 17: 365, 19: 342}
    cells = [Cell("x.net", n, 1, 0, None, 0.0) for n in (5, 19, 21)]
    rows = box_push_table(cells, 1000).splitlines()
    assert [row.rsplit("|", 2)[1].strip() for row in rows[2:5]] == ["399", "342", ""]  # the paper has no 21


# ---------------------------------------------------------------- docs/paper_vs_ours.md


def page_rows() -> list[list[str]]:
    rows = []
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        if line.startswith("|") and not line.startswith("|---"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def rows_naming(token: str) -> list[list[str]]:
    return [r for r in page_rows() if token in r[0]]


def scenario_leaves(obj, prefix: str = "") -> dict[str, object]:
    """Dotted scenario key -> default value, from the Scenario dataclasses (the schema)."""
    out: dict[str, object] = {}
    for f in dataclasses.fields(obj):
        if f.name == "source":
            continue
        value = getattr(obj, f.name)
        key = prefix + f.name
        if dataclasses.is_dataclass(value):
            out.update(scenario_leaves(value, key + "."))
        else:
            out[key] = value
    return out


def yaml_leaves(data: dict, prefix: str = "") -> set[str]:
    keys = set()
    for k, v in data.items():
        if isinstance(v, dict):
            keys |= yaml_leaves(v, f"{prefix}{k}.")
        else:
            keys.add(prefix + k)
    return keys


def as_yaml(value: object) -> set[str]:
    """The ways the page may write a default: ``true``, ``40`` for 40.0, ``1.0`` or ``1``."""
    if isinstance(value, bool):
        return {"true" if value else "false"}
    if isinstance(value, float) and value.is_integer():
        return {str(value), str(int(value))}
    return {str(value)}


def test_every_scenario_key_is_on_the_page_with_its_default():
    leaves = scenario_leaves(default_scenario())
    written = yaml_leaves(yaml.safe_load((ROOT / "logicbots" / "world" / "default.yaml").read_text(encoding="utf-8")))
    assert written <= set(leaves)
    for key, value in leaves.items():
        rows = rows_naming(f"`{key}`")
        assert rows, f"docs/paper_vs_ours.md has no row naming `{key}`"
        if key == "robots":
            value = sum(g.count for g in value)
        elif value is None and key == "stop.box_displacement":
            value = "null"
        elif value is None or isinstance(value, tuple):
            continue  # a computed default (the arena's centre) or an empty list: said in words
        ours = " ".join(r[2] for r in rows)
        assert any(f"`{v}`" in ours for v in as_yaml(value)), f"`{key}`: default {value!r} not in its row's 'ours' column"


def test_every_row_gives_the_papers_word_or_not_stated():
    for row in page_rows():
        if row[0] in ("parameter", "behaviour", "part"):
            continue
        assert len(row) == 4, row
        assert row[1], f"empty 'paper' cell: {row[0]}"


def netlist_limit(text: str, counter: str) -> int:
    m = re.search(rf"^counter {counter} @tick :.*\blimit (\d+)", text, re.MULTILINE)
    assert m, counter
    return int(m.group(1))


def test_subsumption_constants_on_the_page_are_the_netlists():
    text = (ROOT / "netlists" / "subsumption.net").read_text(encoding="utf-8")
    n, spell, loop = netlist_limit(text, "stall"), netlist_limit(text, "spell"), netlist_limit(text, "loop_l")
    (stall_row,) = rows_naming("stagnation monitor: n")
    assert f"limit {n}`: {n} ticks" in stall_row[2]
    (recovery_row,) = rows_naming("stagnation recovery")
    assert f"{spell} ticks" in recovery_row[2] and "scripted sidestep" in recovery_row[2]
    (cycle_row,) = rows_naming("cyclic behaviour")
    assert f"{loop} ticks" in cycle_row[2] and "**addition**" in cycle_row[2]


@pytest.mark.parametrize("netlist", ["avoid_goal_find.net", "subsumption.net"])
def test_the_ranges_called_the_papers_are_the_papers(netlist):
    # §4.2.1: obstacle sensor range 1.5 robot diameters, goal sensor range 6.
    sensors = {s.name: s for s in load_netlist(str(ROOT / "netlists" / netlist)).sensors}
    assert sensors["ir_l"].range == sensors["ir_r"].range == 1.5
    assert sensors["photo_l"].range == sensors["photo_r"].range == 6


@pytest.mark.parametrize("where, labels", [
    ("netlists/avoid_goal_find.net", ["ADDITION (squaring-up photocells)", "ADDITION (lit-box gating of the IR)",
                                      "ADDITION (reverse spin)"]),
    ("netlists/subsumption.net", ["OURS is a noise-driven random walk", "OURS is a scripted 36-tick", "ADDITION"]),
    ("netlists/README.md", ["squaring-up photocells", "lit-box gating of the IR", "reverse spin",
                            "find is a noise-driven walk, not the paper's sensorless arc",
                            "the stagnation recovery is a scripted sidestep"]),
    ("pal/README.md", ["squaring-up photocells", "lit-box gating of the IR", "reverse spin"]),
    ("README.md", ["squaring-up photocells", "lit-box gating of the IR", "reverse spin",
                   "noise-driven walk, not the paper's sensorless arc", "scripted sidestep"]),
    ("docs/paper_vs_ours.md", ["**addition**", "not sensorless", "a scripted sidestep", "Table 1 is missing"]),
])
def test_additions_are_labelled_where_the_netlists_are_described(where, labels):
    text = " ".join((ROOT / where).read_text(encoding="utf-8").split())
    for label in labels:
        assert label in text, f"{where}: no {label!r}"


def test_the_tour_reads_only_chip_files_an_earlier_tour_line_wrote():
    # A new user follows the tour from an empty folder: a --chip file must be one an earlier line wrote
    # (bare export-pal writes pal/; export-pal ... -o DIR writes DIR/), not one only the checkout has.
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    tour = readme.split("## A tour", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    written: set[str] = set()
    for line in tour.splitlines():
        words = line.split("#", 1)[0].split()
        if words[:2] == ["logicbots", "export-pal"]:
            out = words[words.index("-o") + 1] if "-o" in words else "pal"
            written.add(out.rstrip("/"))
        for k, word in enumerate(words[:-1]):
            if word == "--chip":
                folder = str(Path(words[k + 1]).parent)
                assert folder in written, f"the tour's {line.strip()!r} reads {words[k + 1]}, which no earlier line writes"
