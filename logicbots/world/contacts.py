"""Contacts from ``pymunk.batch`` arbiter rows, for one arena or many at once.

Why one function for both: a lone :class:`~.world.World` with many contacts
and a :class:`~.batch.BatchWorld` (every arena's arbiters read into one
buffer) need the same thing — which robot touches something, the unit vector
toward the contact, and the set of touching pairs (a pair that was not
touching the tick before is a new collision) — and numpy's per-call cost is
paid once for all arenas rather than once per arena.

A body is named by a *code* within its arena: robot ``k`` -> ``k``, the box
-> ``n``, any other body (the walls' static body) -> ``n + 1``.  A touching
pair is the key ``min * (n + 2) + max`` of its codes, made unique across
arenas as ``arena * span + key``.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np


class BodyCodes:
    """Body id -> code, for arenas given as (ids of box then robots, robot count)."""

    def __init__(self, arenas: Sequence[tuple[np.ndarray, int]]) -> None:
        ns = [n for _, n in arenas]
        ids = np.concatenate([np.asarray(i, dtype=np.uint64) for i, _ in arenas] or [np.zeros(0, np.uint64)])
        codes = np.concatenate([np.concatenate([[n], np.arange(n)]) for n in ns] or [np.zeros(0)]).astype(np.int64)
        order = np.argsort(ids, kind="stable")
        self._sorted = ids[order]
        self._code = codes[order]
        self.n = np.array(ns, dtype=np.int64)
        #: Every arena's pair keys are below this.
        self.span = (max(ns, default=0) + 2) ** 2

    def code_of(self, ids: np.ndarray, n: np.ndarray | int) -> np.ndarray:
        """Codes of body ``ids`` (uint64) in arenas of ``n`` robots; an id not listed is a wall (``n + 1``)."""
        if not len(self._sorted):
            return np.asarray(n) + 1 + np.zeros(len(ids), np.int64)
        pos = np.searchsorted(self._sorted, ids)
        pos = np.minimum(pos, len(self._sorted) - 1)
        hit = self._sorted[pos] == ids
        return np.where(hit, self._code[pos], n + 1)


def touching(
    codes: BodyCodes, ints: np.ndarray, normals: np.ndarray, arena: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Robot contacts and touching pairs of arbiter rows.

    ``ints``: (M, 3) body a id, body b id, contact count per arbiter;
    ``normals``: (M, 2), pointing from body a to body b; ``arena``: (M,) the
    index (into ``codes``) of each arbiter's arena.  Returns ``robot``,
    ``nx``, ``ny`` and ``row_arena`` — one row per robot in a touching
    arbiter that involves a robot, in arbiter order (body a's row before b's;
    a robot's contact lies along the normal if it is a, against it if b) —
    and the sorted unique pair keys ``arena * span + key``.
    """
    live = ints[:, 2] > 0
    arb = arena[live]
    n = codes.n[arb]
    a = codes.code_of(ints[live, 0].astype(np.uint64), n)
    b = codes.code_of(ints[live, 1].astype(np.uint64), n)
    normal = normals[live]
    robot_a, robot_b = a < n, b < n
    keep = robot_a | robot_b
    if not keep.all():
        a, b, n, arb, normal = a[keep], b[keep], n[keep], arb[keep], normal[keep]
        robot_a, robot_b = robot_a[keep], robot_b[keep]
    side = np.stack([robot_a, robot_b], axis=1).ravel()
    robot = np.stack([a, b], axis=1).ravel()[side]
    nx = np.stack([normal[:, 0], -normal[:, 0]], axis=1).ravel()[side]
    ny = np.stack([normal[:, 1], -normal[:, 1]], axis=1).ravel()[side]
    row_arena = np.repeat(arb, 2)[side]
    keys = np.sort(arb * codes.span + np.minimum(a, b) * (n + 2) + np.maximum(a, b))
    if len(keys) > 1:  # np.unique, without its hash table (slower here for a few hundred keys)
        keys = keys[np.concatenate([[True], keys[1:] != keys[:-1]])]
    return robot, nx, ny, row_arena, keys


def new_pairs(keys: np.ndarray, before: np.ndarray) -> np.ndarray:
    """The keys (sorted unique) not among ``before`` (sorted unique): pairs that began touching."""
    if not len(before):
        return keys
    return keys[~np.isin(keys, before, assume_unique=True)]


__all__ = ["BodyCodes", "new_pairs", "touching"]
