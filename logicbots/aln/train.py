"""Training ALN trees (Armstrong's adaptation, heuristic responsibility) and setting their quality.

Our reconstruction of Armstrong's adaptation (W. W. Armstrong and J. Gecsei,
"Adaptation algorithms for binary tree networks", IEEE Trans. SMC 9 (1979)
276-285; US patent 3,934,231).  The paper gives only the node functions and
that trees are trained; every detail below is our choice, measured:

* a node keeps counters c10, c01 in 0..CMAX; its bits are ``c > CMAX/2``.
  With CMAX = 1 (the default; best on the paper-sized task) a counter *is*
  its bit: moving it toward the desired value ``d`` sets it to ``d``.  A
  larger CMAX gives a node inertia, which bigger teachers need (measured on
  arbiters/priority10.net, 10 inputs: 512-leaf trees train with CMAX 3 or 5
  and stall with 1);
* training is error-driven: for each pattern the tree gets wrong, the root is
  made responsible for reaching ``d``.  At a responsible node whose children
  give (a, b) for this pattern: if a ≠ b the bit for that pair becomes d; then
  responsibility passes to both children if a = b or the node is LEFT/RIGHT,
  and for AND to the left child if b = 1 and to the right if a = 1, for OR to
  the left if b = 0 and to the right if a = 0 (the child whose value the node
  passes).  Leaves do not adapt;
* an epoch presents every training pattern once, in an order drawn from the
  run's one Generator; training stops when every pattern is right or after
  ``max_epochs`` (then a fresh random tree is drawn from the same Generator
  and training starts over, so a tree that stalls costs time, not results).

One tree per output bit, or an odd forest per bit whose majority vote is the
bit.  Values are Python-int bit masks over the patterns (bit p = pattern p),
so a node's output on every pattern is one ``&``/``|``; after an adaptation
only the changed nodes' ancestors are recomputed.

Lower qualities (``degrade``): the fully trained forest is changed one node
bit or leaf complement at a time, each change accepted only when the
whole-command quality on the full truth table stays at or above the target
and drops, until it equals the target exactly.  Why not stop training early:
quality does not rise one pattern at a time (one adaptation can fix or break
several patterns), so a run can jump past K and an early stop cannot promise
exactly K; degrading can, and every K-tree is still a tree the trainer could
have produced (only node functions and leaf complements differ).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .data import TrainingSet
from .tree import HeapTree, refresh

#: Epochs before a stalled tree is replaced by a fresh one.
MAX_EPOCHS = 100
#: Fresh trees tried per output bit before training gives up.
MAX_RESTARTS = 20


class TrainingError(ValueError):
    """A request no procedure can meet (the message says why)."""


@dataclass
class TrainedBit:
    """The forest of one output bit and what training it cost."""

    name: str
    trees: list[HeapTree]
    epochs: int  # summed over the forest, restarts included
    restarts: int = 0


@dataclass
class TrainedArbiter:
    """Every output bit's forest, over the inputs of a :class:`TrainingSet`."""

    input_names: tuple[str, ...]
    bits: list[TrainedBit]
    seed: int | None = None
    degrade_steps: int = 0

    @property
    def epochs(self) -> int:
        return sum(b.epochs for b in self.bits)


def _columns(n_inputs: int, rows: list[int]) -> list[int]:
    """Input j's bit mask over the patterns ``rows`` (pattern p is input row ``rows[p]``)."""
    cols = [0] * n_inputs
    for p, r in enumerate(rows):
        for j in range(n_inputs):
            if (r >> j) & 1:
                cols[j] |= 1 << p
    return cols


def train_tree(
    tree: HeapTree,
    columns: list[int],
    target: int,
    n_patterns: int,
    rng: np.random.Generator,
    max_epochs: int = MAX_EPOCHS,
    cmax: int = 1,
) -> int | None:
    """Adapt ``tree`` in place until it classifies every pattern right.

    ``cmax``: the counters' top (a node's bit is ``counter > cmax / 2``; the
    counters start at the end their bit says).  Returns the epochs used, or
    None if ``max_epochs`` were not enough.

    Written for speed (a sweep trains one arbiter per trial): a child's value
    on pattern p is read as ``mask & (1 << p)`` (zero or not), only nodes are
    made responsible (a leaf never adapts, so it is not visited), and the
    responsible nodes are visited level by level from lists rather than a
    stack.  The order nodes are visited in does not matter: a node's update
    reads only its children's masks, which stay as they were until the
    pattern's updates are done and the changed nodes are refreshed.  Tried
    and measured slower on the paper's task: a whole level at a time as bit
    sets over the level's nodes (the per-pattern pass up to get each level's
    children's values cost more than visiting nodes one by one), and not
    visiting nodes whose two leaves agree on the pattern (the check at every
    push cost what it saved).  ``tests/test_aln_pinned.py`` holds the
    arbiters this trains to those it trained before it was made faster.
    """
    all_ones = (1 << n_patterns) - 1
    masks = tree.masks(columns, all_ones)
    m = tree.n_nodes
    f10, f01 = tree.f10, tree.f01
    c10 = [cmax * x for x in f10]
    c01 = [cmax * x for x in f01]
    up = cmax // 2 + 1  # the lowest counter whose bit is 1 (``c > cmax / 2``); a bit is always its counter's
    for epoch in range(max_epochs + 1):
        if masks[0] == target:
            return epoch
        if epoch == max_epochs:
            return None
        for p in rng.permutation(n_patterns).tolist():
            here = 1 << p
            if not (masks[0] ^ target) & here or not m:
                continue  # right already, or a one-leaf tree (nothing adapts)
            d = target & here
            changed: list[int] = []
            level = [0]
            while level:
                below: list[int] = []
                for i in level:
                    left = 2 * i + 1
                    a, b = masks[left] & here, masks[left + 1] & here
                    if a != b:  # the counter of this pair moves toward d; the bit flips when it crosses the middle
                        counts = c10 if a else c01
                        c = counts[i]
                        if d:
                            if c < cmax:
                                counts[i] = c + 1
                                if c + 1 == up:
                                    (f10 if a else f01)[i] = 1
                                    changed.append(i)
                        elif c:
                            counts[i] = c - 1
                            if c == up:
                                (f10 if a else f01)[i] = 0
                                changed.append(i)
                        if f10[i] == f01[i]:  # AND passes its child that is 0, OR the child that is 1
                            j = left if (a != 0) == f10[i] else left + 1
                            if j < m:
                                below.append(j)
                            continue
                    # equal children, or LEFT/RIGHT: both children are responsible
                    if left + 1 < m:
                        below.extend((left, left + 1))
                    elif left < m:
                        below.append(left)
                level = below
            if changed:
                refresh(masks, f10, f01, reversed(changed))  # children before parents
    return None


def train(
    data: TrainingSet,
    *,
    seed: int,
    leaves: int = 128,
    forest: int = 1,
    max_epochs: int = MAX_EPOCHS,
    cmax: int = 1,
) -> TrainedArbiter:
    """Train one forest per output bit until every training pattern is right.

    Everything random (tree shapes' leaves, initial functions, pattern order
    in every epoch, restarts) comes from ``numpy.random.default_rng(seed)``,
    in a fixed order, so a seed gives one result.
    """
    if leaves < 1:
        raise TrainingError(f"--leaves must be at least 1, got {leaves}")
    if cmax < 1:
        raise TrainingError(f"the counters' top must be at least 1, got {cmax}")
    if forest < 1 or forest % 2 == 0:
        raise TrainingError(f"--forest must be odd (a majority vote needs no ties), got {forest}")
    rng = np.random.default_rng(seed)
    rows = list(data.rows)
    cols = _columns(data.n_inputs, rows)
    bits: list[TrainedBit] = []
    for k, name in enumerate(data.output_names):
        target = data.target_mask(k)
        trees, epochs, restarts = [], 0, 0
        for _ in range(forest):
            for attempt in range(MAX_RESTARTS):
                tree = HeapTree.random(leaves, data.n_inputs, rng)
                used = train_tree(tree, cols, target, len(rows), rng, max_epochs, cmax)
                if used is not None:
                    epochs += used
                    break
                epochs += max_epochs
                restarts += 1
            else:
                raise TrainingError(
                    f"output '{name}': {MAX_RESTARTS} random trees of {leaves} leaves each failed to "
                    f"learn the {len(rows)} training patterns in {max_epochs} epochs "
                    "(try more --leaves, or --cmax 3 to 5)")
            trees.append(tree)
        bits.append(TrainedBit(name, trees, epochs, restarts))
    return TrainedArbiter(data.input_names, bits, seed)


# ------------------------------------------------------------------ quality


def _vote(root_masks: list[int]) -> int:
    """Bitwise majority of an odd number of masks (may set bits past the patterns: mask it)."""
    if len(root_masks) == 1:
        return root_masks[0]
    counts: list[int] = []  # a bit-sliced counter: counts[j] is bit j of each pattern's count
    for m in root_masks:
        carry, j = m, 0
        while carry:
            if j == len(counts):
                counts.append(0)
            counts[j], carry = counts[j] ^ carry, counts[j] & carry
            j += 1
    need = len(root_masks) // 2 + 1
    width = max(len(counts), need.bit_length())
    counts += [0] * (width - len(counts))
    greater, equal = 0, -1  # compare each count with ``need``, most significant bit first
    for j in range(width - 1, -1, -1):
        c = counts[j]
        if (need >> j) & 1:
            equal &= c
        else:
            greater |= equal & c
            equal &= ~c
    return greater | equal


def outputs(arbiter: TrainedArbiter, n_inputs: int, rows: list[int]) -> list[int]:
    """Each output bit's mask over ``rows`` (majority vote of its forest)."""
    cols = _columns(n_inputs, rows)
    all_ones = (1 << len(rows)) - 1
    return [_vote([t.masks(cols, all_ones)[0] for t in bit.trees]) & all_ones for bit in arbiter.bits]


def right_mask(outs: list[int], targets: list[int], all_ones: int) -> int:
    """Patterns whose whole command is right: every bit equals its target."""
    ok = all_ones
    for o, t in zip(outs, targets):
        ok &= ~(o ^ t)
    return ok & all_ones


def bit_quality(arbiter: TrainedArbiter, table: TrainingSet) -> list[int]:
    """Patterns of ``table`` each output bit gets right (one count per bit)."""
    rows = list(table.rows)
    all_ones = (1 << len(rows)) - 1
    outs = outputs(arbiter, table.n_inputs, rows)
    return [bin(~(o ^ table.target_mask(k)) & all_ones).count("1") for k, o in enumerate(outs)]


def quality(arbiter: TrainedArbiter, table: TrainingSet) -> int:
    """Patterns of ``table`` whose whole command (every output bit) is right."""
    rows = list(table.rows)
    all_ones = (1 << len(rows)) - 1
    outs = outputs(arbiter, table.n_inputs, rows)
    return bin(right_mask(outs, [table.target_mask(k) for k in range(len(outs))], all_ones)).count("1")


# ------------------------------------------------------------------ degrading to exactly K


def degrade(arbiter: TrainedArbiter, table: TrainingSet, k: int, rng: np.random.Generator) -> TrainedArbiter:
    """A copy of ``arbiter`` whose whole-command quality on ``table`` is exactly ``k``.

    Moves: flip one node function bit (f10 or f01) or one leaf's complement.
    Candidate moves are tried in an order drawn from ``rng``; the first whose
    quality q' satisfies ``k <= q' < q`` is kept.  If none lowers the quality
    without passing ``k`` (in a forest one tree's change is often outvoted),
    the first move tried that keeps q' >= k is kept (a sideways step) and the
    search goes on.
    """
    rows = list(table.rows)
    n = len(rows)
    all_ones = (1 << n) - 1
    cols = _columns(table.n_inputs, rows)
    targets = [table.target_mask(b) for b in range(len(arbiter.bits))]
    bits = [[t.copy() for t in b.trees] for b in arbiter.bits]
    masks = [[t.masks(cols, all_ones) for t in forest] for forest in bits]
    votes = [_vote([m[0] for m in ms]) & all_ones for ms in masks]

    def q_of(votes_: list[int]) -> int:
        return bin(right_mask(votes_, targets, all_ones)).count("1")

    q = q_of(votes)
    if k > q:
        raise TrainingError(f"quality {k}/{n} is above what training reached ({q}/{n})")
    moves = [
        (b, t, kind, i)
        for b, forest in enumerate(bits)
        for t, tree in enumerate(forest)
        for kind, count in (("f10", tree.n_nodes), ("f01", tree.n_nodes), ("neg", tree.n_leaves))
        for i in range(count)
    ]

    def toggle(b: int, t: int, kind: str, i: int) -> bool:
        """Apply a move (its own inverse); returns whether it changed its tree's root mask."""
        tree, ms = bits[b][t], masks[b][t]
        m = tree.n_nodes
        if kind == "neg":
            tree.leaf_neg[i] ^= 1
            ms[m + i] ^= all_ones
            if not m:
                return True  # a one-leaf tree, whose root is the leaf just flipped
            node = (m + i - 1) // 2
        else:
            getattr(tree, kind)[i] ^= 1
            node = i
        return refresh(ms, tree.f10, tree.f01, (node,))

    def vote(b: int) -> int:
        """Bit b's majority vote over the patterns, from its trees' root masks."""
        return _vote([x[0] for x in masks[b]]) & all_ones

    steps = 0
    budget = 50 * len(moves)
    while q != k:
        if steps > budget:
            raise TrainingError(f"could not reach quality {k}/{n} (stuck at {q}/{n} after {steps} moves)")
        fallback = None
        for idx in rng.permutation(len(moves)).tolist():
            b, t, kind, i = moves[idx]
            if toggle(b, t, kind, i):
                trial = votes[:b] + [vote(b)] + votes[b + 1:]
                q2 = q_of(trial)
            else:  # most moves are hidden below a node that ignores them: votes and quality as they were
                trial, q2 = votes, q
            if k <= q2 < q:
                votes, q = trial, q2
                break
            if fallback is None and q2 >= k:  # a sideways move (a forest's vote often hides one)
                fallback = idx
            toggle(b, t, kind, i)
        else:
            if fallback is None:
                raise TrainingError(f"could not reach quality {k}/{n}: no single change keeps it at {k} or more")
            b, t, kind, i = moves[fallback]
            toggle(b, t, kind, i)
            votes[b] = vote(b)
            q = q_of(votes)
        steps += 1
    out = TrainedArbiter(
        arbiter.input_names,
        [TrainedBit(old.name, forest, old.epochs, old.restarts) for old, forest in zip(arbiter.bits, bits)],
        arbiter.seed,
        steps,
    )
    return out


def train_to_quality(
    data: TrainingSet,
    table: TrainingSet,
    k: int | None,
    *,
    seed: int,
    leaves: int = 128,
    forest: int = 1,
    cmax: int = 1,
) -> TrainedArbiter:
    """Train on ``data``, then degrade to exactly ``k`` right patterns of ``table`` (None: as trained).

    The one procedure behind ``train-aln --quality K`` and a sweep's
    ``aln_quality`` axis, so a sweep trial's arbiter is the file ``train-aln``
    writes for the same seed and quality.  Lower qualities are made by
    degrading the trained arbiter (an early stop can jump past K), with a
    generator seeded ``[seed, k]``.  Raises :class:`TrainingError` when
    training got fewer than ``k`` patterns right (training on a subset of
    the table, e.g. the patterns seen in runs).
    """
    arbiter = train(data, seed=seed, leaves=leaves, forest=forest, cmax=cmax)
    if k is None:
        return arbiter
    reached = quality(arbiter, table)
    n = len(table.rows)
    if k > reached:
        raise TrainingError(
            f"quality {k} cannot be reached: training on the {len(data.rows)} patterns given got "
            f"{reached}/{n} right, and lower qualities are made by degrading a trained arbiter")
    if k < reached:
        arbiter = degrade(arbiter, table, k, np.random.default_rng([seed, k]))
    return arbiter
