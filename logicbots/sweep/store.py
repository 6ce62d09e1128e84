"""A sweep's results in SQLite: one row per trial, committed as each finishes.

Why SQLite: a sweep of thousands of trials may be killed at any moment
(``kill -9``, a full disk, a closed laptop) and must continue where it
stopped.  Each trial's row is its own transaction (WAL journal,
``synchronous=FULL``), so a kill loses at most the trials still running; the
table's ``UNIQUE (cell, trial)`` key makes a second row for a trial an error
rather than a silent double count, and a resumed sweep runs only the keys
the table lacks.

The ``meta`` table holds the normalised spec the rows were made from
(:func:`open_store` refuses to add rows made by another spec, naming what
changed), where its files were, and the time the sweep began.  This file grows in place by design:
it is the one output not written whole by temp file and rename
(:mod:`logicbots.files`), because its point is to keep every finished trial.

Columns: ``cell`` (the cell's canonical JSON, :func:`~logicbots.sweep.grid.cell_key`),
``trial``, ``seed``, one column per axis (``netlist``, ``robots``, then each
scenario key path, e.g. ``"box.friction"``), ``finished``, ``steps``,
``box_travel``, ``events`` (JSON), ``wall_time`` (seconds in the worker: the trial's own, or batched
(:class:`~logicbots.sweep.executors.Batched`) from its batch's start to its end),
``code_version`` (:func:`logicbots.provenance.code_version`) and ``result``
(the whole :func:`~logicbots.sweep.trial.run_trial` dict as JSON).
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from contextlib import contextmanager
from typing import Any, Iterable, Iterator, Sequence

from ..errors import LogicbotsError
from ..provenance import provenance
from .grid import Job

#: Bumped when the tables change shape; a store of another format is refused.
FORMAT = 1
#: Columns every trial row has, after the axis columns.
RESULT_COLUMNS = ("finished", "steps", "box_travel", "events", "wall_time", "code_version", "result")


def _quote(name: str) -> str:
    """An SQL identifier for an axis name (``box.friction`` has a dot)."""
    return '"' + name.replace('"', '""') + '"'


class Store:
    """An open results file: the spec it belongs to, the keys done, and :meth:`add` for each new trial."""

    def __init__(self, path: str, db: sqlite3.Connection, axes: Sequence[str]) -> None:
        self.path = path
        self.db = db
        self.axes = tuple(axes)

    def done(self) -> set[tuple[str, int]]:
        """The (cell, trial) keys already recorded."""
        return {(c, t) for c, t in self.db.execute("SELECT cell, trial FROM trials")}

    def add(self, job: Job, result: dict, wall_time: float, code_version: str) -> None:
        """Record one finished trial in its own transaction (an error if its key is already there)."""
        params = job.params
        values = [job.cell_key, job.trial, job.seed, *(params.get(a) for a in self.axes),
                  int(bool(result["finished"])), int(result["steps"]), float(result["box_displacement"]),
                  json.dumps(result["events"], sort_keys=True), float(wall_time), code_version,
                  json.dumps(result, sort_keys=True)]
        cols = ", ".join(["cell", "trial", "seed", *map(_quote, self.axes), *RESULT_COLUMNS])
        marks = ", ".join("?" * len(values))
        with _transaction(self.db):
            self.db.execute(f"INSERT INTO trials ({cols}) VALUES ({marks})", values)

    def rows(self) -> list[dict[str, Any]]:
        """Every trial row as a dict, in (cell, trial) order."""
        return _rows(self.db)

    def close(self) -> None:
        """Close the connection (every row is already committed)."""
        self.db.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_store(
    path: str | os.PathLike, spec: dict, axes: Sequence[str], resume: bool, files: dict | None = None
) -> Store:
    """The results file at ``path`` for ``spec`` (normalised, JSON-able), made or continued.

    Without ``resume`` an existing file is refused (its trials are kept);
    with it, a file made by a different spec is refused with what differs.
    ``files`` (where the inputs were) is recorded in a new file, not compared.
    """
    name = os.fspath(path)
    exists = os.path.exists(name)
    if exists and not resume:
        raise LogicbotsError(f"{name} already exists: give --resume to continue that sweep, or choose another file")
    if exists and not os.path.isfile(name):
        raise LogicbotsError(f"cannot write {name}: it is not a file")
    try:
        db = sqlite3.connect(name, timeout=30, isolation_level=None)  # transactions explicit: _transaction
    except sqlite3.Error as err:
        raise LogicbotsError(f"cannot write {name}: {err}") from None
    try:
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=FULL")
        if exists and db.execute("SELECT count(*) FROM sqlite_master").fetchone()[0]:
            _check_existing(db, name, spec)
        else:  # new, or killed before its tables were committed (nothing in it to keep)
            _create(db, spec, axes, files or {})
    except sqlite3.DatabaseError as err:
        db.close()
        raise LogicbotsError(f"{name}: not a sweep results file ({err})") from None
    except BaseException:
        db.close()
        raise
    return Store(name, db, axes)


@contextmanager
def _transaction(db: sqlite3.Connection) -> Iterator[None]:
    """One committed transaction for the block, rolled back if it fails."""
    db.execute("BEGIN IMMEDIATE")
    try:
        yield
    except BaseException:
        db.execute("ROLLBACK")
        raise
    db.execute("COMMIT")


def _rows(db: sqlite3.Connection) -> list[dict[str, Any]]:
    cur = db.execute("SELECT * FROM trials ORDER BY cell, trial")
    names = [d[0] for d in cur.description]
    return [dict(zip(names, row)) for row in cur]


def _create(db: sqlite3.Connection, spec: dict, axes: Sequence[str], files: dict) -> None:
    """The tables of a new results file, its spec and its inputs' places, in one transaction."""
    axis_cols = "".join(f", {_quote(a)}" for a in axes)
    with _transaction(db):
        db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        db.execute(
            "CREATE TABLE trials (id INTEGER PRIMARY KEY, cell TEXT NOT NULL, trial INTEGER NOT NULL, "
            f"seed INTEGER NOT NULL{axis_cols}, finished INTEGER NOT NULL, steps INTEGER NOT NULL, "
            "box_travel REAL NOT NULL, events TEXT NOT NULL, wall_time REAL NOT NULL, "
            "code_version TEXT NOT NULL, result TEXT NOT NULL, UNIQUE (cell, trial))")
        db.executemany("INSERT INTO meta VALUES (?, ?)", [
            ("format", str(FORMAT)),
            ("spec", json.dumps(spec)),  # in the spec's order: its axes' order is the grid's
            ("files", json.dumps(files)),
            ("started", time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())),
            ("provenance", json.dumps(provenance())),  # the versions a trial's numbers depend on
        ])


def stored_spec(db: sqlite3.Connection, name: str) -> dict:
    """The spec a results file was made by (refused when the file is not one of ours)."""
    try:
        meta = dict(db.execute("SELECT key, value FROM meta"))
    except sqlite3.DatabaseError:
        raise LogicbotsError(f"{name}: not a sweep results file (no meta table)") from None
    if meta.get("format") != str(FORMAT):
        raise LogicbotsError(f"{name}: results format {meta.get('format')}, this logicbots writes {FORMAT}")
    return json.loads(meta["spec"])


#: Versions whose change changes trials (logicbots.provenance): a resumed sweep must run under the same.
PHYSICS = ("pymunk", "chipmunk")


def stored_provenance(db: sqlite3.Connection) -> dict | None:
    """The versions that started a results file (None: a file from before they were recorded)."""
    row = db.execute("SELECT value FROM meta WHERE key = 'provenance'").fetchone()
    return json.loads(row[0]) if row else None


def _check_existing(db: sqlite3.Connection, name: str, spec: dict) -> None:
    """Refuse to continue a file another spec, or another physics library, made, naming each difference."""
    old = stored_spec(db, name)
    changes = spec_changes(old, spec)
    if changes:
        raise LogicbotsError(f"{name} was made by another spec; --resume continues only the same sweep: "
                             + "; ".join(changes))
    recorded = stored_provenance(db)
    if recorded is not None:
        running = provenance()
        other = [f"{k} {recorded.get(k)} -> {running.get(k)}" for k in PHYSICS if recorded.get(k) != running.get(k)]
        if other:
            raise LogicbotsError(f"{name} was started under another physics library; resuming would mix trials "
                                 f"that are not comparable: {'; '.join(other)}")


def spec_changes(old: dict, new: dict, prefix: str = "") -> list[str]:
    """``key: old -> new`` for every key of two normalised specs that differs (``grid.robots``: nested keys dotted)."""
    out = []
    for k in [*old, *(k for k in new if k not in old)]:
        a, b = old.get(k), new.get(k)
        if a == b:
            continue
        if isinstance(a, dict) and isinstance(b, dict):
            out += spec_changes(a, b, f"{prefix}{k}.")
        else:
            out.append(f"{prefix}{k}: {json.dumps(a)} -> {json.dumps(b)}")
    return out


def read_rows(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every trial row of a results file, in (cell, trial) order."""
    name = os.fspath(path)
    if not os.path.isfile(name):  # connecting would make an empty database
        raise LogicbotsError(f"cannot read {name}: no such file")
    db = sqlite3.connect(name)
    try:
        return _rows(db)
    finally:
        db.close()


def without(rows: Iterable[dict], *columns: str) -> list[dict]:
    """``rows`` without the named columns (``id``, ``wall_time``: what differs between two identical sweeps)."""
    return [{k: v for k, v in r.items() if k not in columns} for r in rows]


__all__ = ["FORMAT", "PHYSICS", "Store", "open_store", "read_rows", "spec_changes", "stored_provenance", "stored_spec",
           "without"]
