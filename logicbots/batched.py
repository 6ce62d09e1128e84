"""Many seeded trials run as one batch of arenas: the same result dicts as ``run_trial``, much sooner.

Entry point for the sweep engine::

    from logicbots.batched import run_trials_batched
    for position, result in run_trials_batched(jobs):   # jobs: run_trial keyword dicts
        ...                                             # result == run_trial(**jobs[position])

``jobs`` are the keyword arguments of ``run_trial`` (``netlist_path``,
``scenario_path``, ``robots``, ``seed``, ``steps``, optionally
``overrides``, ``switches`` and ``aln``); each trial's result is yielded as
soon as that trial finishes (its box off the edge or its step limit
reached), so a store can commit it at once.  The dict is the one
``run_trial`` returns for the same job, bit for bit (``tests/test_batched.py``
holds every field and every tick's state against lone runs): the arenas of
a batch are lone :class:`~logicbots.world.World` s joined by
:class:`~logicbots.world.batch.BatchWorld`, which keeps each one's physics,
random draws and sensing exactly as alone, and both measure through
:class:`~logicbots.sweep.measures.Measures`.

Arenas running the same netlist share one controller, evaluated over all of
them as lanes.  Trials with an ALN arbiter (``aln``) each have their own, so
their controller is the one netlist with the arbiter read from a ROM
(:mod:`logicbots.aln.rom`), each arena's lanes holding its own arbiter's
truth table in the ROM's pins.

Jobs are taken in order, up to ``batch`` at a time of the same world
(scenario file and overrides, so the wheel speeds the tick loop decodes are
one table); a batch runs until its last trial finishes, then the next batch
starts — our choice over refilling a running batch, whose lanes have the
robot counts of the trials that began it.  Jobs with ``chips`` (fuse maps
in the loop) are refused: run those with ``run_trial``.  One process; split
the jobs over processes to use more cores (every trial is independent:
:class:`logicbots.sweep.executors.Batched`).
"""

from __future__ import annotations

import os
from typing import Callable, Iterator, Sequence

import numpy as np

from .aln.rom import RomShape, with_rom
from .ir import Netlist
from .run import Simulation
from .simulate import load_population
from .sweep.arbiters import rom_shape, rom_words
from .sweep.measures import Measures, event_probes
from .world import Scenario, World
from .world.batch import BatchWorld
from .world.overrides import scenario_with

#: Trials stepped together by default.  Larger is quicker while trials finish at different times
#: (a batch's last trials pay its per-call costs alone): 240 paper-grid trials of avoid_goal_find
#: (5-19 robots, 1,000 steps) took 18.0 us per robot-tick in batches of 60, 14.3 in one of 240.
BATCH = 512


class _Trial:
    """One job in a batch: its world, its netlists and, with an ALN arbiter, its ROM's bits."""

    def __init__(self, position: int, job: dict, world: World, netlists: list[Netlist],
                 rom: tuple[RomShape, np.ndarray] | None) -> None:
        self.position = position
        self.job = job
        self.steps = int(job["steps"])
        self.world = world
        self.netlists = netlists
        self.rom = rom


def _held(trials: Sequence[_Trial], netlist: Netlist, lanes: np.ndarray, arena_of: np.ndarray) -> dict | None:
    """The ROM pins' values over a controller's lanes: each lane its arena's arbiter (None: no ROM)."""
    mine = [t.rom is not None and any(nl is netlist for nl in t.netlists) for t in trials]
    shape = next((t.rom[0] for t, m in zip(trials, mine) if m), None)
    if shape is None or shape.pins[0] not in {i.name for i in netlist.inputs}:
        return None
    table = np.zeros((len(trials), len(shape.pins)), dtype=bool)
    for k, (t, m) in enumerate(zip(trials, mine)):
        if m:  # only the arenas running this netlist: another ROM netlist may have another shape
            table[k] = t.rom[1]
    return dict(zip(shape.pins, table[arena_of[lanes]].T))


class _Batch:
    """A batch of trials as one :class:`Simulation` over a :class:`BatchWorld`, measured arena by arena."""

    def __init__(self, trials: list[_Trial]) -> None:
        self.trials = trials
        distinct: dict[int, int] = {}
        netlists: list[Netlist] = []
        groups = []
        for t in trials:
            codes = []
            for nl in t.netlists:
                if id(nl) not in distinct:
                    distinct[id(nl)] = len(netlists)
                    netlists.append(nl)
                codes.append(distinct[id(nl)])
            groups.append(np.array(codes, dtype=np.int64)[t.world.robot_groups])
        self.world = w = BatchWorld([t.world for t in trials], groups)
        held = [_held(trials, nl, np.flatnonzero(w.robot_groups == k), w.arena_of) for k, nl in enumerate(netlists)]
        self.sim = Simulation(trials[0].world.scenario, netlists, None, probes=[event_probes(nl) for nl in netlists],
                              world=w, held=held)
        self.measures = Measures(w.worlds, [t.netlists for t in trials], self.sim.controllers, w.base)

    def run(self, on_tick: Callable[[int], None] | None = None) -> Iterator[tuple[_Trial, dict]]:
        """Tick until every trial has finished, yielding each with its result as it does; ``on_tick(tick)`` after each tick."""
        w = self.world
        done = [k for k, t in enumerate(self.trials) if t.steps <= 0]
        w.retire(done)
        for k in done:
            yield self.trials[k], self.measures.result(k, self.trials[k].job)
        while not w.finished:
            live = np.flatnonzero(w.active).tolist()
            record = self.sim.tick()
            self.measures.tick(record, live, w.tick)
            if on_tick:
                on_tick(w.tick)
            done = [k for k in live if self.trials[k].world.finished or self.trials[k].world.tick >= self.trials[k].steps]
            w.retire(done)
            for k in done:
                yield self.trials[k], self.measures.result(k, self.trials[k].job)


def run_trials_batched(
    jobs: Sequence[dict], batch: int = BATCH, on_tick: Callable[[int], None] | None = None
) -> Iterator[tuple[int, dict]]:
    """``(position in jobs, run_trial result)`` for every job, each as its trial finishes; see the module docstring.

    ``on_tick(tick)`` is called after every tick of a batch (for progress: a
    batch ends by its step limit at the latest).
    """
    if batch < 1:
        raise ValueError(f"batch must be >= 1, got {batch}")
    for job in jobs:
        if job.get("chips"):
            raise ValueError("a job with chips (fuse maps in the loop) cannot be batched: run it with run_trial")
    scenarios: dict[tuple, Scenario] = {}
    populations: dict[tuple, list[Netlist]] = {}
    waiting: dict[tuple, list[int]] = {}

    def world_key(job: dict) -> tuple:
        # repr: an override's value may be a list (unhashable); equal reprs are equal overrides.
        return (os.fspath(job["scenario_path"]) if job.get("scenario_path") else None, repr(tuple(job.get("overrides") or ())))

    def trial(position: int) -> _Trial:
        job = jobs[position]
        key = world_key(job)
        if key not in scenarios:
            scenarios[key] = scenario_with(job.get("scenario_path") or None, job.get("overrides") or ())
        scenario = scenarios[key]
        if job.get("robots") is not None:
            scenario = scenario.with_robots(job["robots"])
        aln = job.get("aln")
        shape = rom_shape(aln) if aln else None
        switches = job.get("switches") or {}
        # One netlist object per file (and ROM) for the whole run: arenas running it share its evaluator.
        pop_key = (key, job.get("netlist_path"), tuple(g.netlist for g in scenario.robots), shape,
                   tuple(switches.items()))
        if pop_key not in populations:
            if shape is None:
                populations[pop_key] = load_population(scenario, job.get("netlist_path"), None, switches)
            else:  # loaded with the teacher in the part (the smallest arbiter of its shape), then the ROM put in
                base = load_population(scenario, job.get("netlist_path"), {aln.part: aln.teacher}, switches)
                populations[pop_key] = [with_rom(nl, shape) if f"{shape.part}.{shape.outputs[0]}" in nl.net_names
                                        else nl for nl in base]
        world = World(scenario, np.random.default_rng(job["seed"]))
        return _Trial(position, job, world, populations[pop_key], (shape, rom_words(aln)) if aln else None)

    def flush(key: tuple) -> Iterator[tuple[int, dict]]:
        positions = waiting.pop(key)
        for t, result in _Batch([trial(p) for p in positions]).run(on_tick):
            yield t.position, result

    for position, job in enumerate(jobs):
        key = world_key(job)
        waiting.setdefault(key, []).append(position)
        if len(waiting[key]) >= batch:
            yield from flush(key)
    for key in list(waiting):
        yield from flush(key)


__all__ = ["BATCH", "run_trials_batched"]
