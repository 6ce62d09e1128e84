"""``logicbots sweep report``: a results file as the paper's Tables 2 and 3, beside the paper's own.

The paper's layout: a row per ALN quality (32 first), a column per
population.  Table 2 is a cell's mean steps over its finished trials — as
we read the paper ("the tests which completed", docs/paper/README.md) —
and N/A where every trial failed; Table 3 is a cell's failures out of the
trials it ran.  The cell values are :func:`logicbots.sweep.summary.cells`,
the table ``logicbots sweep`` prints when it is done.

Any sweep whose cells have ``robots`` works: without an ``aln_quality``
axis a table has one row (the netlist's) and nothing to compare with the
paper, whose rows are ALN qualities; every other axis (a second netlist,
``box.friction``, …) makes a table per combination of its values.

How ours is compared with the paper's Table 3 (:class:`Agreement`):

* over the cells both have (88 for the paper's grid), Spearman's ρ of our
  failure counts with the paper's.  A cell that ran other than 15 trials
  enters as its count scaled to 15 (failures × 15 / trials, i.e. its
  failure rate; ranks are all ρ sees, so with 15 trials everywhere this is
  the raw count);
* a bootstrap over trials: each resample redraws every cell's trials with
  replacement within that cell (as many as it ran), from one numpy
  Generator seeded by ``--bootstrap-seed``, and recomputes ρ; the interval
  is the central 95% of the resamples' ρ (percentile interval).  Resamples
  whose rates are all equal have no ρ and are counted, not used.  The
  paper's counts are fixed: its trials are not published.

What the interval is not: centred on ρ.  A resample adds binomial noise to
rates that already carry one draw of it, and noise lowers a correlation, so
the resamples' ρ sit below ours (their median is printed beside the
interval) and near ρ = 1 the interval can lie wholly below it — measured
here: 88 cells of 15 trials drawn from the paper's own failure rates gave
ρ 0.966 and an interval of 0.928 to 0.961.  Its width is the trial-to-trial
spread of ρ; its position is biased low by about the gap between ρ and the
median.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import LogicbotsError, cannot_write
from ..files import FileSet
from ..provenance import describe, provenance
from .heatmaps import Panel, plot_heatmaps
from .paper import PAPER_TRIALS, PaperTables, paper_tables
from .stats import bootstrap_spearman, percentile_interval, spearman
from .store import read_rows, stored_provenance, stored_spec
from .summary import cells as cell_summary

#: The axis of a table's rows and of its columns; any other axis makes a table per value.
ROW_AXIS = "aln_quality"
COLUMN_AXIS = "robots"
#: Bootstrap resamples by default, and the most one report may ask for (memory: resamples × cells floats).
DEFAULT_RESAMPLES = 2000
MAX_RESAMPLES = 100_000
#: The bootstrap interval's coverage.
LEVEL = 0.95
#: The page every report writes; each table adds its CSV files and heat maps (:func:`report_files`).
PAGE = "sweep_report.md"


@dataclass(frozen=True)
class Cell:
    """One cell of ours: trials run, failures, mean steps over finished trials (None: none finished)."""

    quality: int | None
    robots: int
    trials: int
    failures: int
    mean_steps: float | None
    outcomes: tuple[int, ...]  # per trial in trial order: 1 failed, 0 finished


@dataclass(frozen=True)
class Agreement:
    """Spearman's ρ of our Table 3 with the paper's over ``cells`` shared cells, and its bootstrap interval."""

    cells: int
    rho: float | None  # None: fewer than two shared cells, or one side constant
    interval: tuple[float, float] | None
    median: float | None  # the resamples' median rho: below rho when resampling's noise attenuates it
    resamples: int
    seed: int
    undefined: int  # resamples that had no ρ


@dataclass(frozen=True)
class Table:
    """The cells of one combination of the other axes (``group``), rows by quality, columns by robots."""

    group: tuple[tuple[str, Any], ...]
    qualities: tuple[int | None, ...]  # descending; (None,) without an aln_quality axis
    robots: tuple[int, ...]
    cells: dict[tuple[int | None, int], Cell]
    agreement: Agreement | None  # None without an aln_quality axis

    def row_label(self, q: int | None) -> str:
        return str(q) if q is not None else str(dict(self.group).get("netlist", "-"))

    def uniform_trials(self) -> int | None:
        """The trials every cell ran, or None when cells differ (a sweep still running)."""
        counts = {c.trials for c in self.cells.values()}
        return counts.pop() if len(counts) == 1 else None


@dataclass(frozen=True)
class Report:
    """Everything the report prints and writes."""

    source: str
    spec: dict
    trials: int
    tables: tuple[Table, ...]
    paper: PaperTables
    #: per table, the text its file names carry ("" when the report has one table)
    suffixes: tuple[str, ...]
    #: the code versions that recorded the trials
    versions: tuple[str, ...]
    #: the versions that started the results file (None: a file from before they were recorded)
    provenance: dict | None = None


def load_results(path: str | os.PathLike) -> tuple[dict, list[dict]]:
    """A results file's spec and rows (refused, in one line, when it is not one); its versions: :func:`load_provenance`."""
    name = os.fspath(path)
    if not os.path.isfile(name):
        raise LogicbotsError(f"cannot read {name}: no such file")
    try:
        db = sqlite3.connect(name)
    except sqlite3.Error as err:
        raise LogicbotsError(f"cannot read {name}: {err}") from None
    try:
        spec = stored_spec(db, name)
    finally:
        db.close()
    return spec, read_rows(name)


def load_provenance(path: str | os.PathLike) -> dict | None:
    """The versions that started a results file :func:`load_results` has read (None: not recorded)."""
    db = sqlite3.connect(os.fspath(path))
    try:
        return stored_provenance(db)
    finally:
        db.close()


def build_report(source: str, spec: dict, rows: list[dict], resamples: int = DEFAULT_RESAMPLES, seed: int = 0,
                 paper: PaperTables | None = None, made_by: dict | None = None) -> Report:
    """Our tables from a results file's ``spec`` and ``rows``, compared with ``paper`` (default: the paper's).

    ``made_by``: the versions that ran the trials (:func:`load_provenance`), which the markdown page names.
    """
    if not 0 <= resamples <= MAX_RESAMPLES:
        raise LogicbotsError(f"--bootstrap must be 0 to {MAX_RESAMPLES:,}, got {resamples:,}")
    if not rows:
        raise LogicbotsError(f"{source} has no trials yet: nothing to report")
    paper = paper or paper_tables()
    axes = ("netlist", *spec["grid"])
    others = [a for a in axes if a not in (ROW_AXIS, COLUMN_AXIS)]
    outcomes: dict[tuple, list[int]] = {}
    for r in rows:  # in (cell, trial) order
        params = json.loads(r["cell"])
        outcomes.setdefault(tuple(params.get(a) for a in axes), []).append(0 if r["finished"] else 1)
    groups: dict[tuple, dict] = {}
    for c in cell_summary(rows, axes):
        q = c.get(ROW_AXIS)
        cell = Cell(q, c[COLUMN_AXIS], c["trials"], c["failures"], c["mean_steps"],
                    tuple(outcomes[tuple(c[a] for a in axes)]))
        groups.setdefault(tuple((a, c[a]) for a in others), {})[(q, cell.robots)] = cell
    rng = np.random.default_rng(seed)  # one generator for every table's bootstrap, in table order
    tables = []
    for group, cells in groups.items():
        asked = spec["grid"]  # the whole grid from the first trial on: cells not run yet show as "-"
        qualities = tuple(sorted({q for q, _ in cells} | set(asked.get(ROW_AXIS) or ()),
                                 key=lambda q: -q if q is not None else 0))
        robots = tuple(sorted({n for _, n in cells} | set(asked.get(COLUMN_AXIS) or ())))
        agreement = _agreement(cells, paper, resamples, seed, rng) if ROW_AXIS in axes else None
        tables.append(Table(group, qualities, robots, cells, agreement))
    return Report(source, spec, len(rows), tuple(tables), paper, _suffixes([t.group for t in tables]),
                  tuple(sorted({r["code_version"] for r in rows})), made_by)


def _agreement(cells: dict, paper: PaperTables, resamples: int, seed: int, rng: np.random.Generator) -> Agreement:
    shared = [key for key in cells if key in paper.failures]
    ours = np.array([cells[k].failures / cells[k].trials for k in shared])
    ref = np.array([paper.failures[k] for k in shared], dtype=float)
    rho = spearman(ours, ref) if len(shared) >= 2 else float("nan")
    if not np.isfinite(rho):
        return Agreement(len(shared), None, None, None, 0, seed, 0)
    if resamples == 0:
        return Agreement(len(shared), rho, None, None, 0, seed, 0)
    boot = bootstrap_spearman([np.array(cells[k].outcomes) for k in shared], ref, resamples, rng)
    finite = boot[np.isfinite(boot)]
    return Agreement(len(shared), rho, percentile_interval(boot, LEVEL),
                     float(np.median(finite)) if finite.size else None, resamples, seed, boot.size - finite.size)


def _suffixes(groups: list[tuple]) -> tuple[str, ...]:
    """File-name text per table: the axes whose value differs between tables, ``_box.friction=20``."""
    if len(groups) == 1:
        return ("",)
    varying = [k for k in range(len(groups[0])) if len({g[k][1] for g in groups}) > 1]
    out: list[str] = []
    for g in groups:
        text = "_" + "_".join(f"{g[k][0]}={g[k][1]}" for k in varying)
        text = re.sub(r"[^A-Za-z0-9._=+-]", "-", text)
        out.append(text if text not in out else f"{text}-{len(out)}")
    return tuple(out)


def table_files(suffix: str) -> tuple[str, ...]:
    """The files one table writes: Tables 2 and 3 and the trials per cell as CSV, and the two heat maps."""
    return tuple(f"{stem}{suffix}.{ext}" for stem, ext in
                 (("table2", "csv"), ("table3", "csv"), ("trials", "csv"), ("table2", "png"), ("table3", "png")))


def report_files(report: Report) -> list[str]:
    """Every file :func:`write_report` replaces in its folder."""
    return [PAGE, *(name for s in report.suffixes for name in table_files(s))]


# ---- the tables as text -------------------------------------------------------------------

def _fmt_steps(value: float | None) -> str:
    return "N/A" if value is None else f"{value:.0f}"


def _ours(table: Table, text: Callable[[Cell], str]) -> list[list[str]]:
    """Our cells' texts, row by row; "-" for a cell not run (yet)."""
    return [[text(table.cells[(q, n)]) if (q, n) in table.cells else "-" for n in table.robots]
            for q in table.qualities]


def _paper(table: Table, values: dict, text: Callable[[Any], str]) -> list[list[str]]:
    """The paper's cells at our rows and columns; blank where the paper has no such cell."""
    return [[text(values[(q, n)]) if (q, n) in values else "" for n in table.robots] for q in table.qualities]


def _failures_text(table: Table) -> Callable[[Cell], str]:
    uniform = table.uniform_trials()
    return (lambda c: str(c.failures)) if uniform is not None else (lambda c: f"{c.failures}/{c.trials}")


def _matrices(table: Table, paper: PaperTables) -> dict[str, tuple[list[list[str]], list[list[str]] | None]]:
    """Per table number, (ours, the paper's or None) as texts."""
    compared = table.agreement is not None
    return {
        "2": (_ours(table, lambda c: _fmt_steps(c.mean_steps)),
              _paper(table, paper.mean_steps, _fmt_steps) if compared else None),
        "3": (_ours(table, _failures_text(table)), _paper(table, paper.failures, str) if compared else None),
    }


def _titles(table: Table) -> dict[str, str]:
    uniform = table.uniform_trials()
    of = f"in {uniform} trials" if uniform is not None else "of the trials run (failures/trials)"
    return {"2": "Table 2: mean steps to finish, over the finished trials (N/A: every trial failed)",
            "3": f"Table 3: failures {of}"}


def _aligned(table: Table, body: list[list[str]]) -> list[str]:
    corner = "k \\ n" if table.qualities != (None,) else "netlist \\ n"
    grid = [[corner, *map(str, table.robots)], *([table.row_label(q), *r] for q, r in zip(table.qualities, body))]
    widths = [max(len(row[k]) for row in grid) for k in range(len(grid[0]))]
    return ["  ".join(c.rjust(w) if k else c.ljust(w) for k, (c, w) in enumerate(zip(row, widths)))
            for row in grid]


def _group_text(table: Table) -> str:
    return ", ".join(f"{a}={v}" for a, v in table.group)


def _agreement_text(a: Agreement) -> str:
    if a.rho is None:
        return f"Spearman rho with the paper's Table 3: undefined over {a.cells} shared cells (needs two or more, " \
               "neither side constant)"
    text = f"Spearman rho of our failures with the paper's Table 3, over {a.cells} cells: {a.rho:.3f}"
    if a.interval is None:
        return text + " (no bootstrap: --bootstrap 0)"
    low, high = a.interval
    skipped = f"; {a.undefined} resamples with no rho left out" if a.undefined else ""
    return (text + f"; {LEVEL:.0%} bootstrap percentile interval {low:.3f} to {high:.3f}, median {a.median:.3f} "
            f"({a.resamples} resamples of our trials within each cell, seed {a.seed}{skipped})")


def text_report(report: Report) -> str:
    """What ``logicbots sweep report`` prints: each table ours | the paper's, and ρ."""
    out = [_source_line(report)]
    for table in report.tables:
        if table.group and len(report.tables) > 1:
            out.append(f"\n== {_group_text(table)} ==")
        titles = _titles(table)
        for number, (ours, theirs) in _matrices(table, report.paper).items():
            out.append(f"\n{titles[number]}")
            left = _aligned(table, ours)
            if theirs is None:
                out += ["ours (the paper's rows are ALN qualities: this sweep has no aln_quality axis)", *left]
                continue
            right = _aligned(table, theirs)
            width = max(map(len, left))
            out.append(f"{'ours'.ljust(width)}  |  Kube & Zhang (1993)")
            out += [f"{a.ljust(width)}  |  {b}" for a, b in zip(left, right)]
        if table.agreement is not None:
            out.append("\n" + _agreement_text(table.agreement))
    return "\n".join(out) + "\n"


def _source_line(report: Report) -> str:
    spec = report.spec
    aln = spec.get("aln")
    how = f", ALN arbiters {aln['arbiters']}" if aln else ""
    netlists = ", ".join(Path(n).name for n in spec["netlists"])
    return (f"{report.source}: {report.trials} trials in {sum(len(t.cells) for t in report.tables)} cells; "
            f"{netlists}, {spec['trials']} trials per cell asked, {spec['steps']}-step limit, base seed "
            f"{spec['seed']}{how}")


# ---- files ----------------------------------------------------------------------------------

def _csv(table: Table, text: Callable[[Cell], str]) -> bytes:
    """One of our tables in the paper's CSV layout (``aln_quality,n5,n7,…``); empty where not run."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["aln_quality" if table.qualities != (None,) else "netlist", *(f"n{n}" for n in table.robots)])
    for q in table.qualities:
        w.writerow([table.row_label(q), *(text(table.cells[(q, n)]) if (q, n) in table.cells else ""
                                          for n in table.robots)])
    return buf.getvalue().encode("utf-8")


def _markdown_table(table: Table, body: list[list[str]]) -> str:
    head = "| " + ("k \\ n" if table.qualities != (None,) else "netlist") + " | " + \
        " | ".join(map(str, table.robots)) + " |"
    rule = "|---|" + "---:|" * len(table.robots)
    rows = [f"| {table.row_label(q)} | " + " | ".join(r) + " |" for q, r in zip(table.qualities, body)]
    return "\n".join([head, rule, *rows]) + "\n"


def markdown_report(report: Report) -> str:
    """The page: the source, each table ours and the paper's with ρ and the heat maps, the caveats."""
    spec = report.spec
    out = ["# Tables 2 and 3: ours beside Kube & Zhang (1993)\n\n",
           f"`logicbots sweep report` of `{report.source}` — {_source_line(report).split(': ', 1)[1]}. "
           f"Grid: {json.dumps(spec['grid'])}; scenario {spec.get('scenario') or 'the default world'}.\n\n"]
    out.append(f"Trials recorded by logicbots {', '.join(report.versions)}.\n\n")
    for table, suffix in zip(report.tables, report.suffixes):
        if table.group and len(report.tables) > 1:
            out.append(f"## {_group_text(table)}\n\n")
        titles = _titles(table)
        for number, (ours, theirs) in _matrices(table, report.paper).items():
            out.append(f"### {titles[number]}\n\nOurs:\n\n{_markdown_table(table, ours)}\n")
            if theirs is not None:
                out.append(f"The paper's:\n\n{_markdown_table(table, theirs)}\n")
            out.append(f"![Table {number}, ours beside the paper's](table{number}{suffix}.png)\n\n")
        if table.agreement is not None:
            out.append(_agreement_text(table.agreement) + ".\n\n")
    out.append(
        "How to read these. A cell's mean steps are over its finished trials (our reading of the paper's "
        "Table 2, whose text is partly missing from our copy; see docs/paper/README.md), N/A where every trial "
        "failed, \"-\" where no trial has been run. Table 3 counts the trials that did not finish within the step "
        f"limit. Spearman's rho uses average ranks for ties; a cell that ran other than {PAPER_TRIALS} trials "
        f"enters scaled to {PAPER_TRIALS} (its failure rate). The bootstrap redraws each cell's trials with "
        "replacement within the cell; the paper's counts are held fixed (its trials are not published). "
        "Resampling adds noise to rates that already carry it, which lowers a correlation: the resamples' rho sit "
        "below ours (their median is given), so the percentile interval is biased low and near rho = 1 may lie "
        "wholly below it; its width is the trial-to-trial spread. "
        "The heat maps colour both panels on one scale; grey: N/A, not run, or no such cell in the paper.\n\n"
        + (f"Trials run by {describe(report.provenance)}.\n" if report.provenance else "")
        + f"Report made by {describe(provenance())}.\n")
    return "".join(out)


def _heatmaps(files: FileSet, out: Path, table: Table, suffix: str, paper: PaperTables) -> None:
    rows = [table.row_label(q) for q in table.qualities]
    cols = [str(n) for n in table.robots]
    keys = [[(q, n) for n in table.robots] for q in table.qualities]
    compared = table.agreement is not None
    matrices = _matrices(table, paper)
    titles = _titles(table)

    def grid(value: Callable[[tuple], float | None]) -> np.ndarray:
        return np.array([[np.nan if (v := value(k)) is None else v for k in row] for row in keys], dtype=float)

    ours2 = grid(lambda k: table.cells[k].mean_steps if k in table.cells else None)
    ours3 = grid(lambda k: table.cells[k].failures * PAPER_TRIALS / table.cells[k].trials if k in table.cells
                 else None)
    specs = {"2": (ours2, grid(lambda k: paper.mean_steps.get(k)), "mean steps (finished trials)"),
             "3": (ours3, grid(lambda k: paper.failures.get(k)), f"failures per {PAPER_TRIALS} trials")}
    for number, (mine, theirs, colour) in specs.items():
        ours_text, paper_text = matrices[number]
        panels = [Panel("ours", mine, ours_text)]
        if compared:
            panels.append(Panel("Kube & Zhang (1993)", theirs, paper_text))
        shown = np.concatenate([p.values.ravel() for p in panels])
        finite = shown[np.isfinite(shown)]
        scale = (0.0, float(PAPER_TRIALS)) if number == "3" else \
            (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        if scale[0] == scale[1]:
            scale = (scale[0] - 0.5, scale[1] + 0.5)
        png = out / f"table{number}{suffix}.png"
        axis = ("ALN quality (patterns right of 32)", "robots") if table.qualities != (None,) else ("netlist", "robots")
        try:
            plot_heatmaps(files.path(png), titles[number], rows, cols, panels, scale, colour, axis)
        except OSError as err:
            raise cannot_write(png, err) from None


def write_report(report: Report, out_dir: str | os.PathLike) -> list[str]:
    """The page, each table's CSV files and heat maps in ``out_dir`` (made if missing), all replaced together."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise cannot_write(out, err) from None
    written = [str(out / name) for name in report_files(report)]
    with FileSet() as files:  # every file replaced, or the old report left whole
        files.write(out / PAGE, markdown_report(report).encode("utf-8"))
        for table, suffix in zip(report.tables, report.suffixes):
            t2, t3, trials, _, _ = table_files(suffix)
            files.write(out / t2, _csv(table, lambda c: "NA" if c.mean_steps is None else f"{c.mean_steps:.1f}"))
            files.write(out / t3, _csv(table, lambda c: str(c.failures)))
            files.write(out / trials, _csv(table, lambda c: str(c.trials)))
            _heatmaps(files, out, table, suffix, report.paper)
    return written


def json_report(report: Report, files: Sequence[str] = ()) -> dict:
    """The report for machines: every cell with the paper's beside it, ρ and its interval, the files written."""
    paper = report.paper
    tables = []
    for table in report.tables:
        a = table.agreement
        tables.append({
            "group": dict(table.group),
            "aln_quality": list(table.qualities) if table.qualities != (None,) else None,
            "robots": list(table.robots),
            "cells": [{
                ROW_AXIS: c.quality, COLUMN_AXIS: c.robots, "trials": c.trials, "failures": c.failures,
                "failures_per_15": c.failures * PAPER_TRIALS / c.trials, "mean_steps": c.mean_steps,
                **({"paper_failures": paper.failures.get(key), "paper_mean_steps": paper.mean_steps.get(key)}
                   if a is not None else {}),
            } for key, c in sorted(table.cells.items(), key=lambda kv: (-(kv[0][0] or 0), kv[0][1]))],
            "spearman": None if a is None else {
                "cells": a.cells, "rho": a.rho,
                "interval": None if a.interval is None else list(a.interval), "level": LEVEL, "median": a.median,
                "resamples": a.resamples, "seed": a.seed, "undefined_resamples": a.undefined},
        })
    return {"results": report.source, "trials": report.trials, "spec": report.spec, "tables": tables,
            "provenance": report.provenance, "files": list(files)}


__all__ = ["Agreement", "Cell", "DEFAULT_RESAMPLES", "MAX_RESAMPLES", "PAGE", "Report", "Table", "build_report",
           "json_report", "load_provenance", "load_results", "markdown_report", "report_files", "text_report", "write_report"]
