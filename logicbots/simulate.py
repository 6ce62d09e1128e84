"""``logicbots simulate`` as a library call: set up a run, record it, sum it up.

The CLI only parses arguments and prints; everything a test or a sweep needs
(resolving which netlist each robot group runs, the seed, traces, VCD
capture) lives here.
"""

from __future__ import annotations

import json
import os
from dataclasses import replace
from pathlib import Path
from typing import IO, Callable, Sequence

import numpy as np

from .errors import LogicbotsError
from .export.vcd import write_vcd
from .ir import MOTOR_COMMANDS, Netlist
from .lang import load_netlist
from .run import RunSummary, Simulation, TickRecord
from .world import Scenario, default_scenario, load_scenario


def draw_seed() -> int:
    """A fresh seed from the OS when the user gave none (printed, so reproducible)."""
    return int(np.random.SeedSequence().entropy % (2**32))


def load_population(
    scenario: Scenario, netlist_path: str | os.PathLike | None
) -> list[Netlist]:
    """One netlist per robot group: the group's own, or the command line's.

    A group's ``netlist`` path is relative to the scenario file's folder.
    """
    base = Path(scenario.source).parent if scenario.source not in ("", "<default>") else Path()
    cache: dict[str, Netlist] = {}
    out = []
    for group in scenario.robots:
        if group.netlist is None:
            if netlist_path is None:
                raise LogicbotsError(
                    "a robot group has no netlist: give one on the command line "
                    "or as 'netlist:' in the scenario"
                )
            path = str(netlist_path)
        else:
            path = str(base / group.netlist)
        if path not in cache:
            cache[path] = load_netlist(path)
        out.append(cache[path])
    return out


def prepare(
    netlist_path: str | os.PathLike | None,
    scenario_path: str | os.PathLike | None = None,
    *,
    robots: int | None = None,
    steps: int | None = None,
    seed: int | None = None,
    sensing: str = "fast",
    evaluator: str = "compiled",
    vcd_robot: int | None = None,
) -> tuple[Simulation, int]:
    """Build the simulation a ``simulate`` command line describes; returns it and the seed."""
    scenario = load_scenario(scenario_path) if scenario_path else default_scenario()
    if robots is not None:
        scenario = scenario.with_robots(robots)
    if steps is not None:
        if steps < 0:
            raise LogicbotsError(f"--steps must be >= 0, got {steps}")
        scenario = replace(scenario, steps=steps)
    netlists = load_population(scenario, netlist_path)
    seed = draw_seed() if seed is None else seed
    probes = None
    if vcd_robot is not None:
        if not 0 <= vcd_robot < scenario.n_robots:
            raise LogicbotsError(
                f"--robot {vcd_robot} is out of range: the run has {scenario.n_robots} robots (0..{scenario.n_robots - 1})"
            )
        probes = [vcd_nets(nl) for nl in netlists]
    sim = Simulation(
        scenario,
        netlists,
        np.random.default_rng(seed),
        sensing=sensing,
        evaluator=evaluator,
        probes=probes,
    )
    return sim, seed


def vcd_nets(netlist: Netlist) -> tuple[int, ...]:
    """The nets worth a waveform: every named signal (inputs, wires, registers, outputs)."""
    named = [n for n, name in enumerate(netlist.net_names) if not name.startswith("$")]
    named += [o.net for o in netlist.outputs if o.net not in named]
    return tuple(named)


def driving_behavior(sim: Simulation, record: TickRecord) -> list[str]:
    """Per robot, the highest-priority active behaviour (netlist declaration order
    is the priority order of its behaviours, highest first, when it has a chain)."""
    names = ["-"] * sim.world.n_robots
    for c, probes in zip(sim.controllers, record.probes):
        behaviors = c.netlist.behaviors
        for lane, robot in enumerate(c.robots):
            for k, b in enumerate(behaviors):
                if probes[k, lane]:
                    names[robot] = b.name
                    break
    return names


class TraceWriter:
    """``--trace``: one JSON object a line per tick with every robot's state."""

    def __init__(self, sim: Simulation, out: IO[str]) -> None:
        self.sim = sim
        self.out = out

    def __call__(self, record: TickRecord) -> None:
        sim = self.sim
        snap = sim.world.snapshot()
        robots: list[dict] = [{} for _ in range(sim.world.n_robots)]
        for c, r, b, p in zip(sim.controllers, record.readings, record.bits, record.probes):
            nl = c.netlist
            for lane, robot in enumerate(c.robots):
                robots[robot] = {
                    "id": int(robot),
                    "netlist": nl.name,
                    "sensors": {s.name: round(float(r[k, lane]), 9) for k, s in enumerate(nl.sensors)},
                    "inputs": {i.name: int(b[k, lane]) for k, i in enumerate(nl.inputs)},
                    "active": [beh.name for k, beh in enumerate(nl.behaviors) if p[k, lane]],
                }
        for robot, d in enumerate(robots):
            d["left"] = MOTOR_COMMANDS[int(record.left[robot])]
            d["right"] = MOTOR_COMMANDS[int(record.right[robot])]
            x, y = snap.positions[robot]
            d["pose"] = [round(float(x), 9), round(float(y), 9), round(float(snap.headings[robot]), 9)]
        line = {
            "tick": record.tick,
            "box": [round(v, 9) for v in snap.box_position],
            "robots": robots,
        }
        self.out.write(json.dumps(line, separators=(",", ":")) + "\n")


class VcdRecorder:
    """``--vcd FILE --robot K``: collect one robot's logic signals each tick."""

    def __init__(self, sim: Simulation, robot: int) -> None:
        self.sim = sim
        for k, c in enumerate(sim.controllers):
            hits = np.flatnonzero(c.robots == robot)
            if len(hits):
                self.group, self.lane = k, int(hits[0])
                break
        c = sim.controllers[self.group]
        self.netlist = c.netlist
        nets = vcd_nets(c.netlist)
        self.names = [c.netlist.net_names[n] for n in nets]
        offset = len(c.behavior_nets)
        self.rows = list(range(offset, offset + len(nets)))
        self.values: list[np.ndarray] = []

    def __call__(self, record: TickRecord) -> None:
        group = [i for i, c in enumerate(self.sim.controllers) if len(c.robots)].index(self.group)
        self.values.append(record.probes[group][self.rows, self.lane].astype(np.uint8))

    def write(self, path: str | os.PathLike) -> None:
        values = np.array(self.values, dtype=np.uint8).reshape(len(self.values), len(self.names))
        write_vcd(path, self.names, values, scope=self.netlist.name)


def fan_out(callbacks: Sequence[Callable[[TickRecord], None]]) -> Callable[[TickRecord], None]:
    """One on_tick callback that calls each of ``callbacks`` in turn."""

    def call(record: TickRecord) -> None:
        for cb in callbacks:
            cb(record)

    return call


__all__ = [
    "RunSummary",
    "TraceWriter",
    "VcdRecorder",
    "draw_seed",
    "driving_behavior",
    "fan_out",
    "load_population",
    "prepare",
    "vcd_nets",
]
