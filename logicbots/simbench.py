"""The ``simulation`` section of ``logicbots bench``: whole ticks, fast vs naive.

A tick here is everything a run does: bulk state read, all sensors, the
thresholders, the netlist for every robot, motor decode, forces, physics.
The naive baseline does the same work the obvious way — body-by-body
property access, per-robot pymunk queries, one reference-interpreter step per
robot — in the same run, so the ratio is this machine's, not a quoted one.

The arena grows with the population (the default scenario's density is kept
up to about one robot per 16 square diameters) so 10,000 robots fit.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .bench import REFERENCE_NETLIST, progress
from .lang import load_netlist
from .run import Simulation
from .world import default_scenario

ROBOTS = (5, 100, 1_000, 10_000)


def _simulation(n: int, sensing: str, evaluator: str, seed: int = 1) -> Simulation:
    base = default_scenario()
    size = max(base.arena.size, math.sqrt(16.0 * n))
    scenario = replace(base, arena=replace(base.arena, size=size)).with_robots(n)
    netlist = load_netlist(REFERENCE_NETLIST)
    return Simulation(
        scenario,
        [netlist] * len(scenario.robots),
        np.random.default_rng(seed),
        sensing=sensing,
        evaluator=evaluator,
    )


def _ticks_per_second(sim: Simulation, min_time: float, max_ticks: int) -> float:
    sim.tick()  # warm-up: first-tick allocations are not the steady state
    ticks, t0 = 0, time.perf_counter()
    while ticks < max_ticks:
        sim.tick()
        ticks += 1
        if time.perf_counter() - t0 >= min_time:
            break
    return ticks / (time.perf_counter() - t0)


def simulation_bench(quick: bool) -> dict:
    """Robot-ticks per second at 5…10,000 robots, fast path against the naive one."""
    min_time = 0.3 if quick else 2.0
    rows = []
    for n in ROBOTS:
        progress(f"simulation: {n} robots (fast)")
        fast = _ticks_per_second(_simulation(n, "fast", "compiled"), min_time, 100_000)
        progress(f"simulation: {n} robots (naive)")
        naive_ticks = 3 if n >= 10_000 else (10 if n >= 1000 else 1000)
        naive = _ticks_per_second(_simulation(n, "reference", "interpreter"), min_time, naive_ticks)
        rows.append(
            {
                "robots": n,
                "ticks_per_s": round(fast, 1),
                "robot_ticks_per_s": round(fast * n),
                "naive_robot_ticks_per_s": round(naive * n),
                "speedup_vs_naive": round(fast / naive, 1),
            }
        )
    by_n = {r["robots"]: r for r in rows}
    notes = [
        f"netlist: {REFERENCE_NETLIST.name}; default scenario, arena grown to fit the population",
        f"5-robot default scenario: {by_n[5]['ticks_per_s']:,.0f} ticks/s (target >= 8,000)",
        f"10,000 robots: {by_n[10_000]['robot_ticks_per_s']:,} robot-ticks/s (target >= 400,000)",
        f"1,000 robots: {by_n[1000]['speedup_vs_naive']}x the naive baseline (target >= 8x)",
    ]
    return {"title": "Simulation: whole ticks (sense, logic, drive, physics)", "rows": rows, "notes": notes}
