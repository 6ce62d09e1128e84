"""What a trial measures as it runs, for one arena or a batch of them: one implementation for both.

A trial run alone (:func:`logicbots.sweep.trial.run_trial`) and the same
trial as one arena of a batch (:mod:`logicbots.batched`) must give the same
dict bit for bit, so both feed their ticks to :class:`Measures` — a lone run
is a batch of one arena.  Measured per arena:

* ``events`` — over all its robots, the ticks on which each of
  :data:`EVENT_NETS` present in its netlists switched on (the stagnation
  monitor firing, the cyclic-behaviour detector firing, random motions);
* ``cyclic_windows`` of ``windows`` — the trajectory metric: a robot's
  :data:`CYCLE_WINDOW`-tick window is cyclic when it travelled at least
  :data:`CYCLE_PATH` of what full speed would cover but ended less than
  :data:`CYCLE_DISPLACEMENT` of that path away from where the window began
  (motion without progress);
* the box's travel at :data:`FIG6_STEPS` (the paper's Fig 6: about 130 units in 404 steps).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..ir import Netlist
from ..lang.switches import switched_name
from ..run import Controller, TickRecord
from ..world import World

#: Nets a trial counts rising edges of, when the netlist has them.
EVENT_NETS = ("stall.done", "cycling", "panic")
#: The cyclic-behaviour window, ticks, and its two fractions (see the module docstring).
CYCLE_WINDOW = 100
CYCLE_PATH = 0.4
CYCLE_DISPLACEMENT = 0.35
#: The paper's Fig 6: the box moved about 130 units in 404 steps.
FIG6_STEPS = 404


def event_probes(netlist: Netlist) -> tuple[int, ...]:
    """The nets of :data:`EVENT_NETS` the netlist has, as the probes its controller is given."""
    return tuple(netlist.net_names.index(n) for n in event_names(netlist))


def event_names(netlist: Netlist) -> list[str]:
    """The names of :data:`EVENT_NETS` the netlist has, in that order."""
    return [n for n in EVENT_NETS if n in netlist.net_names]


class Measures:
    """The measurements of ``worlds`` (arenas numbered as the batch numbers them), fed every tick.

    ``arena_netlists[k]``: the netlists arena ``k``'s robots run (its
    events are those their nets have); ``controllers``: the tick loop's,
    whose lane ``i`` is robot ``controllers[c].robots[i]`` of the batch;
    ``base[k]``: arena ``k``'s first robot in the batch's numbering.
    """

    def __init__(
        self,
        worlds: Sequence[World],
        arena_netlists: Sequence[Sequence[Netlist]],
        controllers: Sequence[Controller],
        base: np.ndarray,
    ) -> None:
        self.worlds = list(worlds)
        self.base = np.asarray(base, dtype=np.int64)
        sizes = np.diff(self.base)
        arena_of = np.repeat(np.arange(len(worlds)), sizes)
        # Per arena: the event nets its netlists have (its result's keys), and counts of every EVENT_NETS column.
        self.event_keys = [[n for n in EVENT_NETS if any(n in event_names(nl) for nl in nls)] for nls in arena_netlists]
        self.events = np.zeros((len(worlds), len(EVENT_NETS)), dtype=np.int64)
        self.at_fig6: list[float | None] = [None] * len(worlds)
        self.cyclic = np.zeros(len(worlds), dtype=np.int64)
        self.windows = np.zeros(len(worlds), dtype=np.int64)
        self.start = np.concatenate([w.positions for w in worlds]).reshape(-1, 2).copy()
        self.last = self.start.copy()
        self.path = np.zeros(len(self.start))
        self.min_path = np.repeat([CYCLE_PATH * CYCLE_WINDOW * w.scenario.speeds.fast for w in worlds], sizes)
        self.arena_of = arena_of
        self.controllers = list(controllers)
        self.names = [event_names(c.netlist) for c in controllers]
        self.columns = [np.array([EVENT_NETS.index(n) for n in names], dtype=np.intp) for names in self.names]
        self.lane_arena = [arena_of[c.robots] for c in controllers]
        self.previous: list[np.ndarray | None] = [None] * len(controllers)
        self._live: tuple[tuple[int, ...], np.ndarray, np.ndarray] | None = None  # live arenas, their rows, lanes' liveness

    def _rows(self, live: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
        """The batch rows of the ``live`` arenas' robots and their positions now."""
        if len(self.worlds) == 1:
            return np.arange(len(self.start)), self.worlds[0].positions
        return self._live_rows(live), np.concatenate([self.worlds[k].positions for k in live]).reshape(-1, 2)

    def _live_rows(self, live: Sequence[int]) -> np.ndarray:
        """The rows of the ``live`` arenas (remade only when an arena has left)."""
        key = tuple(live)
        if self._live is None or self._live[0] != key:
            rows = np.concatenate([np.arange(self.base[k], self.base[k + 1]) for k in live]) if live else np.zeros(0, np.intp)
            alive = np.zeros(len(self.worlds), dtype=bool)
            alive[list(live)] = True
            self._live = (key, rows, alive)
        return self._live[1]

    def tick(self, record: TickRecord, live: Sequence[int], tick: int) -> None:
        """One tick of the ``live`` arenas (those that stepped), now at ``tick``."""
        rows, pos = self._rows(live)
        self.path[rows] += np.hypot(*(pos - self.last[rows]).T)
        self.last[rows] = pos
        if tick % CYCLE_WINDOW == 0:
            disp = np.hypot(*(pos - self.start[rows]).T)
            path = self.path[rows]
            cyclic = (path >= self.min_path[rows]) & (disp < CYCLE_DISPLACEMENT * path)
            self.cyclic += np.bincount(self.arena_of[rows], weights=cyclic, minlength=len(self.worlds)).astype(np.int64)
            live_arr = np.asarray(live, dtype=np.int64)
            self.windows[live_arr] += np.diff(self.base)[live_arr]
            self.start[rows] = pos
            self.path[rows] = 0.0
        # record.probes has one array per controller (zero columns for one with no
        # robots): behaviour nets, the event nets, the arbiters' nets.
        for c_k, (c, pr) in enumerate(zip(self.controllers, record.probes)):
            now = pr[len(c.behavior_nets):len(c.behavior_nets) + len(self.names[c_k])]
            before = self.previous[c_k] if self.previous[c_k] is not None else np.zeros_like(now)
            if len(self.names[c_k]) and len(c.robots):
                arenas = self.lane_arena[c_k]
                rising = now & ~before
                if len(self.worlds) > 1:  # a lane of an arena that has left counts nothing
                    self._live_rows(live)
                    rising &= self._live[2][arenas]
                for col, row in zip(self.columns[c_k], rising):
                    self.events[:, col] += np.bincount(arenas, weights=row, minlength=len(self.worlds)).astype(np.int64)
            self.previous[c_k] = now.copy()
        if tick == FIG6_STEPS:
            for k in live:
                self.at_fig6[k] = self.worlds[k].box_displacement

    def result(self, k: int, job: dict, chip_disagreements: int | None = None) -> dict:
        """The trial dict of arena ``k``, run as ``job`` (``run_trial``'s keyword arguments).

        With fuse maps in the loop (``chips``), ``chip_disagreements`` counts the
        robot-ticks on which the chips and the netlist disagreed.
        """
        w = self.worlds[k]
        aln = job.get("aln")
        chips = job.get("chips") or ()
        at = self.at_fig6[k]
        return {
            "netlist": switched_name(job["netlist_path"], job.get("switches") or {}) if job.get("netlist_path") else None,
            "scenario": Path(job["scenario_path"]).name if job.get("scenario_path") else None,
            "robots": w.n_robots,
            "seed": job["seed"],
            "steps_limit": job["steps"],
            "finished": bool(w.finished),
            "steps": int(w.tick),
            "box_displacement": round(w.box_displacement, 6),
            "box_displacement_at_404": round(at if at is not None else w.box_displacement, 6),
            "collisions": int(w.collisions),
            "events": {n: int(self.events[k, EVENT_NETS.index(n)]) for n in self.event_keys[k]},
            "cyclic_windows": int(self.cyclic[k]),
            "windows": int(self.windows[k]),
        } | ({"chips": [Path(c).name for c in chips], "chip_disagreements": chip_disagreements} if chips else {}) | (
            {"aln_quality": aln.quality, "arbiter_seed": aln.seed} if aln else {})


__all__ = ["CYCLE_DISPLACEMENT", "CYCLE_PATH", "CYCLE_WINDOW", "EVENT_NETS", "FIG6_STEPS", "Measures",
           "event_names", "event_probes"]
