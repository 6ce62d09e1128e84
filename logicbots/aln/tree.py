"""ALN trees: the nested form that is written and compiled, and the heap form that trains.

An Adaptive Logic Network (Armstrong; paper §4.2.2) is a binary tree whose
nodes compute AND, OR, LEFT (the left child) or RIGHT of their two children
over leaves that are inputs, possibly complemented (complements only at the
leaves).  All four node functions agree on (0,0) → 0 and (1,1) → 1, so a node
is two bits: its outputs for the children's values (1,0) and (0,1)::

    (f10, f01) = (0, 0) AND   (1, 0) LEFT   (0, 1) RIGHT   (1, 1) OR

*Nested form* (:class:`Leaf`, :class:`Node`) is what ``aln`` blocks in a
``.net`` file hold and what :mod:`logicbots.aln.compile` folds into IR cells.
*Heap form* (:class:`HeapTree`) is a complete binary tree in one array
(node ``i`` has children ``2i+1`` and ``2i+2``; the first ``n_leaves - 1``
entries are nodes, the rest leaves), held as plain lists because training
touches one entry at a time and numpy's per-element cost would dominate.

Masks: an entry's output on many patterns at once is a Python-int bit mask
(bit p = pattern p); a node's mask from its children's masks ``a``, ``b`` is
``a | b`` (OR), ``a`` (LEFT), ``b`` (RIGHT) or ``a & b`` (AND).
:meth:`HeapTree.masks` computes every entry's, :func:`refresh` the ones a
change of node functions affects.  Both write that choice out rather than
call a function for it: they are the trainer's innermost loops, where the
call cost as much as the work.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Union

import numpy as np

#: Node function by its two bits (f10, f01).
FUNCTION_OF_BITS = {(0, 0): "and", (1, 0): "left", (0, 1): "right", (1, 1): "or"}


@dataclass(frozen=True)
class Leaf:
    """An input (an index into the input list, or a signal name), complemented if ``negated``."""

    input: int | str
    negated: bool = False


@dataclass(frozen=True)
class Node:
    """``op`` (``and``, ``or``, ``left``, ``right``) of two subtrees."""

    op: str
    left: "Tree"
    right: "Tree"


Tree = Union[Leaf, Node]


@dataclass
class HeapTree:
    """A tree in heap layout with mutable node functions (the trainer's working form)."""

    n_inputs: int
    leaf_input: list[int]  # per leaf: which input
    leaf_neg: list[int]  # per leaf: 1 = complemented
    f10: list[int]  # per node
    f01: list[int]

    @property
    def n_leaves(self) -> int:
        return len(self.leaf_input)

    @property
    def n_nodes(self) -> int:
        return self.n_leaves - 1

    @classmethod
    def random(cls, n_leaves: int, n_inputs: int, rng: np.random.Generator) -> "HeapTree":
        """Random leaves (input and complement) and random node functions, all from ``rng``."""
        if n_leaves < 1:
            raise ValueError(f"an ALN tree needs at least 1 leaf, got {n_leaves}")
        if n_inputs < 1:
            raise ValueError("an ALN tree needs at least 1 input")
        draws = rng.integers(0, 2, size=(2, n_leaves - 1))
        return cls(
            n_inputs,
            rng.integers(0, n_inputs, size=n_leaves).tolist(),
            rng.integers(0, 2, size=n_leaves).tolist(),
            draws[0].tolist(),
            draws[1].tolist(),
        )

    def copy(self) -> "HeapTree":
        return HeapTree(self.n_inputs, list(self.leaf_input), list(self.leaf_neg), list(self.f10), list(self.f01))

    def masks(self, columns: list[int], all_ones: int) -> list[int]:
        """Every entry's output as a bit mask over patterns (``columns[j]``: input j's mask)."""
        m = self.n_nodes
        out = [0] * (m + self.n_leaves)
        for k, (j, neg) in enumerate(zip(self.leaf_input, self.leaf_neg)):
            out[m + k] = columns[j] ^ all_ones if neg else columns[j]
        f10, f01 = self.f10, self.f01
        for i in range(m - 1, -1, -1):
            a, b = out[2 * i + 1], out[2 * i + 2]
            if f10[i]:
                out[i] = a | b if f01[i] else a
            else:
                out[i] = b if f01[i] else a & b
        return out

    def nested(self, names: list[str] | None = None) -> Tree:
        """The nested form (leaves name inputs by index, or by ``names``)."""
        m = self.n_nodes

        def leaf(k: int) -> Leaf:
            j = self.leaf_input[k]
            return Leaf(names[j] if names is not None else j, bool(self.leaf_neg[k]))

        built: list[Tree | None] = [None] * m
        for i in range(m - 1, -1, -1):
            kids = [built[c] if c < m else leaf(c - m) for c in (2 * i + 1, 2 * i + 2)]
            built[i] = Node(FUNCTION_OF_BITS[(self.f10[i], self.f01[i])], kids[0], kids[1])
        return built[0] if m else leaf(0)


def refresh(masks: list[int], f10: list[int], f01: list[int], nodes: Iterable[int]) -> bool:
    """Recompute each of ``nodes`` and its ancestors, stopping at the first whose mask comes out unchanged.

    Why stopping there is right: nothing above a node whose mask did not
    change depends on the change.  The nodes can be refreshed in any order (a
    node refreshed early from a stale child is recomputed when that child's
    refresh reaches it).  An ancestor shared by several nodes may be
    recomputed more than once; measured, that costs less than finding the
    union of the paths first (a set and a sort, or a bit set taken highest
    index first).  Returns whether the root's mask changed.
    """
    root = False
    for i in nodes:
        while True:
            a, b = masks[2 * i + 1], masks[2 * i + 2]
            if f10[i]:
                new = a | b if f01[i] else a
            else:
                new = b if f01[i] else a & b
            if new == masks[i]:
                break
            masks[i] = new
            if not i:
                root = True
                break
            i = (i - 1) // 2
    return root


def tree_text(tree: Tree) -> str:
    """The ``aln`` block syntax of a nested tree with named leaves: ``or(and(a, ~b), c)``."""
    out: list[str] = []
    stack: list[Tree | str] = [tree]
    while stack:
        t = stack.pop()
        if isinstance(t, str):
            out.append(t)
        elif isinstance(t, Leaf):
            out.append(("~" if t.negated else "") + str(t.input))
        else:
            out.append(t.op + "(")
            stack.extend((")", t.right, ", ", t.left))
    return "".join(out)


def count_nodes(tree: Tree) -> tuple[int, int]:
    """(nodes, leaves) of a nested tree."""
    nodes = leaves = 0
    stack = [tree]
    while stack:
        t = stack.pop()
        if isinstance(t, Leaf):
            leaves += 1
        else:
            nodes += 1
            stack.extend((t.left, t.right))
    return nodes, leaves
