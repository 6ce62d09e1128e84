"""Many independent arenas stepped as one world, each trial exactly as it runs alone.

Why: a sweep runs thousands of small trials (the paper's grid: 1,320 of 5-19
robots), and a small world's tick is mostly per-call overhead — numpy's,
the interpreter's — not arithmetic.  Here the arenas of a batch share that
overhead: the tick loop (``logicbots.run``) sees one world of every
arena's robots, so thresholding, every netlist evaluation, decoding and
driving are one call each over all arenas as lanes, and the sensors of all
small arenas are one lane pass (:mod:`.lanes`).

Bit for bit the same trials as alone (the tests compare every tick):

* Each arena is a :class:`~.world.World` built as it is alone (same
  placement and ambient field drawn from its own generator), with its own
  pymunk Space.  Measured: one shared Space is *not* bit-identical — contacts
  and constraints are solved in the order of the Space's arbiter list,
  which a shared bounding-box tree builds in another order than a lone
  Space's (and arenas set far apart move every coordinate to another
  exponent, so other roundings); ``logicbots bench``'s batch section prints
  the check.  So every arena keeps its Space and ``step`` steps them one
  after another; bare physics is the small part of a small world's tick.
* Each arena's random numbers come from its own generator in the order it
  draws them alone: sensor noise, then random bits, controller by
  controller (:meth:`sense`, :meth:`generators`).
* Arenas whose world senses in plain floats (the rule,
  :func:`~.backends.default_backends`) are sensed together by
  :mod:`.lanes`, which gives their kernel's bits; any other arena is sensed
  by its own back end.  The wheel speeds are set with ScalarDrive's
  arithmetic for all (ArrayDrive's bits are the same: tested).

Robots are numbered arena after arena: arena ``k``'s robot ``i`` is robot
``base[k] + i`` of the batch; :attr:`arena_of` and :attr:`robot_groups` say
whose it is and which controller runs it.  A finished arena leaves the
batch (:meth:`retire`): it is no longer stepped, draws nothing, and its
robots' lanes read zeros (the lane pass may go on computing its frozen
scene until a quarter of the batch has left, rather than remake its
layout at every departure).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..ir import SensorSpec
from .backends import ScalarDrive, ScalarSensing
from .chipmunk import Channel, step_space
from .contacts import BodyCodes, new_pairs, touching
from .lanes import Arena, Lanes, LaneState
from .sensing import ContactSet, Plan
from .world import _ANGLE, _ARB, _POS, _STATE, _VEL, World


class BatchWorld:
    """Arenas (lone :class:`World` s) as one world for the tick loop (``run.TickWorld``).

    ``groups[k][i]``: the batch controller of arena ``k``'s robot ``i``
    (arenas running the same netlist share one, so it evaluates them as lanes).
    """

    def __init__(self, worlds: Sequence[World], groups: Sequence[np.ndarray]) -> None:
        if len(worlds) != len(groups) or any(len(g) != w.n_robots for w, g in zip(worlds, groups)):
            raise ValueError("one group per robot of every arena")
        self.worlds = list(worlds)
        sizes = [w.n_robots for w in worlds]
        self.base = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.n_robots = int(self.base[-1])
        self.arena_of = np.repeat(np.arange(len(worlds)), sizes)
        self.robot_groups = (np.concatenate([np.asarray(g, np.int64) for g in groups])
                             if groups else np.zeros(0, np.int64))
        self.active = np.ones(len(worlds), dtype=bool)
        self.tick = 0
        self._lanes = [isinstance(w.sensor, ScalarSensing) for w in worlds]
        self._version = 0  # bumped when sensing schedules are remade (``retire``)
        self._scheduled = len(self.worlds)  # arenas active when the schedules were last remade
        self._splits: dict[int, tuple[np.ndarray, list]] = {}
        self._layouts: dict[tuple, tuple] = {}  # sensing schedules (``_schedule``)
        self._passes: dict[tuple, _Pass] = {}  # resolved sensor list -> its lane pass
        self._physics_init()

    # ------------------------------------------------------------ membership

    def retire(self, arenas: Sequence[int]) -> None:
        """Arenas that leave the batch: never stepped, sensed or drawn from again."""
        for k in arenas:
            if self.active[k] and self._row0[k] >= 0:
                self._hand_back_pairs(k)
            self.active[k] = False
        if len(arenas):
            self._members = None
        # Sensing schedules still read a retired arena (frozen; its columns zeroed, nothing drawn)
        # until a quarter of the arenas they were made for have left: remaking one costs a few ms.
        if np.count_nonzero(self.active) < 0.75 * self._scheduled:
            self._version += 1
            self._scheduled = int(np.count_nonzero(self.active))
            self._layouts.clear()
            self._passes.clear()

    @property
    def finished(self) -> bool:
        """Every arena has left the batch."""
        return not self.active.any()

    def split(self, robots: np.ndarray) -> list[tuple[int, slice, np.ndarray]]:
        """``robots`` (batch numbers, ascending) as runs per arena: (arena, positions in ``robots``, local indices).

        Cached by identity for the tick loop, which passes each controller's same array every tick.
        """
        hit = self._splits.get(id(robots))
        if hit is not None and hit[0] is robots:
            return hit[1]
        mine = np.asarray(robots, dtype=np.int64)
        runs: list[tuple[int, slice, np.ndarray]] = []
        if len(mine):
            if np.any(np.diff(mine) <= 0):
                raise ValueError("robots must be ascending batch numbers")
            arena = self.arena_of[mine]
            cuts = np.flatnonzero(np.diff(arena)) + 1
            starts = np.concatenate([[0], cuts]).tolist()
            stops = np.concatenate([cuts, [len(mine)]]).tolist()
            runs = [(int(arena[a]), slice(a, b), mine[a:b] - self.base[arena[a]]) for a, b in zip(starts, stops)]
        if len(self._splits) >= 64:
            self._splits.clear()
        self._splits[id(robots)] = (robots, runs)
        return runs

    # ------------------------------------------------------------ the protocol

    def generators(self, robots: np.ndarray) -> list[tuple[np.random.Generator | None, int]]:
        """Each arena's own generator for its run of ``robots``; None for an arena that has left."""
        m = self._membership()  # remade when an arena leaves: the cache below lives as long
        hit = m.generators.get(id(robots))
        if hit is None or hit[0] is not robots:
            runs = [(self.worlds[k].rng if self.active[k] else None, s.stop - s.start) for k, s, _ in self.split(robots)]
            if len(m.generators) >= 64:
                m.generators.clear()
            hit = m.generators[id(robots)] = (robots, runs)
        return hit[1]

    def sense(self, specs: Sequence[SensorSpec], robots: np.ndarray | None = None) -> np.ndarray:
        """Readings ``(len(specs), len(robots))``: each arena's as it senses alone, noise from its own generator."""
        if robots is None:
            robots = np.arange(self.n_robots)
        out = np.zeros((len(specs), len(robots)))
        lane_groups, alone = self._schedule(specs, robots)
        active = self.active
        for group in lane_groups:
            shared, order, counts, out_cols, noise = group.pass_, group.order, group.counts, group.out_cols, group.noise
            block = shared.block(self)[:, group.block_cols(self)]  # a copy: the pass's block stays clean
            if noise is not None:  # every arena adds the same runs: draw each arena's, add them at once
                for rows, sigma in noise:
                    shape = (rows.stop - rows.start,)
                    draws = [self.worlds[k].rng.normal(0.0, sigma, size=shape + (n,)) if active[k]
                             else np.zeros(shape + (n,)) for k, n in zip(order, counts)]
                    block[rows] += np.concatenate(draws, axis=1)
            else:
                at = 0
                for k, n in zip(order, counts):  # the noise World.sense adds, in its order
                    w, part = self.worlds[k], slice(at, at + n)
                    for rows, sigma in w._plan_and_noise(specs)[1] if active[k] else ():
                        block[rows, part] += w.rng.normal(0.0, sigma, size=(rows.stop - rows.start, n))
                    at += n
            out[:, out_cols] = block
        for k, s, idx in alone:
            if active[k]:
                out[:, s] = self.worlds[k].sense(specs, idx)
        if not active.all():
            out[:, ~active[self.arena_of[np.asarray(robots, dtype=np.int64)]]] = 0.0
        return out

    def _schedule(self, specs: Sequence[SensorSpec], robots: np.ndarray) -> tuple[list["_LaneGroup"], list]:
        """How ``sense`` reads ``robots``: lane groups (one per distinct resolved sensor list) and arenas sensed alone.

        Every sensor list equal in value shares one lane pass per tick (:class:`_Pass`), whichever
        controllers ask for it: a batch whose trials each run their own netlist (one arbiter per
        trial) still senses in one pass.  Remade when schedules are (``retire``); cached by the
        identity of ``specs`` and ``robots``.
        """
        key = (id(specs), id(robots), self._version)
        hit = self._layouts.get(key)
        if hit is not None and hit[0] is specs and hit[1] is robots:
            return hit[2], hit[3]
        runs = [(k, s, idx) for k, s, idx in self.split(robots) if self.active[k]]
        members: dict[int, tuple[_Pass, list]] = {}
        for run in runs:
            if self._lanes[run[0]]:
                resolved = self.worlds[run[0]].resolve_specs(specs)
                shared = self._passes.get(resolved)
                if shared is None:
                    shared = self._passes[resolved] = _Pass(Plan.of(resolved))
                members.setdefault(id(shared), (shared, []))[1].append(run)
        groups = []
        for shared, chosen in members.values():
            shared.want(k for k, _, _ in chosen)
            order = [k for k, _, _ in chosen]
            runs_of = [self.worlds[k]._plan_and_noise(specs)[1] for k in order]
            noise = runs_of[0] if all(r == runs_of[0] for r in runs_of) else None
            groups.append(_LaneGroup(shared, chosen, noise))
        alone = [r for r in runs if not self._lanes[r[0]]]
        self._layouts[key] = (specs, robots, groups, alone)
        return groups, alone

    def drive(self, left: np.ndarray, right: np.ndarray) -> None:
        """Wheel speeds of every robot (batch numbering); arenas that have left ignore theirs.

        The arithmetic of :class:`~.backends.ScalarDrive` over all the arenas
        it drives alone, at once, cosines and sines from ``math`` element by
        element (the bits it gives alone), headings from the batch's state
        array and the velocities written into its velocity array in one
        assignment each; an arena with another drive uses it.
        """
        left = np.asarray(left, dtype=np.float64)
        right = np.asarray(right, dtype=np.float64)
        if left.shape != (self.n_robots,) or right.shape != (self.n_robots,):
            raise ValueError(f"drive wants two arrays of {self.n_robots} wheel speeds")
        m = self._membership()
        for k in m.own_drive:
            self.worlds[k].drive(left[self.base[k]:self.base[k + 1]], right[self.base[k]:self.base[k + 1]])
        if not m.driven:
            return
        rows = m.drive_rows
        heading = self._state[m.head_rows, _ANGLE]
        l, r = left[rows], right[rows]
        f = (l + r) / 2
        spin = (r - l) / m.axle / m.dt
        mid = heading + spin * m.dt / 2
        speed = f / m.dt
        mids = mid.tolist()
        vel = np.empty((len(rows), 3))
        vel[:, 0] = speed * np.fromiter(map(math.cos, mids), np.float64, len(mids))
        vel[:, 1] = speed * np.fromiter(map(math.sin, mids), np.float64, len(mids))
        vel[:, 2] = spin
        self._vel[m.ctrl_rows] = vel
        for w, a, b in m.driven:
            w.command = f[a:b]

    def step(self) -> None:
        """One tick of every arena still in the batch, each in its own Space, read back as one.

        Arena after arena, its velocities are written, its Space stepped (as
        ``World.step`` does) and its bodies and arbiters appended to one buffer
        each, while its memory is in cache; then a world's arrays are views of
        this tick's fresh state array, as alone, and contacts and new collisions
        are found for all arenas at once (:mod:`.contacts`).  An arena whose
        world sets bodies one by one steps itself.
        """
        m = self._membership()
        vel, state, arbiters = self._vel_ch, self._state_ch, self._arb_ch
        state.clear()
        arbiters.clear()
        ints, ends = arbiters.ints, []
        for w, start, substeps, h in m.steps:
            space = w.space
            vel.set_bodies(space, start)
            for _ in range(substeps):
                step_space(space, h)
            state.get_bodies(space)
            arbiters.get_arbiters(space)
            ends.append(ints.num)
        for k in m.own_step:
            self.worlds[k].step()
        if m.fast:
            self._read(m, ends)
        self.tick += 1

    # ------------------------------------------------------------ physics

    def _physics_init(self) -> None:
        """One velocity array and one state, arbiter and velocity channel for every arena that moves bodies in bulk.

        Arena ``k``'s bodies are rows ``_row0[k]`` on of the velocity and state
        arrays (-1: the arena steps itself); its world writes and reads the
        velocity rows as its own (``World._use_vel``).
        """
        row0, at = [], 0
        for w in self.worlds:
            row0.append(at if w.sensing == "fast" else -1)
            at += len(w._body_ids) if w.sensing == "fast" else 0
        self._row0 = row0
        self._vel = np.zeros((at, 3))
        for w, r in zip(self.worlds, row0):
            if r >= 0:
                self._vel[r:r + len(w._body_ids)] = w._vel
                w._use_vel(self._vel[r:r + len(w._body_ids)])
        self._vel_ch = Channel(_VEL)
        self._vel_ch.use_floats(self._vel)
        self._state_ch = Channel(_STATE)
        self._arb_ch = Channel(_ARB)
        self._codes = BodyCodes([(w._body_ids[: 1 + w.n_robots], w.n_robots) for w in self.worlds])
        span = self._codes.span
        self._pairs = np.concatenate([w._pairs_prev + k * span for k, w in enumerate(self.worlds) if row0[k] >= 0]
                                     + [np.zeros(0, np.int64)])
        self._members: _Members | None = None
        self._state = np.zeros((at, 6))
        self._contact_rows: tuple | None = None  # this tick's (robot, nx, ny, arena) of every arena read (``_read``)
        m = self._membership()
        if m.fast:  # the state every world holds now, for the first drive
            self._state_ch.clear()
            for w in m.fast:
                self._state_ch.get_bodies(w.space)
            self._state = self._state_array(m)

    def _membership(self) -> "_Members":
        """Who is stepped, read and driven how, remade when arenas leave."""
        if self._members is None:
            self._members = _Members(self)
        return self._members

    def _state_array(self, m: "_Members") -> np.ndarray:
        """The state channel's rows (every bulk arena's, read in order) as a fresh array laid out as ``_vel``.

        An arena not read (it has left) keeps its rows of the last state: a lane pass may still read it.
        """
        got = self._state_ch.float_array().reshape(-1, 6)
        if len(got) != m.n_rows:
            raise RuntimeError("an arena's Space holds other bodies than its World built")
        if m.rows is None:
            return got.copy()
        st = self._state.copy()
        st[m.rows] = got
        return st

    def _read(self, m: "_Members", ends: list[int]) -> None:
        """This tick's state and contacts of every bulk arena, as each ``World._read_state`` reads its own.

        ``ends``: the arbiter channel's integer count after each arena's arbiters.
        """
        st = self._state = self._state_array(m)
        if m.rows is None:
            self._vel[:] = st[:, 3:6]
        else:
            self._vel[m.rows] = st[m.rows, 3:6]
        ch = self._arb_ch
        ints = np.frombuffer(ch.int_bytes(), dtype=np.uintp).reshape(-1, 3)
        arena = np.repeat(m.fast_k, np.diff(np.array([0] + ends)) // 3)
        robot, nx, ny, row_arena, keys = touching(self._codes, ints, ch.float_array().reshape(-1, 2), arena)
        new = new_pairs(keys, self._pairs)
        self._pairs = keys
        if len(new):
            per = np.bincount(new // self._codes.span, minlength=len(self.worlds))
            for k in np.flatnonzero(per).tolist():
                self.worlds[k].collisions += int(per[k])
        self._contact_rows = (robot, nx, ny, row_arena)
        # Each world's contacts as arrays (a lane pass reads the batch's rows above, not these).
        stops = np.searchsorted(row_arena, m.fast_k, side="right").tolist()
        boxes = st[m.box_rows][:, [_POS.start, _POS.start + 1, _ANGLE]].tolist()
        a = 0
        for (w, r0, r1), (x, y, angle), b in zip(m.spans, boxes, stops):
            w._take_state(st[r0:r1], x, y, angle)
            w.tick += 1
            w.box_path.append(w._box_xy)
            w.contacts = ContactSet(robot[a:b], nx[a:b], ny[a:b])
            a = b

    def _hand_back_pairs(self, k: int) -> None:
        """Arena ``k``'s touching pairs back to its world, which counts new collisions from them if stepped alone."""
        span = self._codes.span
        mine = self._pairs[(self._pairs >= k * span) & (self._pairs < (k + 1) * span)]
        w = self.worlds[k]
        w._pairs_prev = mine - k * span
        w._pairs_prev_keys = None


def _ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """``concatenate([arange(s, s + n) for s, n in zip(starts, lengths)])`` in a few calls (int64)."""
    ends = np.cumsum(lengths)
    return np.repeat(starts - (ends - lengths), lengths) + np.arange(ends[-1] if len(ends) else 0, dtype=np.int64)


class _Members:
    """A :class:`BatchWorld`'s active arenas, grouped by how they step and drive, with their rows.

    ``fast``: the worlds stepped and read by the batch (bulk state moves), in
    arena order, ``fast_k`` their arenas; ``steps``: (world, first velocity
    float, substeps, substep dt); ``spans``: (world, first row, end row) in the
    state array; ``rows``: those rows as one index, None when every arena's
    are there; ``own_step`` / ``own_drive``: arenas that step or drive themselves;
    ``driven``: (world, first, end) in the drive arrays of the arenas driven
    together, whose batch robots are ``drive_rows``, headings ``head_rows``
    of the state array and control bodies ``ctrl_rows`` of the velocity array.
    """

    def __init__(self, batch: BatchWorld) -> None:
        live = np.flatnonzero(batch.active).tolist()
        row0 = batch._row0
        fast_k = [k for k in live if row0[k] >= 0]
        self.fast = [batch.worlds[k] for k in fast_k]
        self.fast_k = np.array(fast_k, dtype=np.int64)
        self.steps = [(w, 3 * row0[k], w.scenario.physics.substeps, w.dt / w.scenario.physics.substeps)
                      for k, w in zip(fast_k, self.fast)]
        self.spans = [(w, row0[k], row0[k] + len(w._body_ids)) for k, w in zip(fast_k, self.fast)]
        self.n_rows = sum(r1 - r0 for _, r0, r1 in self.spans)
        self.box_rows = np.array([r0 for _, r0, _ in self.spans], dtype=np.int64)
        self.rows = None if self.n_rows == len(batch._vel) else _ranges(
            self.box_rows, np.array([r1 - r0 for _, r0, r1 in self.spans], dtype=np.int64))
        self.own_step = [k for k in live if row0[k] < 0]
        scalar = [k for k in live if row0[k] >= 0 and isinstance(batch.worlds[k].driver, ScalarDrive)]
        together = set(scalar)
        self.own_drive = [k for k in live if k not in together]
        worlds = [batch.worlds[k] for k in scalar]
        sizes = [w.n_robots for w in worlds]
        cuts = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64).tolist()
        self.driven = [(w, a, b) for w, a, b in zip(worlds, cuts[:-1], cuts[1:])]
        first, n = np.array([row0[k] for k in scalar], dtype=np.int64), np.array(sizes, dtype=np.int64)
        self.drive_rows = _ranges(batch.base[np.array(scalar, dtype=np.int64)], n)
        self.head_rows = _ranges(first + 1, n)
        self.ctrl_rows = _ranges(first + 1 + n, n)
        self.dt = np.repeat([w.dt for w in worlds], sizes)
        self.axle = np.repeat([w.scenario.robot.axle for w in worlds], sizes)
        self.generators: dict[int, tuple[np.ndarray, list]] = {}  # ``BatchWorld.generators``, by identity of robots


class _Pass:
    """One resolved sensor list's lane pass over every arena that asks for it, computed once per tick.

    Its arenas are read whole (every robot), so controllers asking for different robots of one
    arena, or arenas of different controllers with equal sensors, share it: a robot's readings do
    not depend on which others are asked.
    """

    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        self.arenas: list[int] = []
        self.generation = 0  # bumped when arenas join: the block's columns move
        self._lanes: Lanes | None = None
        self._offset: dict[int, int] = {}
        self._tick = -1
        self._block = np.zeros(0)
        self._rows: tuple | None = None  # ``_gather``'s rows of the batch's state, for this layout

    def want(self, arenas: Sequence[int]) -> None:
        """Arenas to read from the next computation on."""
        new = set(arenas) - set(self.arenas)
        if new:
            self.arenas = sorted(set(self.arenas) | new)
            self._lanes = None
            self.generation += 1

    def offsets(self, batch: "BatchWorld") -> dict[int, int]:
        """Each arena's first column in the block."""
        self._layout(batch)
        return self._offset

    def _layout(self, batch: "BatchWorld") -> Lanes:
        if self._lanes is None:
            worlds = [batch.worlds[k] for k in self.arenas]
            self._lanes = Lanes([Arena(w.truth(), w.ambient, np.arange(w.n_robots)) for w in worlds])
            self._offset = {k: int(self._lanes.q_base[i]) for i, k in enumerate(self.arenas)}
            self._tick = -1
            self._rows = None
        return self._lanes

    def block(self, batch: "BatchWorld") -> np.ndarray:
        """Readings of every robot of the pass's arenas this tick, ``(len(specs), robots)``, before noise."""
        if self._tick != batch.tick or self._lanes is None:
            lanes = self._layout(batch)
            state = self._gather(batch, lanes)
            if state is None:
                self._block = lanes.sense_all(self.plan, [batch.worlds[k].truth() for k in self.arenas])
            else:
                self._block = lanes.sense_state(self.plan, state)
            self._tick = batch.tick
        return self._block

    def _gather(self, batch: "BatchWorld", lanes: Lanes) -> LaneState | None:
        """The arenas' moving state from the batch's own state array and contact rows, in lane order.

        What ``Lanes.gather`` reads from every arena's ground truth, the same
        values, in one indexing per field instead of one per arena and field.
        None when the batch has not read every arena itself (before its first
        step, or an arena that steps itself).  An arena that has left reads its
        last state and no contacts: its readings are zeroed (``sense``), and a
        robot's readings depend on its own arena only.
        """
        if batch._contact_rows is None:
            return None
        if self._rows is None:
            row0 = [batch._row0[k] for k in self.arenas]
            if any(r < 0 for r in row0):
                self._rows = ()
            else:
                sizes = [batch.worlds[k].n_robots for k in self.arenas]
                lane_of = np.full(len(batch.worlds), -1, dtype=np.int64)
                lane_of[self.arenas] = lanes.base[:-1]
                self._rows = (np.concatenate([r + 1 + np.arange(n) for r, n in zip(row0, sizes)] + [np.zeros(0, np.int64)]),
                              np.array(row0, dtype=np.int64), lane_of)
        if not self._rows:
            return None
        robot_rows, box_rows, lane_of = self._rows
        robots, boxes = batch._state[robot_rows], batch._state[box_rows]
        robot, nx, ny, arena = batch._contact_rows
        base = lane_of[arena]
        mine = base >= 0
        if not mine.all():
            robot, nx, ny, base = robot[mine], nx[mine], ny[mine], base[mine]
        back = self.plan.switch_back.any()
        return LaneState(
            positions=robots[:, _POS].copy(),
            headings=robots[:, _ANGLE].copy(),
            box_position=boxes[:, _POS].copy(),
            box_angle=boxes[:, _ANGLE].copy(),
            velocities=robots[:, 3:5].copy(),
            command=np.concatenate([batch.worlds[k].command for k in self.arenas]) if back else None,
            contacts=(robot + base, nx, ny),
        )


class _LaneGroup:
    """A schedule's runs (arena, columns of ``out``, local robots), read from one :class:`_Pass`."""

    def __init__(self, pass_: _Pass, runs: list[tuple[int, slice, np.ndarray]], noise: list | None) -> None:
        self.pass_ = pass_
        self.order = [k for k, _, _ in runs]
        self.counts = [len(idx) for _, _, idx in runs]
        self.out_cols = np.concatenate([np.arange(s.start, s.stop) for _, s, _ in runs])
        self.noise = noise
        self._runs = runs
        self._cols: tuple[int, np.ndarray] | None = None

    def block_cols(self, batch: "BatchWorld") -> np.ndarray:
        """The pass's block columns of this group's robots, in ``out_cols`` order."""
        shared = self.pass_
        if self._cols is None or self._cols[0] != shared.generation:
            offset = shared.offsets(batch)
            cols = np.concatenate([offset[k] + idx for k, _, idx in self._runs])
            self._cols = (shared.generation, cols)
        return self._cols[1]


__all__ = ["BatchWorld"]
