"""One seeded trial: a run of one population in one world, measured.

:func:`run_trial` is the sweep's unit of work: a plain function of plain
arguments (paths, numbers, :class:`~logicbots.world.overrides.Override`
values) that returns a plain dict, so a process pool or a Dask worker can
run it and the same arguments give the same dict on any of them (the paths
name files the worker must find there: on another host, the same files at
the same paths, and the same pinned pymunk).
"""

from __future__ import annotations

import os
from typing import Mapping, Sequence

import numpy as np

from ..run import Simulation
from ..simulate import chip_logic, load_population
from ..world.overrides import Override, scenario_with
from .arbiters import Arbiter, arbiter_parts
from .measures import CYCLE_DISPLACEMENT, CYCLE_PATH, CYCLE_WINDOW, EVENT_NETS, FIG6_STEPS, Measures, event_probes


def run_trial(
    netlist_path: str | os.PathLike | None,
    scenario_path: str | os.PathLike | None,
    robots: int | None,
    seed: int,
    steps: int,
    chips: Sequence[str] = (),
    overrides: Sequence[Override] = (),
    aln: Arbiter | None = None,
    switches: Mapping[str, int] | None = None,
) -> dict:
    """One seeded run; returns finished, steps, box travel, events and Fig 6 numbers.

    ``overrides``: scenario values set by key path (``box.friction=40``,
    :mod:`logicbots.world.overrides`), before ``robots`` sets the population.

    ``aln``: the arbiter of one quality the controller's ``part`` line takes
    (:mod:`logicbots.sweep.arbiters`); the result then records its quality and seed.

    ``switches``: constant wires of ``netlist_path`` set to 0 or 1 (an
    experiment's variant, :mod:`logicbots.lang.switches`); the result's
    ``netlist`` then names them (``subsumption.monitor_on0.cycle_on0.net``).

    ``chips``: the robots' logic from these fuse maps (``simulate --chip``);
    the result then names them and counts the robot-ticks on which the chip
    and the netlist disagreed.

    ``events``, ``cyclic_windows`` of ``windows`` and the box's travel at
    step 404 are :class:`~logicbots.sweep.measures.Measures`' (the batched
    runner's too).
    """
    scenario = scenario_with(scenario_path or None, overrides)
    if robots is not None:
        scenario = scenario.with_robots(robots)
    with arbiter_parts(aln) as parts:
        netlists = load_population(scenario, netlist_path, parts, switches)
    logic = chip_logic(chips, netlists) if chips else "compiled"
    sim = Simulation(scenario, netlists, np.random.default_rng(seed), evaluator=logic,
                     probes=[event_probes(nl) for nl in netlists])
    w = sim.world
    measures = Measures([w], [netlists], sim.controllers, np.array([0, w.n_robots]))
    sim.run(steps, on_tick=lambda record: measures.tick(record, (0,), w.tick))
    job = dict(netlist_path=netlist_path, scenario_path=scenario_path, seed=seed, steps=steps, chips=chips, aln=aln,
               switches=switches)
    disagreeing = sum(c.logic.disagreeing for c in sim.controllers) if chips else None
    return measures.result(0, job, disagreeing)


__all__ = ["CYCLE_DISPLACEMENT", "CYCLE_PATH", "CYCLE_WINDOW", "EVENT_NETS", "FIG6_STEPS", "run_trial"]
