"""Lane sensing (``logicbots.world.lanes``): many arenas in one pass read what each reads alone, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from logicbots.ir import SensorSpec
from logicbots.world import World, parse_scenario
from logicbots.world.lanes import Arena, Lanes, sense_lanes
from logicbots.world.scalar import sense_scalar
from logicbots.world.sensing import Plan

KINDS = ["infrared", "sonar", "robot", "acoustic", "light", "switch", "motion"]


def random_specs(rng: np.random.Generator, n: int) -> list[SensorSpec]:
    out = []
    for k in range(n):
        fov = float(rng.choice([360.0, rng.uniform(1, 359), rng.uniform(5, 90)]))
        out.append(SensorSpec(f"s{k}", KINDS[k % len(KINDS)], float(rng.uniform(-180, 180)), fov,
                              float(rng.uniform(0.3, 6))))
    # Shared cones (a long and a short photocell on one axis), the paper's back switch, a 0-degree axis.
    out += [SensorSpec("la", "light", 25, 30, 6), SensorSpec("lb", "light", 25, 30, 0.5),
            SensorSpec("ir", "infrared", 25, 30, 1), SensorSpec("back", "switch", 180, 90, 1),
            SensorSpec("ahead", "robot", 0, 40, 3)]
    return out


def arena_world(rng: np.random.Generator, case: int) -> World:
    n = int(rng.integers(1, 16))
    scenario = parse_scenario(
        f"arena: {{size: {rng.uniform(6, 14):.3f}}}\nrobots: {n}\n"
        f"ambient: {{variation: {0.1 if case % 3 else 0}}}\n"
        f"box: {{size: {rng.uniform(1, 4):.3f}, angle: {rng.uniform(0, 90):.2f}}}\n"
    )
    return World(scenario, np.random.default_rng(case))


@pytest.mark.parametrize("case", range(4))
def test_lanes_equal_the_scalar_kernel_bit_for_bit(case):
    rng = np.random.default_rng(300 + case)
    worlds = [arena_world(rng, 10 * case + k) for k in range(7)]
    plan = Plan.of(random_specs(rng, 14))
    nonzero = 0
    for tick in range(25):
        idx = [np.arange(w.n_robots) if tick % 2 else np.sort(rng.permutation(w.n_robots)[: max(1, w.n_robots // 2)])
               for w in worlds]
        got = sense_lanes(plan, [Arena(w.truth(), w.ambient, i) for w, i in zip(worlds, idx)])
        for w, i, g in zip(worlds, idx, got):
            want = sense_scalar(plan, w.truth(), w.ambient, i)
            assert g.shape == want.shape
            bad = np.argwhere(g.view(np.int64) != want.view(np.int64))
            assert not len(bad), (tick, [(plan.specs[r].name, plan.specs[r].kind, g[r, c], want[r, c]) for r, c in bad[:5]])
            nonzero += int(np.count_nonzero(want))
        for w in worlds:
            speeds = rng.choice([0.0, 0.05, 0.1, -0.05], size=(2, w.n_robots))
            w.drive(speeds[0], speeds[1])
            w.step()
    assert nonzero > 25 * 7 * 20  # the scenes are not empty


def test_an_arena_with_no_queries_or_one_robot():
    rng = np.random.default_rng(5)
    worlds = [arena_world(rng, k) for k in range(3)]
    lone = World(parse_scenario("robots: 1\n"), np.random.default_rng(1))
    plan = Plan.of(random_specs(rng, 7))
    arenas = [Arena(worlds[0].truth(), worlds[0].ambient, np.zeros(0, np.int64)),
              Arena(lone.truth(), lone.ambient, np.arange(1)),
              Arena(worlds[1].truth(), worlds[1].ambient, np.arange(worlds[1].n_robots))]
    got = sense_lanes(plan, arenas)
    assert got[0].shape == (len(plan.specs), 0)
    for a, g in zip(arenas[1:], got[1:]):
        assert np.array_equal(g, sense_scalar(plan, a.truth, a.ambient, a.idx))


def test_one_layout_over_ticks_with_still_and_turning_robots():
    """A layout kept across ticks (as a batch keeps it) reads what each arena reads alone, every tick.

    Lanes reuses the cosines of robots whose heading did not change since its last pass: here
    some robots stand still, some drive straight, some turn, and the scenes change under it.
    """
    rng = np.random.default_rng(77)
    worlds = [arena_world(rng, 40 + k) for k in range(5)]
    plan = Plan.of(random_specs(rng, 14))
    lanes = Lanes([Arena(w.truth(), w.ambient, np.arange(w.n_robots)) for w in worlds])
    for tick in range(30):
        got = lanes.sense(plan, [w.truth() for w in worlds])
        for w, g in zip(worlds, got):
            want = sense_scalar(plan, w.truth(), w.ambient, np.arange(w.n_robots))
            assert np.array_equal(g.view(np.int64), want.view(np.int64)), tick
        for w in worlds:
            left = rng.choice([0.0, 0.05, 0.1], size=w.n_robots)
            right = np.where(rng.random(w.n_robots) < 0.5, left, rng.choice([0.0, 0.05, -0.05], size=w.n_robots))
            w.drive(left, right)
            w.step()
