"""Measured box pushing: the experiments' definitions and their reports, run on the sweep engine.

The trials, grids, seeds and executors are :mod:`logicbots.sweep`'s (one
engine for ``logicbots experiment`` and ``logicbots sweep``): the unit of
work is :func:`~logicbots.sweep.trial.run_trial`, every trial's seed comes
from :func:`~logicbots.sweep.grid.trial_seed` (a ``SeedSequence`` over base
seed, netlist name, robots and trial index), and :func:`run_grid` hands a
:class:`~logicbots.sweep.grid.Grid` to the engine's serial or pool executor.
Those names are re-exported here for the experiment's callers.

Experiments:

* box push — finish fraction and mean steps to finish for each
  netlist and population size (the paper's Table 2/3 grid, our controllers).
* stagnation — robots evenly around the box, the stagnation monitor
  disabled vs enabled (the netlist's switch ``wire monitor_on = 1`` set to 0
  when it is read, :mod:`logicbots.lang.switches`).
* cycles — the same switch mechanism for the cyclic-behaviour detector
  (``wire cycle_on = 1``) in the ordinary box-push world.

Both variant experiments are :class:`Variants` (:data:`STAGNATION_VARIANTS`,
:data:`CYCLE_VARIANTS`), run as a grid of the one netlist with each setting's
switches (:func:`variant_grid`); ``box-push --chip`` is :func:`chip_grid`.
Reports are markdown tables and a matplotlib plot, written by
:func:`write_box_push_report` / :func:`write_variant_report`; the paths they
record are relative to the working directory (:func:`portable_path`), and each
records the code and versions that made it (:mod:`logicbots.provenance`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from .errors import LogicbotsError, cannot_write
from .files import FileSet
from .lang import load_netlist
from .provenance import describe, provenance
from .sweep.executors import Batched
from .sweep.grid import Grid, portable_path, trial_seed
from .sweep.paper import paper_tables
from .sweep.runner import collect
from .sweep.trial import CYCLE_DISPLACEMENT, CYCLE_PATH, CYCLE_WINDOW, EVENT_NETS, FIG6_STEPS, run_trial

#: The paper's Fig 6: the box moved about 130 units in 404 steps (FIG6_STEPS, the trial's measure).
FIG6_UNITS = 130.0
#: Unit assumption for Fig 6: the figure's run ends with the box pushed off the
#: edge from the centre, so 130 units is half the arena; our half arena is 20 d.
UNITS_PER_DIAMETER = 6.5
#: The Kube & Zhang (1993) Table 2 row a box-push report shows beside ours:
#: ALN quality 32/32 (an ALN arbiter that classifies all 32 input patterns
#: right; what its teacher was is on pages missing from our copy), 0 failures
#: of 15 in every cell in Table 3.  The nearest published numbers to ours, not
#: our controllers (docs/paper/, docs/paper_vs_ours.md).
PAPER_QUALITY = 32
#: The files a box-push report replaces in its folder (the CLI checks them before the sweep).
BOX_PUSH_FILES = ("box_push.md", "box_push.png", "box_push.json")


def paper_row() -> dict[int, float]:
    """Table 2's mean steps to finish by population at :data:`PAPER_QUALITY` (:mod:`logicbots.sweep.paper`'s copy).

    Every cell of that row finished (no N/A), so every population has a number.
    """
    tables = paper_tables()
    return {n: tables.mean_steps[(PAPER_QUALITY, n)] for n in tables.robots}


def variant_files(stem: str) -> tuple[str, str]:
    """The files :func:`write_variant_report` replaces in its folder."""
    return f"{stem}.md", f"{stem}.json"


def run_grid(
    grid: Grid,
    workers: int = 2,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict]:
    """Every trial of ``grid``, in grid order, run as batches of arenas in this process or in ``workers`` processes.

    The sweep engine's :func:`~logicbots.sweep.runner.collect` on its
    :class:`~logicbots.sweep.executors.Batched` executor, so an experiment's
    trial is the same trial ``logicbots sweep`` runs for the same cell and
    seed (and the same as run alone: batching changes no bit).
    """
    total = len(grid.jobs())
    executor = Batched(workers)
    return collect(grid, executor, (lambda done, failures: progress(done, total)) if progress else None)


# ---------------------------------------------------------------- definitions


@dataclass(frozen=True)
class Variants:
    """A switch experiment: one netlist's switch wires set several ways, every setting on the same seeds."""

    #: report file stem (``STEM.md``, ``STEM.json``)
    stem: str
    title: str
    intro: str
    #: (label, {switch wire: 0 or 1}) per variant
    settings: tuple[tuple[str, dict[str, int]], ...]


STAGNATION_VARIANTS = Variants(
    "stagnation", "Stagnation: robots evenly around the box",
    "`logicbots experiment stagnation`: robots start evenly around the box, so their forces cancel. "
    "Variants set the netlist's switch wires `monitor_on` (the Fig 4 stagnation monitor: 60 ticks "
    "without forward motion start a sidestep) and `cycle_on` (the cyclic-behaviour detector).",
    (
        ("monitor off", {"monitor_on": 0, "cycle_on": 0}),
        ("monitor on", {"monitor_on": 1, "cycle_on": 0}),
        ("monitor + cycle detector", {"monitor_on": 1, "cycle_on": 1}),
    ),
)
CYCLE_VARIANTS = Variants(
    "cycles", "Cyclic behaviour: detector off vs on",
    "`logicbots experiment cycles`: the netlist's cyclic-behaviour detector (40 ticks veering one way "
    "without pushing or turning back start a sidestep) switched off and on, stagnation monitor on.",
    (
        ("cycle detector off", {"monitor_on": 1, "cycle_on": 0}),
        ("cycle detector on", {"monitor_on": 1, "cycle_on": 1}),
    ),
)


def variant_grid(
    variants: Variants, netlist: str, robots: int, trials: int, steps: int, seed: int, scenario: str | None
) -> Grid:
    """``netlist`` once per setting of ``variants``, its switches set, every setting seeded alike.

    Every variant is seeded from the netlist's name, so they run the same
    worlds.  Each setting is checked here, before any trial: a switch the
    netlist does not declare as a constant wire is refused, naming it.
    """
    for _, switches in variants.settings:
        load_netlist(netlist, switches=switches)
    n = len(variants.settings)
    return Grid((netlist,) * n, (robots,), trials, steps, seed, scenario,
                labels=tuple(name for name, _ in variants.settings), seed_key=Path(netlist).name,
                switches=tuple(tuple(sw.items()) for _, sw in variants.settings))


def chip_grid(grid: Grid, chips: Sequence[str]) -> Grid:
    """The grid's one netlist twice: from the netlist, and from ``chips``, seeded alike (a paired comparison)."""
    if len(grid.netlists) != 1:
        raise LogicbotsError(f"--chip runs one netlist beside its chips; give that one with --netlists "
                             f"(got {len(grid.netlists)}: {' '.join(Path(n).name for n in grid.netlists)})")
    netlist = grid.netlists[0]
    name = Path(netlist).name
    return replace(grid, netlists=(netlist, netlist), chips=((), tuple(chips)), seed_key=name,
                   labels=(name, f"{name} on {' + '.join(Path(c).name for c in chips)}"))


@dataclass
class Cell:
    """Summary of one (netlist, robots) cell of a sweep."""

    label: str
    robots: int
    trials: int
    finished: int
    mean_steps: float | None
    mean_displacement: float
    events: dict = field(default_factory=dict)
    #: fraction of robot-windows the trajectory metric calls cyclic
    cyclic_fraction: float = 0.0

    @property
    def rate(self) -> float:
        """Fraction of trials finished."""
        return self.finished / self.trials if self.trials else 0.0


def summarise(results: Iterable[dict]) -> list[Cell]:
    """Group trial dicts by (label or netlist, robots)."""
    groups: dict[tuple[str, int], list[dict]] = {}
    for r in results:
        groups.setdefault((r.get("label") or r["netlist"], r["robots"]), []).append(r)
    cells = []
    for (label, n), rs in groups.items():
        done = [r["steps"] for r in rs if r["finished"]]
        events: dict[str, float] = {}
        for r in rs:
            for k, v in r["events"].items():
                events[k] = events.get(k, 0) + v
        windows = sum(r.get("windows", 0) for r in rs)
        cells.append(Cell(
            label, n, len(rs), len(done),
            float(np.mean(done)) if done else None,
            float(np.mean([r["box_displacement"] for r in rs])),
            {k: v / len(rs) for k, v in events.items()},
            sum(r.get("cyclic_windows", 0) for r in rs) / windows if windows else 0.0,
        ))
    return cells


# ---------------------------------------------------------------- reports


def fig6_comparison(results: Iterable[dict], unit_per_diameter: float) -> dict:
    """Box travel after 404 steps with 5 robots, per netlist, in diameters and the paper's units.

    A run that finished before step 404 counts its displacement when it finished.
    """
    out: dict[str, dict] = {}
    for r in results:
        if r["robots"] == 5:
            out.setdefault(r.get("label") or r["netlist"], []).append(r)
    table = {}
    for label, rs in out.items():
        d = np.array([r["box_displacement_at_404"] for r in rs])
        table[label] = {
            "runs": len(rs),
            "mean_diameters": round(float(d.mean()), 3),
            "median_diameters": round(float(np.median(d)), 3),
            "mean_units": round(float(d.mean()) * unit_per_diameter, 1),
            "finished_by_404": sum(1 for r in rs if r["finished"] and r["steps"] <= FIG6_STEPS),
        }
    return {
        "steps": FIG6_STEPS,
        "paper_units": FIG6_UNITS,
        "unit_per_diameter": unit_per_diameter,
        "paper_diameters": round(FIG6_UNITS / unit_per_diameter, 3),
        "ours": table,
    }


def box_push_table(cells: Sequence[Cell], steps: int) -> str:
    """Markdown: a row per robot count, finish rate and mean steps per netlist, the paper's Table 2 beside."""
    labels = list(dict.fromkeys(c.label for c in cells))
    robots = sorted({c.robots for c in cells})
    by = {(c.label, c.robots): c for c in cells}
    paper = paper_row()
    head = "| robots | " + " | ".join(f"{lab}: finished | {lab}: mean steps" for lab in labels) + " | paper Table 2, ALN 32/32 (not our controller): mean steps |"
    rule = "|---:|" + "---:|---:|" * len(labels) + "---:|"
    rows = [head, rule]
    for n in robots:
        parts = []
        for lab in labels:
            c = by.get((lab, n))
            if c is None:
                parts += ["", ""]
                continue
            parts.append(f"{c.finished}/{c.trials} ({c.rate:.0%})")
            parts.append("—" if c.mean_steps is None else f"{c.mean_steps:.0f}")
        parts.append(f"{paper[n]:.0f}" if n in paper else "")
        rows.append(f"| {n} | " + " | ".join(parts) + " |")
    return "\n".join(rows) + f"\n\nA run finishes when the box's centre leaves the arena within {steps} steps; mean steps count finished runs only (as we read the paper's Table 2: its cells average the trials that completed).\n"


def plot_box_push(cells: Sequence[Cell], path: str | os.PathLike, steps: int) -> None:
    """PNG: finish rate (left) and mean steps to finish with the paper's Table 2 (right), by population."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(dict.fromkeys(c.label for c in cells))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for lab in labels:
        cs = sorted((c for c in cells if c.label == lab), key=lambda c: c.robots)
        a.plot([c.robots for c in cs], [c.rate for c in cs], "o-", label=lab)
        pts = [(c.robots, c.mean_steps) for c in cs if c.mean_steps is not None]
        if pts:
            b.plot(*zip(*pts), "o-", label=lab)
    paper = paper_row()
    ns = sorted({c.robots for c in cells} & set(paper))
    if ns:
        b.plot(ns, [paper[n] for n in ns], "k--", label="paper Table 2, ALN 32/32 (not our controller)")
        b.legend()
    a.set_xlabel("robots")
    a.set_ylabel(f"fraction finished within {steps} steps")
    a.set_ylim(0, 1.05)
    a.grid(alpha=0.3)
    a.legend()
    b.set_xlabel("robots")
    b.set_ylabel("mean steps to finish (finished runs)")
    b.grid(alpha=0.3)
    fig.suptitle("Box pushing: finish rate and time by population")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_box_push_report(results: list[dict], out_dir: str | os.PathLike, grid: Grid, unit_per_diameter: float) -> dict:
    """``box_push.md``, ``.png`` and ``.json`` (summary and every trial) in ``out_dir``; returns the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cells = summarise(results)
    fig6 = fig6_comparison(results, unit_per_diameter)
    text = ["# Box pushing: finish rate by population\n\n",
            f"`logicbots experiment box-push`: {grid.trials} seeded trials per cell, step limit {grid.steps}, "
            f"base seed {grid.base_seed}, scenario {Path(grid.scenario).name if grid.scenario else 'default'}.\n\n",
            box_push_table(cells, grid.steps), "\n![finish rate and steps](box_push.png)\n"]
    if fig6["ours"]:
        text.append(
            f"\n## Fig 6\n\nThe paper: the box moved about {FIG6_UNITS:g} units in {FIG6_STEPS} steps. "
            f"Assumption: that run ended with the box off the edge, pushed from the centre, so {FIG6_UNITS:g} units "
            f"is half the arena — {unit_per_diameter:g} units per robot diameter in our 40 d arena, and "
            f"{fig6['paper_diameters']:g} d. Ours, 5 robots, box travel after {FIG6_STEPS} steps "
            "(a run that finished earlier counts its travel when it finished):\n\n"
            "| netlist | runs | mean travel (d) | median (d) | mean travel (units) | finished by step 404 |\n"
            "|---|---:|---:|---:|---:|---:|\n")
        for label, row in fig6["ours"].items():
            text.append(f"| {label} | {row['runs']} | {row['mean_diameters']:.1f} | {row['median_diameters']:.1f} | "
                        f"{row['mean_units']:.0f} | {row['finished_by_404']} |\n")
    made = provenance()
    text.append(f"\nMade by {describe(made)}.\n")
    summary = {"grid": grid.record(), "cells": [c.__dict__ | {"rate": c.rate} for c in cells], "fig6": fig6}
    md, png, js = (out / name for name in BOX_PUSH_FILES)
    with FileSet() as files:  # the three files replaced together, or the old report left whole
        files.write(md, "".join(text).encode("utf-8"))
        try:
            plot_box_push(cells, files.path(png), grid.steps)
        except OSError as err:
            raise cannot_write(png, err) from None
        record = {"provenance": made, "summary": summary, "trials": results}
        files.write(js, json.dumps(record, indent=1).encode("utf-8"))
    return summary


def stagnation_table(cells: Sequence[Cell]) -> str:
    """Markdown: a row per variant, finish rate, mean steps, monitor/detector events per run, cyclic windows."""
    rows = ["| variant | robots | finished | mean steps | stall fires/run | cycle detector fires/run | sidesteps/run | cyclic windows (metric) |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for c in cells:
        e = c.events
        rows.append(
            f"| {c.label} | {c.robots} | {c.finished}/{c.trials} ({c.rate:.0%}) | "
            f"{'—' if c.mean_steps is None else f'{c.mean_steps:.0f}'} | "
            f"{e.get('stall.done', 0):.1f} | {e.get('cycling', 0):.1f} | {e.get('panic', 0):.1f} | "
            f"{c.cyclic_fraction:.1%} |")
    return "\n".join(rows) + "\n"


def write_variant_report(
    results: list[dict], out_dir: str | os.PathLike, grid: Grid, stem: str, title: str, intro: str
) -> dict:
    """``STEM.md`` (title, intro, the variant table) and ``STEM.json`` in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cells = summarise(results)
    where = Path(grid.scenario).name if grid.scenario else "the default world"
    text = (f"# {title}\n\n{intro} Scenario: {where}; {grid.trials} seeded trials per variant "
            f"(the same seeds for every variant), step limit {grid.steps}, base seed {grid.base_seed}.\n\n"
            + stagnation_table(cells)
            + "\nThe cyclic-window metric: a robot's 100-tick window in which it travelled at least 40% of what "
            "full speed covers but ended less than 35% of that path from where it began.\n")
    made = provenance()
    text += f"\nMade by {describe(made)}.\n"
    summary = {"grid": grid.record(), "cells": [c.__dict__ | {"rate": c.rate} for c in cells]}
    md, js = (out / name for name in variant_files(stem))
    with FileSet() as files:  # both files replaced together, or the old report left whole
        files.write(md, text.encode("utf-8"))
        record = {"provenance": made, "summary": summary, "trials": results}
        files.write(js, json.dumps(record, indent=1).encode("utf-8"))
    return summary


__all__ = [
    "BOX_PUSH_FILES",
    "CYCLE_DISPLACEMENT",
    "CYCLE_PATH",
    "CYCLE_VARIANTS",
    "CYCLE_WINDOW",
    "Cell",
    "EVENT_NETS",
    "Grid",
    "FIG6_STEPS",
    "PAPER_QUALITY",
    "STAGNATION_VARIANTS",
    "UNITS_PER_DIAMETER",
    "Variants",
    "box_push_table",
    "chip_grid",
    "fig6_comparison",
    "paper_row",
    "plot_box_push",
    "portable_path",
    "run_grid",
    "run_trial",
    "stagnation_table",
    "summarise",
    "trial_seed",
    "variant_files",
    "variant_grid",
    "write_box_push_report",
    "write_variant_report",
]
