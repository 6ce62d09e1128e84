"""The ``logicbots`` command: argument parsing and printing only.

Each sub-module of this package registers its subcommands with
``register(subparsers)``; every command is a thin wrapper over a library call
that tests can make directly.  User errors (the :class:`LogicbotsError`
family) are printed as ``file:line:col: error: …`` without a traceback, and the
exit status is 1.

Three things every command gets here, once, rather than each on its own:
SIGTERM is raised as :class:`Terminated` in the main thread, so temporary
files are removed and worker pools stopped on the way out (exit 143, like
Ctrl-C's 130); a full standard output (``> /dev/full``) is one error line and
exit 1; a closed pipe (``| head -1``) ends the command quietly with 141, the
status of a Unix tool that SIGPIPE stopped.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import signal
import sys
from contextlib import contextmanager
from typing import Iterator, Sequence

from ..errors import LogicbotsError
from ..resources import NAMING_RULE

#: Sub-modules of ``logicbots.cli`` that register subcommands, in --help order.
COMMAND_MODULES: tuple[str, ...] = ("lang", "simulate", "eval", "bench", "pal", "aln", "experiment", "sweep")
#: Two-word commands and the parser that reads each: ``sweep`` takes a free-form SPEC first, so
#: ``sweep report`` cannot be an argparse sub-command of it (a spec named report: ``sweep ./report``).
TWO_WORD_COMMANDS: dict[tuple[str, str], str] = {("sweep", "report"): "sweep-report"}


class _Version(argparse.Action):
    """``--version``: print :func:`logicbots.version.version_text` and exit (git runs only when asked)."""

    def __init__(self, option_strings: Sequence[str], dest: str, help: str | None = None) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, help=help)

    def __call__(self, parser: argparse.ArgumentParser, namespace: object, values: object, option: str | None = None) -> None:
        from ..version import version_text

        print(version_text())
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The whole command line, every module's subcommands registered."""
    parser = argparse.ArgumentParser(
        prog="logicbots",
        description=(
            "Combinational-logic box-pushing robots (Kube & Zhang 1993): write a "
            "robot as a netlist, simulate a swarm in a pymunk world, and export "
            "the same logic as PAL/GAL equations and JEDEC fuse maps."
        ),
        epilog=NAMING_RULE,
    )
    parser.add_argument("--version", action=_Version, help="print the version (and the git commit in a checkout)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


class Terminated(BaseException):
    """SIGTERM arrived: raised in the main thread so every ``finally`` and ``with`` exit runs.

    A ``BaseException``, like ``KeyboardInterrupt``, so no ``except Exception``
    on the way swallows it.
    """


#: Exit statuses: 128 + the signal's number, as a shell reports a process the signal stopped.
STATUS_INTERRUPTED = 128 + signal.SIGINT
STATUS_TERMINATED = 128 + signal.SIGTERM
STATUS_BROKEN_PIPE = 128 + 13  # SIGPIPE's number on Linux and the BSDs (Windows has no SIGPIPE)
#: errno values of a write the disk or the device refused (not a bug in a command).
_WRITE_FAILURES = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EROFS}


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; returns the exit status (1 for a user error, printed located)."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if tuple(argv[:2]) in TWO_WORD_COMMANDS:
        argv = [TWO_WORD_COMMANDS[tuple(argv[:2])], *argv[2:]]
    args = parser.parse_args(argv)
    with _sigterm_raises():
        try:
            status = int(args.run(args) or 0)
            sys.stdout.flush()  # a full disk or a closed pipe shows here, not at interpreter exit
        except LogicbotsError as err:
            print(err.render(), file=sys.stderr)
            status = 1
        except KeyboardInterrupt:
            print("interrupted", file=sys.stderr)
            status = STATUS_INTERRUPTED
        except Terminated:
            print("terminated (SIGTERM): a file not finished keeps its old contents; a sweep's results keep every finished trial",
                  file=sys.stderr)
            status = STATUS_TERMINATED
        except BrokenPipeError:
            _drop_stdout()
            return STATUS_BROKEN_PIPE
        except OSError as err:
            if err.filename is None and err.errno in _WRITE_FAILURES:
                print(f"error: cannot write standard output: {err.strerror}", file=sys.stderr)
                _drop_stdout()
            else:
                print(f"error: {err.filename + ': ' if err.filename else ''}{err.strerror or err}", file=sys.stderr)
            status = 1
    return status


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """SIGTERM raises :class:`Terminated` for the block (the old handler back afterwards)."""
    def terminate(signum: int, frame: object) -> None:
        raise Terminated

    try:
        old = signal.signal(signal.SIGTERM, terminate)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _drop_stdout() -> None:
    """Point the real stdout at /dev/null, so the flush at exit cannot fail a second time with a traceback."""
    if sys.stdout is not sys.__stdout__ or sys.stdout is None:
        return  # a test's captured stream: nothing is flushed at exit
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass
