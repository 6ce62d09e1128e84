"""The scalar sensors of many small worlds at once: every robot of every arena a lane of one numpy pass.

Why: a batch of independent trials (``logicbots.world.batch``) must give
each trial the readings it gets alone, bit for bit, and alone a world below
:data:`~logicbots.world.scalar.SCALAR_BELOW` robots senses with the plain
float kernel of :mod:`logicbots.world.scalar`.  That kernel costs several
microseconds of interpreter per robot; here the same readings for hundreds
of arenas come from a couple of hundred numpy calls in all, so the cost per
robot falls to a fraction of it.  A numpy call on a few hundred elements
costs about what its overhead does, so sensors of one kind are computed
together, as the rows of 2-D arrays (their constants as columns), not one
after another: the call count stays the same whatever the number of
sensors, cones or edge rays.

Bit for bit, by construction: every reading goes through the float operations
the kernel's plain loop performs, in its order — the same products, sums,
quotients and comparisons, elementwise (IEEE arithmetic gives each element
the bits a Python float would get; stacking sensors as rows changes which
elements share a call, not what is computed for each).  What numpy's
whole-array functions might do differently is not used: cosines, sines and
``hypot`` are Python's own (``map(math.cos, ...)``; numpy's ``hypot``
differs from ``math.hypot`` in the last bit about once in 160 calls here,
and its trigonometry may use vendor SIMD code on other processors), minima
are exact whatever the order (and where the kernel keeps the first of equal
values, ``argmin``'s first minimum does), and the one sum (acoustic loudness)
is taken with ``np.add.at``, which adds in index order, the kernel's order.
The kernel's early-outs are kept as masks where they gate a value, so a
skipped branch is skipped here too.  What is computed once and reused gives
the same float every time it is read: a pair's squared distance from either
end, and a robot's cosines while its heading keeps its bits from one pass to
the next (most robots of a batch drive straight or stand).  The tests hold
this module against ``sense_scalar`` with ``array_equal``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import chain
from typing import NamedTuple, Sequence

import numpy as np

from .constants import RADIUS
from .scalar import BOUND_SLACK, _Digest, _digest
from .sensing import Ambient, GroundTruth, Plan

INF = math.inf


def _map(fn, a: np.ndarray) -> np.ndarray:
    """``fn`` (a ``math`` function) of every element, in Python floats: the scalar kernel's bits."""
    return np.fromiter(map(fn, a.ravel().tolist()), dtype=np.float64, count=a.size).reshape(a.shape)


def _map2(fn, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``fn`` (``math.hypot``) of every pair of elements, in Python floats."""
    return np.fromiter(map(fn, a.tolist(), b.tolist()), dtype=np.float64, count=len(a))


def _prox(t: np.ndarray, rng) -> np.ndarray:
    """The kernel's ``1 - gap/range`` (gap = t - radius, clamped at 0; 0 beyond range)."""
    gap = t - 0.5
    gap = np.where(gap < 0.0, 0.0, gap)
    return np.where(gap <= rng, 1.0 - gap / rng, 0.0)


def _col(values) -> np.ndarray:
    """Per-sensor constants as a column, to broadcast against (sensors, robots) arrays."""
    return np.array(list(values), dtype=np.float64).reshape(-1, 1)


class _Stack:
    """A digest's per-sensor constants as index arrays and columns: each sensor kind one 2-D pass.

    Made once per plan (cached with the digest, :func:`_stack`).
    """

    def __init__(self, d: _Digest) -> None:
        self.digest = d
        self.offsets = _col(d.offsets)
        rs = d.robot_sensors  # (row, axis, lim2, acoustic?, cos half, sin half, range)
        self.r_axis = np.array([s[1] for s in rs], dtype=np.int64)
        self.r_ch, self.r_sh = _col(s[4] for s in rs), _col(s[5] for s in rs)
        self.r_narrow = [(i, s[2]) for i, s in enumerate(rs) if s[2] != d.reach2]  # reach below the widest
        ws = d.wall_sensors  # (row, axis, lim, range, cos half, cos edge, sin half)
        self.w_rows = [s[0] for s in ws]
        self.w_axis = np.array([s[1] for s in ws], dtype=np.int64)
        self.w_lim, self.w_rng, self.w_ch, self.w_ce, self.w_sh = (_col(s[i] for s in ws) for i in range(2, 7))
        bc = d.box_cones  # (axis, reach, obstacle only?, cos half, cos edge, sin half, rows, obstacle rows)
        self.b_axis = np.array([c[0] for c in bc], dtype=np.int64)
        self.b_reach, self.b_ch, self.b_ce, self.b_sh = (_col(c[i] for c in bc) for i in (1, 3, 4, 5))
        self.b_any_edge = any(c[4] > 0.0 for c in bc)
        self.b_no_edge = np.array([[not c[4] > 0.0] for c in bc], dtype=bool).reshape(-1, 1)
        self.b_light = [q for q, c in enumerate(bc) if not c[2]]
        # Every light row of a light cone: (light cone, row, range), light cones in b_light order.
        self.lr = [(i, r, rng) for i, q in enumerate(self.b_light) for r, rng, obst in bc[q][6] if not obst]
        self.lr_cone = np.array([i for i, _, _ in self.lr], dtype=np.int64).reshape(-1, 1)
        self.lr_row = np.array([r for _, r, _ in self.lr], dtype=np.int64)
        self.lr_rng = np.array([rng for _, _, rng in self.lr], dtype=np.float64)
        self.lr_at = {r: n for n, (_, r, _) in enumerate(self.lr)}
        self.b_t_rows = sorted({r for c in bc for r in c[7]})  # obstacle rows: read and lowered by the box
        self.l_axis = np.array([u for u, _ in d.light_groups], dtype=np.int64)


_STACKS: dict[int, _Stack] = {}


def _stack(d: _Digest) -> _Stack:
    """The digest's :class:`_Stack`, cached by identity (as digests are)."""
    hit = _STACKS.get(id(d))
    if hit is None or hit.digest is not d:
        if len(_STACKS) >= 64:
            _STACKS.clear()
        hit = _STACKS[id(d)] = _Stack(d)
    return hit


class LaneState(NamedTuple):
    """What moves each tick in a layout's arenas: every robot in lane order (arena after arena), every box.

    :meth:`Lanes.gather` reads it from the arenas' ground truths; a batch world
    that already holds every arena's state in one array can hand its own over
    to :meth:`Lanes.sense_state` (one gather instead of one per arena and field).
    A field the plan does not read may be None (``velocities``: motion rows and
    back switches; ``command``: back switches; ``contacts``: switches).
    """

    positions: np.ndarray  # (robots, 2)
    headings: np.ndarray  # (robots,)
    box_position: np.ndarray  # (arenas, 2)
    box_angle: np.ndarray  # (arenas,)
    velocities: np.ndarray | None  # (robots, 2)
    command: np.ndarray | None  # (robots,)
    contacts: tuple[np.ndarray, np.ndarray, np.ndarray] | None  # (robot in lane order, nx, ny), any order


_PAIRS: dict[tuple[int, bytes], tuple] = {}


def _arena_pair_layout(n: int, idx: np.ndarray) -> tuple:
    """One arena's pairs in its own numbering, for ``n`` robots of which ``idx`` are asked (cached: a
    batch has a few arena sizes and asks every robot).

    ``(q, j, i, u, fwd, back, und)``: each directed pair's query and other robot (each query's
    others in index order: the kernel's ``points[:i] + points[i + 1:]``); the unordered pairs
    ``i < u`` with one end asked at least (a pair's squared distance is the same float from
    either end, so it is computed once) with their two directed pairs (-1 where that end is not
    asked); and each directed pair's unordered one.
    """
    key = (n, idx.tobytes())
    hit = _PAIRS.get(key)
    if hit is None:
        m = len(idx)
        j = np.tile(np.arange(n, dtype=np.int64), m)
        q = np.repeat(np.arange(m, dtype=np.int64), n)
        keep = j != np.repeat(idx, n)
        q, j = q[keep], j[keep]
        i_of = idx[q]
        directed = np.full((n, n), -1, dtype=np.int64)
        directed[i_of, j] = np.arange(len(q))
        iu, ju = np.triu_indices(n, 1)
        fwd, back = directed[iu, ju], directed[ju, iu]
        asked = (fwd >= 0) | (back >= 0)
        iu, ju = iu[asked], ju[asked]
        undirected = np.full((n, n), -1, dtype=np.int64)
        undirected[iu, ju] = undirected[ju, iu] = np.arange(len(iu))
        if len(_PAIRS) >= 256:
            _PAIRS.clear()
        hit = _PAIRS[key] = (q, j, iu, ju, fwd[asked], back[asked], undirected[i_of, j])
    return hit


@dataclass(frozen=True)
class Arena:
    """One world's part of a lane pass: what it senses and which of its robots ask."""

    truth: GroundTruth
    ambient: Ambient
    idx: np.ndarray  # the world's robot indices queried


class Lanes:
    """A batch's fixed layout: which arena each query and robot is, every in-arena pair, each arena's constants.

    Made once per batch composition (the batch world remakes it when an arena
    leaves); :meth:`sense` then takes only what moves each tick.  ``arenas``
    give each world's robot count, queried robots and constants (their
    ``truth``'s arena size, box size and lamp, dt, and the ambient field).
    """

    def __init__(self, arenas: Sequence[Arena]) -> None:
        self.n = len(arenas)
        sizes = [len(a.truth.positions) for a in arenas]
        self.base = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        qa, qg, pq, pj, ui, uj, ua, ub, pu = [], [], [], [], [], [], [], [], []
        q0 = p0 = u0 = 0
        for k, a in enumerate(arenas):
            n, idx = sizes[k], np.asarray(a.idx, dtype=np.int64)
            m = len(idx)
            b = self.base[k]
            qa.append(np.full(m, k, dtype=np.int64))
            qg.append(idx + b)
            if n > 1 and m:
                l_q, l_j, l_i, l_u, l_fwd, l_back, l_und = _arena_pair_layout(n, idx)
                pq.append(l_q + q0)
                pj.append(l_j + b)
                ui.append(l_i + b)
                uj.append(l_u + b)
                ua.append(np.where(l_fwd >= 0, l_fwd + p0, -1))
                ub.append(np.where(l_back >= 0, l_back + p0, -1))
                pu.append(l_und + u0)
                p0 += len(l_q)
                u0 += len(l_i)
            q0 += m
        empty = np.zeros(0, dtype=np.int64)
        self.q_arena = qa = np.concatenate(qa) if qa else empty
        self.q_robot = np.concatenate(qg) if qg else empty
        self.pair_q = np.concatenate(pq) if pq else empty
        self.pair_j = np.concatenate(pj) if pj else empty
        # Unordered pairs (robots i < j) with their two directed pairs (-1 where that end is not asked),
        # and each directed pair's unordered one.
        self.und_i = np.concatenate(ui) if ui else empty
        self.und_j = np.concatenate(uj) if uj else empty
        self.und_fwd = np.concatenate(ua) if ua else empty
        self.und_back = np.concatenate(ub) if ub else empty
        self.pair_und = np.concatenate(pu) if pu else empty
        # Query q's pairs are pair_q's run pair_start[q]:pair_start[q + 1] (pair_q ascends).
        self.pair_start = np.searchsorted(self.pair_q, np.arange(len(self.q_robot) + 1)).astype(np.int64)
        self.q_base = np.concatenate([[0], np.cumsum([len(a.idx) for a in arenas])]).astype(np.int64)
        self.where = np.full(int(self.base[-1]), -1, dtype=np.int64)  # global robot -> query, -1 if not asked
        self.where[self.q_robot] = np.arange(len(self.q_robot))

        def per(fn) -> np.ndarray:
            return np.array([fn(a) for a in arenas], dtype=np.float64)

        truths = [a.truth for a in arenas]
        self.size = per(lambda a: a.truth.arena_size)[qa]
        self.dt = per(lambda a: a.truth.dt)[qa]
        self.box_light = per(lambda a: a.truth.box_light)[qa]
        box_size = per(lambda a: a.truth.box_size)
        half = box_size / 2
        bound = np.array([hb * math.sqrt(2.0) * (1.0 + BOUND_SLACK) + BOUND_SLACK for hb in half.tolist()])
        slack = np.array([BOUND_SLACK * (1.0 + t.arena_size) for t in truths])
        # Per query: half the box side, the box's bounding circle and its square, the distance slack.
        self.box_consts = np.array([half, bound, bound * bound, slack]).reshape(4, -1)[:, qa]
        self.box_size = box_size  # per arena: the box reach depends on the plan
        lattices = [a.ambient.lattice for a in arenas]
        self.lattice = np.concatenate([lat.reshape(-1) for lat in lattices]) if lattices else np.zeros(0)
        self.lat_base = np.concatenate([[0], np.cumsum([lat.size for lat in lattices])[:-1]]).astype(np.int64)[qa]
        self.lat_cols = np.array([lat.shape[1] for lat in lattices], dtype=np.int64)[qa]
        self.lat_top = np.array([lat.shape[0] - 1.000001 for lat in lattices])[qa]
        self.spacing = per(lambda a: a.ambient.spacing)[qa]
        self.level = per(lambda a: a.ambient.level)[qa]
        self.variation = per(lambda a: a.ambient.variation)[qa]
        self._far2: dict[float, np.ndarray] = {}
        self._axes: dict[int, tuple] = {}  # per plan: last tick's headings (bits) and their axes

    def axes(self, st: "_Stack", h: np.ndarray, forward: bool) -> tuple[np.ndarray, np.ndarray]:
        """Every query's ``cos(h + off)``, ``sin(h + off)`` per distinct offset, one row each; then cos(h) itself
        (not h + 0.0: at h = -0.0 their sines differ) when ``forward`` speed is read.

        Python's cos and sin, taken only for the robots whose heading changed (by its bits) since the
        last tick: most robots of a batch are driving straight or stopped, and the same float gives
        the same cosine.
        """
        bits = h.view(np.int64)
        hit = self._axes.get(id(st))
        if hit is None or hit[0] is not st or hit[1] != forward:
            ask = np.arange(len(h))
            ax = np.empty((len(st.offsets) + forward, len(h)))
            ay = np.empty_like(ax)
        else:
            ask = np.flatnonzero(bits != hit[2])
            ax, ay = hit[3].copy(), hit[4].copy()
        if len(ask):
            m = len(st.offsets)
            turned = np.empty((m + forward, len(ask)))
            turned[:m] = h[ask] + st.offsets
            if forward:
                turned[m] = h[ask]
            angles = turned.ravel().tolist()
            ax[:, ask] = np.fromiter(map(math.cos, angles), np.float64, len(angles)).reshape(turned.shape)
            ay[:, ask] = np.fromiter(map(math.sin, angles), np.float64, len(angles)).reshape(turned.shape)
        self._axes[id(st)] = (st, forward, bits, ax, ay)
        return ax, ay

    def box_far2(self, box_range: float) -> np.ndarray:
        """Per query, the squared distance from the box centre within which a box sensor of that reach can see it."""
        hit = self._far2.get(box_range)
        if hit is None:
            far = np.array([bs * math.sqrt(0.5) + box_range + RADIUS for bs in self.box_size.tolist()])
            hit = self._far2[box_range] = (far * far)[self.q_arena]
        return hit

    def gather(self, plan: Plan, truths: Sequence[GroundTruth]) -> LaneState:
        """The arenas' moving state from their ground truths (one per arena, in layout order), as ``plan`` reads it."""
        d = _digest(plan)
        back = any(b for _, _, b, _, _ in d.switches)
        contacts = None
        if d.switches:
            rows = [tr.contacts.rows for tr in truths]  # a small world's contacts are Python rows already
            counts = [len(r) for r in rows]
            n_c = sum(counts)
            flat = np.fromiter(chain.from_iterable(chain.from_iterable(rows)), dtype=np.float64, count=3 * n_c)
            flat = flat.reshape(n_c, 3)  # (robot, nx, ny): a robot number is exact as a float
            contacts = (flat[:, 0].astype(np.int64) + np.repeat(self.base[:-1], counts), flat[:, 1], flat[:, 2])
        return LaneState(
            positions=np.concatenate([tr.positions for tr in truths]),
            headings=np.concatenate([tr.headings for tr in truths]),
            box_position=np.concatenate([tr.box_position for tr in truths]).reshape(-1, 2),
            box_angle=np.array([tr.box_angle for tr in truths]),
            velocities=np.concatenate([tr.velocities for tr in truths]) if d.needs_forward else None,
            command=np.concatenate([tr.command for tr in truths]) if back else None,
            contacts=contacts,
        )

    def sense_state(self, plan: Plan, state: LaneState) -> np.ndarray:
        """Readings ``(len(specs), all queries)``, arena after arena (columns ``q_base[k]:q_base[k + 1]``)."""
        n_s = len(plan.specs)
        if len(self.q_robot) == 0 or n_s == 0:
            return np.zeros((n_s, len(self.q_robot)))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return _sense(plan, self, state)

    def sense_all(self, plan: Plan, truths: Sequence[GroundTruth]) -> np.ndarray:
        """Readings ``(len(specs), all queries)`` from the arenas' ground truths (:meth:`gather`, :meth:`sense_state`)."""
        if len(self.q_robot) == 0 or len(plan.specs) == 0:
            return np.zeros((len(plan.specs), len(self.q_robot)))
        return self.sense_state(plan, self.gather(plan, truths))

    def sense(self, plan: Plan, truths: Sequence[GroundTruth]) -> list[np.ndarray]:
        """Readings per arena, ``(len(specs), len(idx))``: each ``sense_scalar`` of that arena alone, bit for bit."""
        out = self.sense_all(plan, truths)
        return [out[:, self.q_base[k]:self.q_base[k + 1]] for k in range(self.n)]


def sense_lanes(plan: Plan, arenas: Sequence[Arena]) -> list[np.ndarray]:
    """Readings ``(len(specs), len(arena.idx))`` per arena, each equal bit for bit to ``sense_scalar`` on that arena alone."""
    return Lanes(arenas).sense(plan, [a.truth for a in arenas])


def _sense(plan: Plan, lay: Lanes, state: LaneState) -> np.ndarray:
    d = _digest(plan)
    st = _stack(d)
    n_q = len(lay.q_robot)
    qg = lay.q_robot
    pos = state.positions
    xs, ys = pos[:, 0].copy(), pos[:, 1].copy()
    hs = state.headings
    px, py, h = xs[qg], ys[qg], hs[qg]
    vals = np.zeros((d.n_s, n_q))
    # Axes: the kernel's ``cos(h + off)`` per distinct offset, one row each; then cos(h) itself
    # (not h + 0.0: at h = -0.0 their sines differ) when the forward speed is read.
    m = len(d.offsets)
    ax, ay = lay.axes(st, h, d.needs_forward)
    t = {k: np.full(n_q, INF) for k in sorted({k for k, _ in d.nearest} | {k for k, *_ in d.wall_sensors})}
    d2u = None  # every unordered pair's squared distance, if robot sensors or shading need it
    if len(lay.und_i) and (d.robot_sensors or st.lr):
        dx = xs[lay.und_j] - xs[lay.und_i]
        dy = ys[lay.und_j] - ys[lay.und_i]
        d2u = dx * dx + dy * dy
    if d.robot_sensors and d2u is not None:
        _robots(d, st, lay, xs, ys, px, py, ax, ay, d2u, t, vals)
    if d.wall_sensors:
        _walls(d, st, lay, px, py, ax, ay, t)
    light = _box(d, st, lay, state, px, py, ax, ay, t) if d.box_cones else None
    for k, rng_k in d.nearest:
        vals[k] = _prox(t[k], rng_k)
    if d.light_groups:
        _ambient(d, st, lay, px, py, ax, ay, vals)
    if light is not None:
        _shade(st, lay, xs, ys, px, py, light, d2u, vals)
    forward = None
    if d.needs_forward:
        vel = state.velocities
        forward = (vel[qg, 0] * ax[m] + vel[qg, 1] * ay[m]) * lay.dt
        for k in d.motion_rows:
            vals[k] = forward
    if d.switches:
        _switches(d, lay, state, h, forward, vals)
    return vals


def _robots(d, st: _Stack, lay: Lanes, xs, ys, px, py, ax, ay, d2u, t, vals) -> None:
    """Robots seen by robot-seeing sensors: every in-arena pair within the widest reach, sensors as rows.

    ``d2u``: each unordered pair's squared distance (the same float from either end: ``-a * -a``
    is ``a * a``); the directed pairs within reach are taken from it, in pair order.
    """
    near = np.flatnonzero(~(d2u > d.reach2))
    keep = np.concatenate([lay.und_fwd[near], lay.und_back[near]])
    keep = np.sort(keep[keep >= 0])
    if not len(keep):
        return
    pq, pj = lay.pair_q[keep], lay.pair_j[keep]
    dx = xs[pj] - px[pq]
    dy = ys[pj] - py[pq]
    d2 = d2u[lay.pair_und[keep]]
    dist = _map2(math.hypot, dx, dy)
    a_x, a_y = ax[st.r_axis][:, pq], ay[st.r_axis][:, pq]
    c_h, s_h = st.r_ch, st.r_sh
    along = dx * a_x + dy * a_y
    across = np.abs(dx * a_y - dy * a_x)
    cos_b = along * c_h + across * s_h
    sin_b = across * c_h - along * s_h
    rest = 0.25 - sin_b * sin_b
    cut = np.where((cos_b > 0) & (sin_b <= 0.5), cos_b - np.sqrt(np.where(rest > 0.0, rest, 0.0)), INF)
    tk = np.where(along >= dist * c_h, dist - 0.5, cut)
    for i, lim2 in st.r_narrow:  # a pair beyond a shorter sensor's reach is unseen by it (INF changes nothing)
        tk[i] = np.where(d2 > lim2, INF, tk[i])
    # Each robot's pairs are one run of pq (pair order): its nearest per sensor is the run's minimum
    # (exact whatever the order; no tk is -0.0, so no zero's sign to choose).
    first = np.flatnonzero(np.concatenate(([True], pq[1:] != pq[:-1])))
    nearest = owner = None
    for i, (k, _, _, loud, _, _, rng_k) in enumerate(d.robot_sensors):
        if loud:
            seen = tk[i] != INF
            np.add.at(vals[k], pq[seen], _prox(tk[i][seen], rng_k))  # in pair order: the kernel's sum
        else:
            if nearest is None:
                nearest, owner = np.minimum.reduceat(tk, first, axis=1), pq[first]
            t[k][owner] = np.minimum(t[k][owner], nearest[i])


def _walls(d, st: _Stack, lay: Lanes, px, py, ax, ay, t) -> None:
    """Wall faces seen by obstacle sensors, on the robots near a wall only: sensors, faces and rays as one pass.

    The kernel lowers ``best`` face by face (the face itself, then its two edge rays) with
    ``if value < best``: the result is the first of the values (its start value, then the
    candidates in that order) that equals their minimum — ``argmin``'s, once a candidate the
    kernel would not take (no hit, or NaN, which fails ``<``) reads INF.  Its face test
    ``nx * x + ny * y`` with (nx, ny) one of (±1, 0), (0, ±1) is ``±x`` or ``±y`` plus a zero,
    the same value up to the sign of a zero, which neither ``>= c_h`` nor ``> 1e-12`` can tell;
    so is its ``c`` for the edge directions, and ``dw / c`` is only used where ``c > 1e-12``.
    So the signs are applied directly.
    """
    size = lay.size
    far_x, far_y = size - px, size - py
    edge = np.where(px < far_x, px, far_x)
    edge = np.where(py < edge, py, edge)
    edge = np.where(far_y < edge, far_y, edge)
    near = np.flatnonzero(edge <= d.wall_reach)
    if not len(near):
        return
    x, y = ax[st.w_axis][:, near], ay[st.w_axis][:, near]  # (sensors, robots)
    n_w, m = x.shape
    gate = ~(edge[near] - 0.5 > st.w_rng)
    xc, ys_, yc, xs_ = x * st.w_ce, y * st.w_sh, y * st.w_ce, x * st.w_sh
    xy = np.empty((3, 2, n_w, m))  # the axis, then the two edge rays: (x, y) each
    xy[0, 0], xy[0, 1] = x, y
    np.add(xc, ys_, out=xy[1, 0])
    np.subtract(yc, xs_, out=xy[1, 1])
    np.subtract(xc, ys_, out=xy[2, 0])
    np.add(yc, xs_, out=xy[2, 1])
    c = xy[:, _FACE_AXIS] * _FACE_SIGN  # each face's facing term, then its two rays' c: (3, faces, sensors, robots)
    dw = np.empty((4, 1, m))  # the four faces' distances: (faces, 1, robots)
    dw[0, 0], dw[1, 0], dw[2, 0], dw[3, 0] = px[near], far_x[near], py[near], far_y[near]
    face = gate & ~(dw > st.w_lim)  # (faces, sensors, robots)
    values = np.empty((13, n_w, m))  # the start value, then (face, what) in the kernel's order: the face, its rays
    for i, k in enumerate(st.w_rows):
        values[0, i] = t[k][near]
    cand = values[1:].reshape(4, 3, n_w, m)
    cand[:, 0] = np.where(face & (c[0] >= st.w_ch) & (dw < INF), dw, INF)
    q = dw / c[1:]
    cand[:, 1:] = np.where(face & (c[1:] > 1e-12) & (q < INF), q, INF).transpose(1, 0, 2, 3)
    flat = values.reshape(13, -1)
    best = flat[np.argmin(flat, axis=0), np.arange(flat.shape[1])].reshape(n_w, m)
    for i, k in enumerate(st.w_rows):
        t[k][near] = best[i]


#: Each wall face's sign on its axis (x, x, y, y): the kernel's normals (-1, 0), (1, 0), (0, -1), (0, 1).
_FACE_SIGN = np.array([-1.0, 1.0, -1.0, 1.0]).reshape(4, 1, 1)
_FACE_AXIS = np.array([0, 0, 1, 1])


def _box(d, st: _Stack, lay: Lanes, state: LaneState, px_all, py_all, ax_all, ay_all, t_all):
    """The box cones, cones as rows: obstacle rows' nearest distances lowered; for light cones, what ``_shade`` needs.

    Only the robots within reach of their box (the kernel's ``dc2 <= box_far2``) are computed, on
    compressed arrays.  Returns ``(sub, seen, tb, qx, qy)``: the robots computed, whether each light
    row (``_Stack.lr``) sees the box, and each light cone's box distance and hit point, on ``sub``.
    """
    qa_all = lay.q_arena
    centre = state.box_position
    dcx = px_all - centre[qa_all, 0]
    dcy = py_all - centre[qa_all, 1]
    dc2 = dcx * dcx + dcy * dcy
    sub = np.flatnonzero(dc2 <= lay.box_far2(d.box_range))
    if not len(sub):
        return None
    angle = state.box_angle.tolist()
    qa = qa_all[sub]
    ns = len(sub)
    # What the edge rays read of each robot, as rows of one array (one gather for the rays):
    # wx, wy, inside, ca, sa, nox, pox, noy, poy, px, py.
    rows = np.empty((11, ns))
    wx, wy, inside, ca, sa, nox, pox, noy, poy, px, py = rows
    np.take(px_all, sub, out=px)
    np.take(py_all, sub, out=py)
    dcx, dcy, dc2 = dcx[sub], dcy[sub], dc2[sub]
    x, y = ax_all[:, sub][st.b_axis], ay_all[:, sub][st.b_axis]
    t = {r: t_all[r][sub] for r in st.b_t_rows}
    np.take(np.fromiter(map(math.cos, angle), np.float64, len(angle)), qa, out=ca)
    np.take(np.fromiter(map(math.sin, angle), np.float64, len(angle)), qa, out=sa)
    half_box, bound, bound2, slack = lay.box_consts[:, sub]
    ox = ca * dcx + sa * dcy
    oy = ca * dcy - sa * dcx
    minus_half = -half_box
    cx = np.where(ox < minus_half, minus_half, np.where(ox > half_box, half_box, ox))
    cy = np.where(oy < minus_half, minus_half, np.where(oy > half_box, half_box, oy))
    vx = cx - ox
    vy = cy - oy
    dist = _map2(math.hypot, vx, vy)
    np.subtract(ca * vx, sa * vy, out=wx)
    np.add(sa * vx, ca * vy, out=wy)
    np.multiply(-BOUND_SLACK, 1.0 + dist, out=inside)
    np.subtract(minus_half, ox, out=nox)
    np.subtract(half_box, ox, out=pox)
    np.subtract(minus_half, oy, out=noy)
    np.subtract(half_box, oy, out=poy)
    gap = dist - 0.5
    gate = ~(gap > st.b_reach)
    tb = np.full(gate.shape, INF)
    within = dist - slack
    for q, (_, _, obstacle_only, _, _, _, cone_rows, obstacles) in enumerate(d.box_cones):
        if obstacle_only:
            nearer = t[obstacles[0]] > within
            for r in obstacles[1:]:
                nearer |= t[r] > within
            gate[q] &= nearer
            if len(cone_rows) == 1:
                tb[q] = t[cone_rows[0][0]]  # a single row starts at its reading: a ray must beat it
    direct = gate & ((dist == 0) | (wx * x + wy * y >= dist * st.b_ch))
    rays = gate & ~direct
    if st.b_any_edge:
        along = -(dcx * x + dcy * y)
        across = np.abs(dcy * x - dcx * y)
        misses = (along * st.b_ce + across * st.b_sh < 0.0) | (across * st.b_ce - along * st.b_sh > bound)
        rays &= ~(dc2 > bound2) | ~misses | st.b_no_edge
    tb = np.where(direct, dist, tb)
    n_c = len(d.box_cones)
    qx = np.repeat((px + wx)[None], n_c, axis=0)
    qy = np.repeat((py + wy)[None], n_c, axis=0)
    ci, si = np.nonzero(rays)  # the edge rays, on the (cone, robot)s that need them only
    if len(ci):
        tb[ci, si], qx[ci, si], qy[ci, si] = _edge_rays(
            x[ci, si], y[ci, si], st.b_ce[ci, 0], st.b_sh[ci, 0], tb[ci, si], rows[:, si])
    branch = direct | rays
    seen = np.zeros((len(st.lr), len(sub)), dtype=bool)
    for q, (_, reach_k, obstacle_only, _, _, _, rows, _) in enumerate(d.box_cones):
        for r, rng_r, is_obstacle in rows:
            g = branch[q] if not rng_r < reach_k else branch[q] & ~(gap > rng_r)
            if is_obstacle:
                t[r] = np.where(g & (tb[q] < t[r]), tb[q], t[r])
            else:
                seen[st.lr_at[r]] = g & (tb[q] - 0.5 <= rng_r)
    for r, values in t.items():
        t_all[r][sub] = values
    cones = st.b_light
    return sub, seen, tb[cones], qx[cones], qy[cones]


def _edge_rays(x, y, c_e, s_h, tb, rows):
    """The kernel's two edge rays of a box cone (axis ``(x, y)``) against the box: ``tb`` lowered, hit point moved.

    ``rows``: ``_box``'s per-robot rows (wx, wy, inside, ca, sa, nox, pox, noy, poy, px, py).
    The kernel tests a ray only if it faces the box's nearest point (its ``inside`` test), which
    is one of the two but for a few robots: the first facing ray is tested for all at once,
    then the second for the robots where both face, after the first (the kernel's order).
    The hit point starts at the nearest point, ``(px + wx, py + wy)``, as in ``_box``.  A robot is
    inside the x slab, ``-half <= ox <= half``, exactly when ``nox <= 0 <= pox`` (a difference
    of floats has the sign of the exact difference, and is zero only when they are equal).
    """
    wx, wy, inside, ca, sa, nox, pox, noy, poy, px, py = rows
    in_x = (nox <= 0.0) & (pox >= 0.0)
    in_y = (noy <= 0.0) & (poy >= 0.0)
    qx = px + wx
    qy = py + wy
    xc, ys_, yc, xs_ = x * c_e, y * s_h, y * c_e, x * s_h
    ex0, ey0 = xc + ys_, yc - xs_
    ex1, ey1 = xc - ys_, yc + xs_
    face0 = wx * ey0 - wy * ex0 >= inside
    face1 = wy * ex1 - wx * ey1 >= inside
    ex, ey = np.where(face0, ex0, ex1), np.where(face0, ey0, ey1)
    lo, te, hits = _slab(ex, ey, ca, sa, nox, pox, noy, poy, in_x, in_y)
    lower = (face0 | face1) & hits & ~(lo >= tb) & (te < tb)
    tb = np.where(lower, te, tb)
    qx = np.where(lower, px + te * ex, qx)
    qy = np.where(lower, py + te * ey, qy)
    both = np.flatnonzero(face0 & face1)
    if len(both):
        b = both
        lo, te, hits = _slab(ex1[b], ey1[b], ca[b], sa[b], nox[b], pox[b], noy[b], poy[b], in_x[b], in_y[b])
        lower = hits & ~(lo >= tb[b]) & (te < tb[b])
        tb[b] = np.where(lower, te, tb[b])
        qx[b] = np.where(lower, px[b] + te * ex1[b], qx[b])
        qy[b] = np.where(lower, py[b] + te * ey1[b], qy[b])
    return tb, qx, qy


def _slab(ex, ey, ca, sa, nox, pox, noy, poy, in_x, in_y):
    """The kernel's slab test of the ray ``(ex, ey)`` (world frame) on the box: its entry ``lo`` on
    the x slab, the hit distance ``te`` and whether it hits at all (before the ``tb`` tests).

    As the kernel: a ray parallel to a slab hits it everywhere (``-INF, INF``) from inside and
    nowhere from outside (there the kernel's INF sentinels fail its tests: here a mask).
    """
    lo, hi, zero = _slab_axis(nox, pox, ca * ex + sa * ey)
    lo2, hi2, zero_y = _slab_axis(noy, poy, ca * ey - sa * ex)
    near_t = np.where(lo > lo2, lo, lo2)
    far_t = np.where(hi < hi2, hi, hi2)
    te = np.where(near_t > 0.0, near_t, 0.0)
    hits = ~(zero & ~in_x) & ~(zero_y & ~in_y) & ~(hi < 0.0) & (near_t <= far_t) & (far_t >= 0)
    return lo, te, hits


def _slab_axis(near, far, ru):
    """One slab of :func:`_slab`: entry and exit along the ray's component ``ru``, and where it is parallel."""
    a, b = near / ru, far / ru
    pos, zero = ru > 0.0, ru == 0.0
    lo = np.where(pos, a, b)
    hi = np.where(pos, b, a)
    np.copyto(lo, -INF, where=zero)
    np.copyto(hi, INF, where=zero)
    return lo, hi, zero


def _ambient(d, st: _Stack, lay: Lanes, px, py, ax, ay, vals) -> None:
    """Light rows' ambient sample: the kernel's bilinear lattice read, in each arena's own field, axes as rows."""
    lattice, base, cols, top = lay.lattice, lay.lat_base, lay.lat_cols, lay.lat_top
    spacing, level, variation = lay.spacing, lay.level, lay.variation
    flat = variation == 0
    gx = (px + 0.5 * ax[st.l_axis]) / spacing
    gy = (py + 0.5 * ay[st.l_axis]) / spacing
    gx = np.where(gx < 0.0, 0.0, np.where(gx > top, top, gx))
    gy = np.where(gy < 0.0, 0.0, np.where(gy > top, top, gy))
    ix, iy = gx.astype(np.int64), gy.astype(np.int64)
    fx = gx - ix
    fy = gy - iy
    fx0 = 1 - fx
    k = base + ix * cols + iy
    low = lattice[k] * fx0 + lattice[k + cols] * fx
    high = lattice[k + 1] * fx0 + lattice[k + cols + 1] * fx
    value = np.where(flat, level, level + variation * (low * (1 - fy) + high * fy))
    for g, (_, rows) in enumerate(d.light_groups):
        vals[rows] = value[g]


def _shade(st: _Stack, lay: Lanes, xs, ys, px_all, py_all, light, d2u, vals) -> None:
    """Lamp light where some light row of a cone sees the box and no other robot crosses the sight line.

    Only lit (cone, robot) sight lines are tested, each against its robot's pairs (its others in
    index order), all cones' lines in one pass; a pair's reach test uses its squared distance
    ``d2u`` (the kernel's ``cx * cx + cy * cy``, the same float), and the rest of the test is
    computed for the pairs within reach only.
    """
    sub, seen, tb, qx, qy = light
    lit = np.zeros((len(st.b_light), len(sub)), dtype=bool)
    for n, (i, _, _) in enumerate(st.lr):
        lit[i] |= seen[n]
    li, si = np.nonzero(lit)
    if not len(li):
        return
    qi = sub[si]
    px, py = px_all[qi], py_all[qi]
    sx = qx[li, si] - px
    sy = qy[li, si] - py
    length2 = sx * sx + sy * sy
    length2 = np.where(1e-300 > length2, 1e-300, length2)
    near = (np.sqrt(length2) + 0.5) * (1.0 + BOUND_SLACK) + BOUND_SLACK
    near2 = near * near
    shaded = np.zeros(len(li), dtype=bool)
    start = lay.pair_start[qi]
    counts = lay.pair_start[qi + 1] - start
    n_p = int(counts.sum())
    if n_p:
        line = np.repeat(np.arange(len(li)), counts)  # each tested pair's sight line
        pair = np.arange(n_p) - np.repeat(np.cumsum(counts) - counts - start, counts)
        close = np.flatnonzero(~(d2u[lay.pair_und[pair]] > near2[line]))  # pairs exist: d2u was made
        line, pair = line[close], pair[close]
        cx = xs[lay.pair_j[pair]] - px[line]
        cy = ys[lay.pair_j[pair]] - py[line]
        sxl, syl = sx[line], sy[line]
        s = (cx * sxl + cy * syl) / length2[line]
        s = np.where(s < 0.0, 0.0, np.where(s > 1.0, 1.0, s))
        mx = cx - s * sxl
        my = cy - s * syl
        shaded[line[mx * mx + my * my < 0.25]] = True
    # Each light row's lamp term on its cone's unshaded lines that it sees.
    ri, ei = np.nonzero(seen[:, si] & (li == st.lr_cone) & ~shaded)
    rows, cols = st.lr_row[ri], qi[ei]
    vals[rows, cols] = vals[rows, cols] + lay.box_light[cols] * _prox(tb[li[ei], si[ei]], st.lr_rng[ri])


def _switches(d, lay: Lanes, state: LaneState, h, forward, vals) -> None:
    """Switch rows: pushed backward (back switches), else a contact inside the cone (contacts in any order)."""
    n_q = len(h)
    robot, c_nx, c_ny = state.contacts
    c_q = lay.where[robot]
    if len(c_q):
        mine = c_q >= 0
        c_q, c_nx, c_ny = c_q[mine], c_nx[mine], c_ny[mine]
    cmd = None
    for k, o, back, threshold, c_h in d.switches:
        hit = np.zeros(n_q, dtype=bool)
        if back:
            if cmd is None:
                cmd = state.command[lay.q_robot]
            hit = forward < np.where(cmd < 0.0, cmd, 0.0) - threshold
        if len(c_q):
            turned = h[c_q] + o
            touch = c_nx * _map(math.cos, turned) + c_ny * _map(math.sin, turned) >= c_h
            touched = np.zeros(n_q, dtype=bool)
            touched[c_q[touch]] = True
            hit = hit | touched
        vals[k] = np.where(hit, 1.0, 0.0)
