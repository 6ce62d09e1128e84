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

import numpy as np

from .bench import REFERENCE_NETLIST, progress, speedup_row, ticks_per_second
from .lang import load_netlist
from .run import Simulation
from .world.bench import ROBOTS, bench_scenario


def _simulation(n: int, sensing: str, evaluator: str, seed: int = 1) -> Simulation:
    scenario = bench_scenario(n)
    netlist = load_netlist(REFERENCE_NETLIST)
    return Simulation(
        scenario,
        [netlist] * len(scenario.robots),
        np.random.default_rng(seed),
        sensing=sensing,
        evaluator=evaluator,
    )


def simulation_bench(quick: bool) -> dict:
    """Robot-ticks per second at 5…10,000 robots, fast path against the naive one."""
    min_time = 0.3 if quick else 2.0
    rows = []
    for n in ROBOTS:
        progress(f"simulation: {n} robots (fast)")
        fast = ticks_per_second(_simulation(n, "fast", "compiled").tick, min_time, 100_000)
        progress(f"simulation: {n} robots (naive)")
        naive_ticks = 3 if n >= 10_000 else (10 if n >= 1000 else 1000)
        naive = ticks_per_second(_simulation(n, "reference", "interpreter").tick, min_time, naive_ticks)
        rows.append(speedup_row(n, fast, naive))
    by_n = {r["robots"]: r for r in rows}
    notes = [
        f"netlist: {REFERENCE_NETLIST.name}; default scenario, arena grown to fit the population",
        f"5-robot default scenario: {by_n[5]['ticks_per_s']:,.0f} ticks/s (target >= 8,000)",
        f"10,000 robots: {by_n[10_000]['robot_ticks_per_s']:,} robot-ticks/s (target >= 400,000)",
        f"1,000 robots: {by_n[1000]['speedup_vs_naive']}x the naive baseline (target >= 8x)",
    ]
    return {"title": "Simulation: whole ticks (sense, logic, drive, physics)", "rows": rows, "notes": notes}
