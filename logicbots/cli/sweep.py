"""``logicbots sweep SPEC -o RESULTS.sqlite``: a parameter sweep into a resumable results file.

Argument checks and output only; the spec, grid, store and executors are
:mod:`logicbots.sweep`.  Standard output gets the result (a table of the
cells) and nothing else; progress goes to stderr when it is a terminal.
"""

from __future__ import annotations

import argparse
import sys
import time
from contextlib import contextmanager
from typing import Iterator

from ..errors import LogicbotsError
from ..resources import resolve_spec, shipped_specs
from ..batched import BATCH
from ..sweep.executors import Batched, Dask, Executor, Pool, Serial
from ..sweep.runner import missing, preflight, record
from ..sweep.spec import files, load_spec, normalised
from ..sweep.store import Store, open_store
from ..sweep.summary import cell_table
from .experiment import check_workers, usable_cores
from .outputs import check_outputs
from .progress import Progress
from . import sweep_report


def register(sub: argparse._SubParsersAction) -> None:
    cores = usable_cores()
    p = sub.add_parser(
        "sweep",
        help="run a parameter sweep from a spec into a resumable SQLite results file",
        description=(
            "Run every trial of SPEC (a YAML file: netlist, scenario, grid of parameter values, trials, "
            "steps, seed) and record one row per trial in RESULTS.sqlite, committed as each trial finishes. "
            "A sweep that was stopped (even by kill -9) continues with --resume and loses nothing; "
            "resuming with a changed spec is refused. Prints a table of the cells. "
            "`logicbots sweep report RESULTS.sqlite [-o DIR] [--json]` shows a results file as the paper's "
            "Tables 2 and 3 beside the paper's (see `logicbots sweep report --help`)."
        ),
    )
    p.add_argument("spec", metavar="SPEC",
                   help=f"the sweep spec: a YAML file, or a built-in spec by name ({', '.join(shipped_specs())})")
    p.add_argument("-o", "--output", required=True, metavar="RESULTS.sqlite",
                   help="the results file (refused if it exists, unless --resume)")
    p.add_argument("--seed", type=int, metavar="S", help="base seed, instead of the spec's")
    p.add_argument("--workers", type=int, metavar="N",
                   help=f"local worker processes (default: the usable cores, {cores} here; 1 = in this process); "
                        "results do not depend on it")
    p.add_argument("--batch", type=int, metavar="N",
                   help=f"trials a local worker steps together as arenas of one batch (default {BATCH}); 1 = each "
                        "trial alone, as on a --cluster; results do not depend on it, only the time does")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in RESULTS.sqlite: run only the trials it lacks (same spec only)")
    p.add_argument("--cluster", metavar="ADDRESS",
                   help="run the trials on this Dask distributed scheduler (tcp://host:8786) instead of locally; "
                        "needs the dask extra")
    p.set_defaults(run=run)
    sweep_report.register(sub)  # `logicbots sweep report ...` (cli.TWO_WORD_COMMANDS)


def run(args: argparse.Namespace) -> int:
    """Check everything, open the store, run the trials it lacks, print the cells."""
    if args.workers is not None:
        check_workers(args.workers)
    if args.workers is not None and args.cluster:
        raise LogicbotsError("--workers is for a local run; with --cluster the scheduler's workers run the trials")
    if args.seed is not None and args.seed < 0:
        raise LogicbotsError(f"--seed must be >= 0, got {args.seed}")
    if args.batch is not None and args.batch < 1:
        raise LogicbotsError(f"--batch must be >= 1, got {args.batch}")
    if args.batch is not None and args.batch > 1 and args.cluster:
        raise LogicbotsError("--batch is for a local run; with --cluster each trial is a task of its own (--batch 1)")
    spec = load_spec(resolve_spec(args.spec))
    if args.seed is not None:
        spec = spec.with_seed(args.seed)
    grid = spec.grid
    check_outputs([("-o", args.output)], [spec.source, *grid.netlists, grid.scenario])
    preflight(grid)
    jobs = grid.jobs()
    with _executor(args) as executor, open_store(args.output, normalised(spec), spec.axes, args.resume,
                                                 files(spec)) as store:
        todo = missing(jobs, store)
        earlier = len(jobs) - len(todo)
        start = time.monotonic()
        try:
            _run(todo, store, executor, earlier, len(jobs))
        except BaseException:
            kept = len(store.done())
            print(f"{args.output} keeps {kept} of {len(jobs)} trials; run the same command with --resume to "
                  "continue", file=sys.stderr)
            raise
        took = time.monotonic() - start
        rows = store.rows()
    print(cell_table(rows, spec.axes))
    rate = f", {len(todo) / took:.2f} trials/s" if todo and took > 0 else ""
    print(f"{args.output}: {len(rows)} trials ({len(todo)} run now in {took:.1f} s{rate}, {earlier} before)",
          file=sys.stderr)
    return 0


@contextmanager
def _executor(args: argparse.Namespace) -> Iterator[Executor]:
    """Batches, serial, a local pool, or a Dask client (connected first: an unreachable scheduler makes no results file)."""
    if not args.cluster:
        workers = args.workers or usable_cores()
        if args.batch != 1:
            yield Batched(workers, args.batch or BATCH)
        else:
            yield Serial() if workers == 1 else Pool(workers)
        return
    dask = Dask.connect(args.cluster)
    try:
        yield dask
    finally:
        dask.close()


def _run(todo: list, store: Store, executor: Executor, earlier: int, total: int) -> None:
    """Record the trials with a progress bar on a terminal: done of total, failures, rate, ETA.

    Batched, the bar and the ETA follow the batches' ticks (``Batched.on_work``),
    redrawn as they go, rather than the trials done, which come in bursts.
    """
    bar = Progress(len(todo), "sweep")
    note = f"of {total} ({earlier} before)" if earlier else ""
    now = {"done": 0, "failures": 0, "work": None}

    def draw() -> None:
        bar.update(now["done"], f"{now['failures']} not finished {note}".rstrip(), now["work"])

    def update(done: int, failures: int) -> None:
        now.update(done=done, failures=failures)
        draw()

    def work(fraction: float) -> None:
        now["work"] = fraction
        draw()

    if isinstance(executor, Batched):
        executor.on_work = work
    with bar:
        record(todo, store, executor, update)
