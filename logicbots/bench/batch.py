"""The ``batch`` section: trials per second batched against one at a time, and each tick against the physics floor.

Why: the paper's grid (1,320 trials of 5-19 robots) is a sweep of small
worlds, and a small world's tick is mostly per-call overhead; this section
shows, in one run, what batching (``logicbots.batched``) buys and how far
each kind of tick sits above a bare ``space.step`` of the same scene.

* Trials: the same jobs — a slice of the built-in ``paper-tables`` sweep
  (``aln_box_pushing.net``, qualities 32-22, 5-19 robots, an ALN arbiter
  per trial) — run one at a time with ``run_trial`` and together with
  ``run_trials_batched``; the results are compared (they must be equal)
  and the robot-ticks/s give the projected time of the whole grid's
  robot-ticks (10⁷ with base seed 0) on two processes.
* Floor: whole ticks (sense, logic, drive, physics) over a bare
  ``space.step`` of the same bodies and joints, at 5, 1,000 and 10,000
  robots alone, and for 5-robot arenas in a batch of 100.
* Shared Space: two arenas in one pymunk Space (filtered so they never
  touch, at the same coordinates) against the same arenas alone, tick by
  tick: whether one Space can stand in for many without changing a bit.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from ..batched import run_trials_batched
from ..errors import LogicbotsError
from ..experiment import run_trial
from ..resources import resolve_spec
from ..run import Simulation
from ..sweep.spec import load_spec
from ..world.batch import BatchWorld
from ..world.constants import CAT_BOX, CAT_ROBOT, CAT_WALL
from ..world.world import World
from .report import not_run, progress
from .shipped import HEADLINE, shipped_netlist
from .timing import clock, ticks_per_second
from .world import bench_scenario

TITLE = "Batch: trials batched vs one at a time; whole tick vs bare space.step (the physics floor)"
#: The paper's grid in robot-ticks: ``logicbots sweep paper-tables`` with base seed 0 ran 9,999,950.
PAPER_ROBOT_TICKS = 1e7
FLOOR_ROBOTS = (5, 1_000, 10_000)
#: (every k-th job of the paper-tables grid, step limit) of the trial rows, quick and full (full: 330 trials, 1,000 steps).
QUICK_TRIALS, FULL_TRIALS = (60, 100), (4, 1000)
#: Arenas of the shared-Space check: the paper's largest population (9 robots stayed identical for 400 ticks here).
SHARED_ROBOTS = 19


def _jobs(every: int, steps: int) -> list[dict]:
    """Every ``every``-th trial of the built-in paper-tables sweep, with ``steps`` as its limit."""
    spec = load_spec(resolve_spec("paper-tables"))
    return [j.kwargs | {"steps": steps} for j in spec.grid.jobs()[::every]]


def _trial_rows(every: int, steps: int) -> tuple[list[dict], list[str]]:
    jobs = _jobs(every, steps)
    progress(f"batch: {len(jobs)} trials one at a time")
    t0 = clock()
    alone = [run_trial(**j) for j in jobs]
    t_alone = clock() - t0
    progress(f"batch: the same {len(jobs)} trials batched")
    t0 = clock()
    batched = dict(run_trials_batched(jobs))
    t_batched = clock() - t0
    same = all(batched[k] == r for k, r in enumerate(alone))
    robot_ticks = sum(r["robots"] * r["steps"] for r in alone)
    rows = []
    for how, seconds in (("one at a time", t_alone), ("batched", t_batched)):
        rate = robot_ticks / seconds
        rows.append({
            "trials": how,
            "trials_per_s": round(len(jobs) / seconds, 2),
            "robot_ticks_per_s": round(rate),
            "us_per_robot_tick": round(1e6 / rate, 2),
            "paper_grid_s_on_2_cores": round(PAPER_ROBOT_TICKS / rate / 2, 1),
        })
    notes = [
        f"{len(jobs)} trials of the paper-tables sweep (every {every}th: aln_box_pushing.net, an ALN arbiter "
        f"per trial, qualities 32-22, 5-19 robots), step limit {steps}; "
        f"{robot_ticks:,} robot-ticks; batched is {t_alone / t_batched:.1f}x one at a time",
        f"batched results equal one-at-a-time results, trial for trial: {'yes' if same else 'NO'}",
        f"paper grid projection: {PAPER_ROBOT_TICKS:.0e} robot-ticks at each rate on two processes "
        "(CPU time; a loaded machine's wall time is longer)",
    ]
    return rows, notes


def _floor_row(label: str, robots: int, tick, step, min_time: float, max_ticks: int) -> dict:
    whole = ticks_per_second(tick, min_time, max_ticks)
    bare = ticks_per_second(step, min_time, max_ticks)
    return {"tick": label, "robots": robots, "whole_ticks_per_s": round(whole, 1),
            "bare_steps_per_s": round(bare, 1), "whole_over_floor": round(bare / whole, 2)}


def _floor_rows(quick: bool) -> list[dict]:
    netlist = shipped_netlist(HEADLINE)
    min_time = 0.3 if quick else 1.5
    rows = []
    for n in FLOOR_ROBOTS:
        progress(f"batch: floor at {n} robots")
        sim = Simulation(bench_scenario(n), [netlist], np.random.default_rng(1))
        for _ in range(3):
            sim.tick()
        space, dt = sim.world.space, sim.world.dt
        rows.append(_floor_row("alone", n, sim.tick, lambda: space.step(dt), min_time, 50 if n >= 10_000 else 100_000))
    progress("batch: floor of 100 five-robot arenas")
    scenario = bench_scenario(5)
    worlds = [World(scenario, np.random.default_rng(k)) for k in range(100)]
    batch = BatchWorld(worlds, [np.zeros(5, np.int64)] * len(worlds))
    sim = Simulation(scenario, [netlist], None, world=batch)
    for _ in range(3):
        sim.tick()
    spaces = [w.space for w in worlds]

    def bare() -> None:
        for s in spaces:
            s.step(scenario.physics.dt)

    rows.append(_floor_row("batch of 100 x 5", 500, sim.tick, bare, min_time, 100_000))
    return rows


def _shared(world: World, space: pymunk.Space, arena: int) -> None:
    """Move ``world``'s walls, box, robots and joints into ``space`` in ``World``'s insertion order, filtered to arena ``arena``.

    Categories and masks move up three bits per arena, so no shape of one
    arena collides with another's; robot groups stay as they are.
    """
    shift = 3 * arena
    old = world.space
    joints = list(old.constraints)  # insertion order: the box's two, then each robot's two
    for c in joints:
        old.remove(c)
    for sh in list(old.shapes):
        old.remove(sh)
    for b in list(old.bodies):
        old.remove(b)

    def moved(shape: pymunk.Shape) -> pymunk.Shape:
        f = shape.filter
        shape.filter = pymunk.ShapeFilter(group=f.group, categories=(f.categories & 7) << shift, mask=(f.mask & 7) << shift)
        return shape

    walls = []
    for wall in world.walls:
        copy = pymunk.Poly(space.static_body, wall.get_vertices())
        copy.friction, copy.filter = wall.friction, wall.filter
        walls.append(moved(copy))
    space.add(*walls)
    space.add(world.box, moved(world.box_shape))
    space.add(*joints[:2])
    for body, shape in zip(world.robots, world.robot_shapes):
        space.add(body, moved(shape))
    for k, ctrl in enumerate(world.controls):
        space.add(ctrl, *joints[2 + 2 * k: 4 + 2 * k])
    world.space = space


def shared_space_check(ticks: int = 400, robots: int = 19) -> dict:
    """Two arenas stepped in one Space against the same two alone: the first tick a body's state differs, if any."""
    scenario = bench_scenario(robots)
    alone = [World(scenario, np.random.default_rng(s)) for s in (1, 2)]
    joined = [World(scenario, np.random.default_rng(s)) for s in (1, 2)]
    space = pymunk.Space()
    for attr in ("iterations", "sleep_time_threshold", "collision_slop", "gravity", "threads"):
        setattr(space, attr, getattr(joined[0].space, attr))
    for k, w in enumerate(joined):
        _shared(w, space, k)
    drive = np.random.default_rng(7)
    if CAT_ROBOT | CAT_BOX | CAT_WALL >= 8:
        raise RuntimeError("the world's collision categories no longer fit three bits per arena")
    for tick in range(1, ticks + 1):
        speeds = drive.choice([0.0, 0.1, 0.2, -0.1], size=(2, 2, robots))
        for k in range(2):
            for w in (alone[k], joined[k]):
                for c, body, (l, r) in zip(w.controls, w.robots, speeds[k].T):
                    v = (l + r) / 2 / w.dt
                    c.velocity = (v * math.cos(body.angle), v * math.sin(body.angle))
                    c.angular_velocity = (r - l) / w.scenario.robot.axle / w.dt
        for w in alone:
            w.space.step(w.dt)
        space.step(joined[0].dt)
        for k in range(2):
            a = [tuple(b.position) + (b.angle,) + tuple(b.velocity) for b in [alone[k].box, *alone[k].robots]]
            j = [tuple(b.position) + (b.angle,) + tuple(b.velocity) for b in [joined[k].box, *joined[k].robots]]
            if a != j:
                return {"identical": False, "first_difference_tick": tick, "arena": k, "ticks": ticks}
    return {"identical": True, "first_difference_tick": None, "arena": None, "ticks": ticks}


def batch_section(quick: bool) -> dict:
    """Trials/s batched vs alone, the tick over the physics floor, and the shared-Space bit check."""
    try:
        shipped_netlist(HEADLINE)
    except LogicbotsError as err:
        return {"title": TITLE, "rows": [], "notes": [], "not_run": [not_run(f"every row: needs netlists/{HEADLINE}.net", err.render())]}
    every, steps = QUICK_TRIALS if quick else FULL_TRIALS
    trial_rows, notes = _trial_rows(every, steps)
    floor = _floor_rows(quick)
    progress("batch: two arenas in one pymunk Space against the same two alone")
    shared = shared_space_check(robots=SHARED_ROBOTS)
    notes += [f"floor: {r['tick']}, {r['robots']:,} robots: {r['whole_ticks_per_s']:,} whole ticks/s, "
              f"{r['bare_steps_per_s']:,} bare space.steps/s: a whole tick costs {r['whole_over_floor']}x the floor"
              for r in floor]
    notes.append(
        "one shared pymunk Space (arenas filtered apart, same coordinates) vs each arena alone: "
        + ("bit-identical" if shared["identical"] else
           f"differs from tick {shared['first_difference_tick']} (arena {shared['arena']}): so a batch keeps a Space per arena")
        + f" ({shared['ticks']} ticks of two {SHARED_ROBOTS}-robot arenas checked)")
    return {"title": TITLE, "rows": trial_rows, "notes": notes, "not_run": [], "floor": floor, "shared_space": shared}
