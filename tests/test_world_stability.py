"""Stability: 1,000 robots for 20,000 ticks — no NaN, nobody through a wall or the box."""

from __future__ import annotations

import math

import numpy as np
import pytest

from logicbots.ir import SensorSpec
from logicbots.world import World, parse_scenario

SENSORS = (
    SensorSpec("ir_l", "infrared", 20, 30, 1.5),
    SensorSpec("ir_r", "infrared", -20, 30, 1.5),
)


#: Deepest overlap allowed, diameters: a crowd's push may sink a rim a little
#: into a wall, the box or a neighbour, but never a robot's centre through one.
SINK = 0.25


def penetration(world: World) -> tuple[float, float, float]:
    """Deepest overlap into a wall, the box and another robot, diameters."""
    p = world.positions
    size = world.scenario.arena.size
    assert np.isfinite(p).all() and np.isfinite(world.headings).all() and np.isfinite(world.velocities).all()
    assert np.isfinite(world.box_position).all()
    wall = float(max(0.5 - p.min(), p.max() - (size - 0.5), 0.0))
    c, s = math.cos(world.box_angle), math.sin(world.box_angle)
    d = p - world.box_position
    lx, ly = np.abs(c * d[:, 0] + s * d[:, 1]), np.abs(-s * d[:, 0] + c * d[:, 1])
    half = world.scenario.box.size / 2
    inside = (lx < half) & (ly < half)
    assert not inside.any(), "a robot's centre is inside the box"
    gap = np.hypot(np.maximum(lx - half, 0), np.maximum(ly - half, 0))
    box = float(max(0.5 - gap.min(), 0.0))
    order = np.argsort(p[:, 0])
    q = p[order]
    robot = 0.0
    for k in range(1, 4):  # neighbours in x order catch the closest pairs cheaply
        dd = np.hypot(*(q[k:] - q[:-k]).T)
        robot = max(robot, float(max(1.0 - dd.min(), 0.0)))
    return wall, box, robot


def run(n: int, ticks: int, size: float, seed: int = 0) -> tuple[World, np.ndarray]:
    """Robots steer at the box (a crowd presses on it, the walls and each other); now and then one backs off."""
    scenario = parse_scenario(
        f"arena: {{size: {size}, edges: walls}}\nrobots: {n}\nstop: {{box_displacement: 1000}}\n"
    )
    world = World(scenario, np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    deepest = np.zeros(3)
    fast, rev = world.speeds.fast, world.speeds.reverse
    for t in range(ticks):
        r = world.sense(SENSORS)
        to_box = world.box_position - world.positions
        off = np.angle(np.exp(1j * (np.arctan2(to_box[:, 1], to_box[:, 0]) - world.headings)))
        left = np.where(off > 0.2, 0.0, fast)  # box to the left: turn left
        right = np.where(off < -0.2, 0.0, fast)
        blocked = (r[0] > 0.9) & (r[1] > 0.9)
        left = np.where(blocked, 0.0, left)
        jam = rng.random(n) < 0.02
        left = np.where(jam, rev, left)
        right = np.where(jam, fast, right)
        world.drive(left, right)
        world.step()
        if t % 50 == 0:
            deepest = np.maximum(deepest, penetration(world))
    deepest = np.maximum(deepest, penetration(world))
    return world, deepest


def test_crowd_short():
    w, deepest = run(200, 600, 40.0)
    assert w.collisions > 200
    assert (deepest < SINK).all(), deepest


@pytest.mark.slow
def test_1000_robots_20000_ticks():
    w, deepest = run(1000, 20_000, 80.0)
    assert w.tick == 20_000 and w.collisions > 1000
    assert (deepest < SINK).all(), deepest
