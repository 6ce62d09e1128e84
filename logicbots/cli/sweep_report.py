"""``logicbots sweep report RESULTS.sqlite [-o DIR] [--json]``: a sweep's Tables 2 and 3 beside the paper's.

Argument checks and output only; the tables, ρ and the files are
:mod:`logicbots.sweep.report`.  Standard output gets the result (the
tables, or with ``--json`` one JSON document) and nothing else; what was
written is said on stderr.

Why two words reach a parser of their own: ``logicbots sweep`` takes a
free-form SPEC as its first argument (a path or a built-in spec's name), so
it cannot also have argparse sub-commands.  :func:`logicbots.cli.main`
reads ``sweep report …`` as the command ``sweep-report`` (this parser); a
spec file that is really called ``report`` is run as ``logicbots sweep
./report``.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import LogicbotsError
from ..sweep.report import (
    DEFAULT_RESAMPLES,
    MAX_RESAMPLES,
    build_report,
    json_report,
    load_provenance,
    load_results,
    report_files,
    text_report,
    write_report,
)
from .outputs import check_folder

#: The parser's name: ``logicbots sweep report`` is rewritten to it (cli.TWO_WORD_COMMANDS).
COMMAND = "sweep-report"


def register(sub: argparse._SubParsersAction) -> None:
    # No help=: the two-word form is the one listed, in `logicbots sweep --help`.
    p = sub.add_parser(
        COMMAND,
        prog="logicbots sweep report",
        description=(
            "Print a sweep's Tables 2 and 3 in the paper's layout (rows: ALN quality, columns: robots; Table 2: "
            "mean steps over the finished trials, N/A where all failed; Table 3: failures of the trials run) "
            "beside Kube & Zhang's, with Spearman's rho of the failure counts over the shared cells and a "
            "bootstrap interval over trials. With -o, also write the tables as CSV, a markdown page and heat "
            "maps (ours beside the paper's, one colour scale). Any other swept axis gives a table per value."
        ),
    )
    p.add_argument("results", metavar="RESULTS.sqlite", help="a results file of `logicbots sweep`")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="write sweep_report.md, table2/table3/trials CSV and table2/table3 PNG here (made if missing)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON document instead of tables")
    p.add_argument("--bootstrap", type=int, default=DEFAULT_RESAMPLES, metavar="N",
                   help=f"bootstrap resamples for rho's interval (default {DEFAULT_RESAMPLES}, at most "
                        f"{MAX_RESAMPLES:,}; 0: no interval)")
    p.add_argument("--bootstrap-seed", type=int, default=0, metavar="S",
                   help="seed of the bootstrap's one numpy Generator (default 0): the same seed, the same interval")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Check the output folder, read the results, compute, print; write the files when asked."""
    if args.bootstrap_seed < 0:
        raise LogicbotsError(f"--bootstrap-seed must be >= 0, got {args.bootstrap_seed}")
    if args.output is not None:
        check_folder(args.output, (), [args.results])
    spec, rows = load_results(args.results)
    report = build_report(args.results, spec, rows, args.bootstrap, args.bootstrap_seed,
                          made_by=load_provenance(args.results))
    written: list[str] = []
    if args.output is not None:
        check_folder(args.output, report_files(report), [args.results])
        written = write_report(report, args.output)
    if args.json:
        print(json.dumps(json_report(report, written), indent=1))
    else:
        print(text_report(report), end="")
    if written:
        print(f"wrote {len(written)} files in {args.output}: {', '.join(report_files(report))}", file=sys.stderr)
    return 0
