"""``logicbots experiment``: the measured results (box-push sweep, stagnation, cycles).

Argument checks and output only; the experiments' definitions and reports are
:mod:`logicbots.experiment`, the trials the sweep engine's (:mod:`logicbots.sweep`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Sequence

from ..errors import LogicbotsError
from ..experiment import (
    BOX_PUSH_FILES,
    CYCLE_VARIANTS,
    STAGNATION_VARIANTS,
    UNITS_PER_DIAMETER,
    Grid,
    Variants,
    chip_grid,
    run_grid,
    variant_files,
    variant_grid,
    write_box_push_report,
    write_variant_report,
)
from ..resources import NETLIST_HELP, SCENARIO_HELP, resolve_netlist, resolve_scenario
from ..world import load_scenario
from ..world.scenario import MAX_STEPS
from .outputs import check_folder
from .progress import Progress

#: Defaults: the files of a checkout when run at its top, else the shipped ones (logicbots.resources).
NETLISTS = ("netlists/avoid_goal_find.net", "netlists/subsumption.net")
STAGNATION = "scenarios/stagnation.yaml"
#: Default report folder, in the working folder: the tour must not overwrite the
#: committed docs/results/, which is regenerated with an explicit ``-o docs/results``.
OUTPUT = "results"


def usable_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS has one), at least 1."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # no sched_getaffinity (macOS, Windows)
        return os.cpu_count() or 1


#: More worker processes than this many per usable core only cost memory (each is a
#: whole Python with numpy and pymunk, ~40 MB): ``--workers 100000`` once forked
#: thousands and filled the machine's memory.
WORKERS_PER_CORE = 4

#: Trials per cell one command may ask for: beyond it a sweep would not end in a day.
MAX_SEEDS = 100_000


def check_workers(workers: int) -> None:
    """Refuse a ``--workers`` below 1 or above :data:`WORKERS_PER_CORE` per usable core, with the numbers."""
    most = WORKERS_PER_CORE * usable_cores()
    if not 1 <= workers <= most:
        raise LogicbotsError(
            f"--workers must be from 1 to {most} ({WORKERS_PER_CORE} per usable core, {usable_cores()} here), "
            f"got {workers}")


def _ints(text: str) -> tuple[int, ...]:
    try:
        out = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated whole numbers, got {text!r}") from None
    if not out or min(out) < 1:
        raise argparse.ArgumentTypeError("robot counts must be >= 1")
    return out


def _count(text: str) -> int:
    """A robot count for ``cycles --robots``: a whole number >= 1."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"a run needs at least one robot, got {n}")
    return n


def _common(p: argparse.ArgumentParser, steps: int, seeds: int) -> None:
    p.add_argument("--seeds", type=int, default=seeds, metavar="N", help=f"trials per cell (default {seeds})")
    p.add_argument("--steps", type=int, default=steps, metavar="N", help=f"step limit per run (default {steps})")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="base seed of every trial's SeedSequence (default 0)")
    cores = usable_cores()
    p.add_argument("--workers", type=int, default=cores, metavar="K",
                   help=f"worker processes (default: the usable cores, {cores} here; 1 = in-process); "
                        "results do not depend on it")
    p.add_argument("-o", "--output", default=OUTPUT, metavar="DIR",
                   help=f"report folder (default ./{OUTPUT}; the committed reports are docs/results)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "experiment",
        help="measured results: box-push sweep, stagnation, cyclic behaviour",
        description="Seeded, reproducible experiments; each writes a markdown table (and a plot) to --output.",
    )
    esub = p.add_subparsers(dest="experiment", metavar="EXPERIMENT")
    esub.required = True

    b = esub.add_parser(
        "box-push",
        help="finish rate and steps to finish by population and netlist",
        description=(
            "For each netlist and robot count run --seeds seeded trials in the default world (or --scenario), "
            "and write box_push.md (table), box_push.png (plot) and box_push.json to --output."
        ),
    )
    b.add_argument("--robots", type=_ints, default=(5, 7, 9, 11, 13, 15, 17, 19), metavar="N,N,...",
                   help="robot counts (default 5,7,...,19)")
    b.add_argument("--netlists", nargs="+", default=list(NETLISTS), metavar="FILE",
                   help=f"netlists to compare, each {NETLIST_HELP} (default {' '.join(NETLISTS)})")
    b.add_argument("--scenario", metavar="FILE", help=f"{SCENARIO_HELP} (default: the built-in box-pushing world)")
    b.add_argument("--chip", action="append", default=[], metavar="FILE.jed",
                   help="also run the one --netlists netlist from this fuse map (as simulate --chip), on the same "
                   "seeds: the report has a row for the netlist and one for its chip")
    b.add_argument("--units-per-diameter", type=float, default=UNITS_PER_DIAMETER, metavar="U",
                   help=f"SimbotCity units per robot diameter for the Fig 6 comparison (default {UNITS_PER_DIAMETER:g}: "
                   "Fig 6's 130 units taken as half the arena)")
    _common(b, 1000, 20)
    b.set_defaults(run=run_box_push)

    s = esub.add_parser(
        "stagnation",
        help="robots evenly around the box: stagnation monitor off vs on, cycle detector off vs on",
        description=(
            "Run subsumption.net (or --netlist) in scenarios/stagnation.yaml with its switch wires "
            "monitor_on / cycle_on set to 0 or 1, and write stagnation.md and stagnation.json to --output."
        ),
    )
    s.add_argument("--netlist", default=NETLISTS[1], metavar="FILE", help=f"netlist with the switch wires (default {NETLISTS[1]})")
    s.add_argument("--scenario", default=STAGNATION, metavar="FILE", help=f"{SCENARIO_HELP} (default {STAGNATION})")
    _common(s, 1000, 20)
    s.set_defaults(run=run_stagnation)

    c = esub.add_parser(
        "cycles",
        help="the cyclic-behaviour detector off vs on: how often it fires, the finish rate",
        description=(
            "Run subsumption.net (or --netlist) with its switch wire cycle_on set to 0 and 1 and write "
            "cycles.md and cycles.json to --output: finish rate, detector fires per run and the trajectory "
            "metric of cyclic motion."
        ),
    )
    c.add_argument("--netlist", default=NETLISTS[1], metavar="FILE", help=f"netlist with the switch wires (default {NETLISTS[1]})")
    c.add_argument("--scenario", metavar="FILE", help=f"{SCENARIO_HELP} (default: the built-in box-pushing world)")
    c.add_argument("--robots", type=_count, default=5, metavar="N", help="robots (default 5)")
    _common(c, 1000, 40)
    c.set_defaults(run=run_cycles)


def _resolve_inputs(args: argparse.Namespace) -> None:
    """Netlist and scenario arguments as files: an existing path, else the shipped file it names."""
    if getattr(args, "netlists", None):
        args.netlists = [resolve_netlist(n) for n in args.netlists]
    if getattr(args, "netlist", None):
        args.netlist = resolve_netlist(args.netlist)
    if args.scenario:
        args.scenario = resolve_scenario(args.scenario)


def _check(args: argparse.Namespace, reports: Sequence[str]) -> None:
    """Refuse what the sweep could not use, and a report folder it could not write, before any trial runs."""
    _resolve_inputs(args)
    for option, value, most in (("--seeds", args.seeds, MAX_SEEDS), ("--steps", args.steps, MAX_STEPS)):
        if not 1 <= value <= most:
            raise LogicbotsError(f"{option} must be from 1 to {most:,}, got {value}")
    check_workers(args.workers)
    if args.seed < 0:  # as simulate --seed: a seed is a whole number >= 0
        raise LogicbotsError(f"--seed must be >= 0, got {args.seed}")
    upd = getattr(args, "units_per_diameter", 1.0)
    if not (math.isfinite(upd) and upd > 0):
        raise LogicbotsError(f"--units-per-diameter must be a finite number > 0, got {upd:g}")
    inputs = [*getattr(args, "netlists", ()), getattr(args, "netlist", None), args.scenario, *getattr(args, "chip", ())]
    check_folder(args.output, reports, inputs)  # made when the report is written, after the sweep


def _sweep(grid: Grid, args: argparse.Namespace, label: str) -> list[dict]:
    """Run the grid with a progress bar on a terminal."""
    bar = Progress(1, label)

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.update(done)

    with bar:
        return run_grid(grid, workers=args.workers, progress=update)


def _show(summary: dict, args: argparse.Namespace, stem: str) -> None:
    """Print the summary (``--json``) or the markdown report just written."""
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        print((Path(args.output) / f"{stem}.md").read_text(encoding="utf-8"))


def run_box_push(args: argparse.Namespace) -> int:
    """``experiment box-push``: the population sweep and its report."""
    _check(args, BOX_PUSH_FILES)
    grid = Grid(tuple(args.netlists), tuple(args.robots), args.seeds, args.steps, args.seed, args.scenario)
    if args.chip:
        grid = chip_grid(grid, args.chip)
    results = _sweep(grid, args, "box-push")
    summary = write_box_push_report(results, args.output, grid, args.units_per_diameter)
    _show(summary, args, "box_push")
    if not args.json:
        print(f"wrote {os.path.join(args.output, 'box_push.md')}, box_push.png, box_push.json", file=sys.stderr)
    return 0


def _run_variants(args: argparse.Namespace, variants: Variants, robots: int) -> int:
    """Run every switch setting of ``args.netlist`` on the same seeds and write ``STEM.md``/``.json``."""
    _check(args, variant_files(variants.stem))
    grid = variant_grid(variants, args.netlist, robots, args.seeds, args.steps, args.seed, args.scenario)
    results = _sweep(grid, args, variants.stem)
    summary = write_variant_report(results, args.output, grid, variants.stem, variants.title, variants.intro)
    _show(summary, args, variants.stem)
    return 0


def run_stagnation(args: argparse.Namespace) -> int:
    """``experiment stagnation``: the scenario's fixed ring of robots, monitor and detector switched."""
    robots = load_scenario(resolve_scenario(args.scenario)).n_robots  # the scenario's own fixed poses
    return _run_variants(args, STAGNATION_VARIANTS, robots)


def run_cycles(args: argparse.Namespace) -> int:
    """``experiment cycles``: the cyclic-behaviour detector off vs on."""
    return _run_variants(args, CYCLE_VARIANTS, args.robots)
