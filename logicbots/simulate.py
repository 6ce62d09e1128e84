"""``logicbots simulate`` as a library call: set up a run, record it, sum it up.

The CLI only parses arguments and prints; everything a test or a sweep needs
(resolving which netlist each robot group runs, the seed, traces, VCD
capture) lives here.
"""

from __future__ import annotations

import json
import os
from dataclasses import replace
from typing import IO, Callable, Mapping, Sequence

import numpy as np

from .errors import LogicbotsError
from .export.vcd import format_vcd, timescale
from .ir import MOTOR_COMMANDS, Netlist, Op
from .lang import load_netlist
from .pal.inloop import load_chips
from .run import LogicFactory, RunSummary, Simulation, TickRecord
from .world import Scenario
from .world.overrides import Override, scenario_with
from .world.scenario import MAX_STEPS, check_sensor_overrides


def draw_seed() -> int:
    """A fresh seed from the OS when the user gave none (printed, so reproducible)."""
    return int(np.random.SeedSequence().entropy % (2**32))


def load_population(
    scenario: Scenario,
    netlist_path: str | os.PathLike | None,
    parts: Mapping[str, str] | None = None,
    switches: Mapping[str, int] | None = None,
) -> list[Netlist]:
    """One netlist per robot group: the group's own, or the command line's.

    ``load_scenario`` has already resolved a group's ``netlist:`` against the
    scenario file's folder; each file is read once however many groups name it.
    A ``sensors:`` override naming no sensor of these netlists is refused.
    ``parts``: part name -> the file its ``part`` line reads instead (a
    sweep's arbiter of one quality, ``logicbots.sweep.arbiters``).
    ``switches``: constant wire -> 0 or 1, set on the command line's netlist
    (an experiment's variant, ``logicbots.lang.switches``); refused when no
    group runs that netlist, as they would then set nothing.
    """
    if switches and all(g.netlist is not None for g in scenario.robots):
        raise LogicbotsError(
            f"{scenario.source}: switches {' '.join(f'{k}={v}' for k, v in switches.items())} are set on the "
            "command line's netlist, but every robot group names its own 'netlist:'")
    cache: dict[tuple, Netlist] = {}
    out = []
    for k, group in enumerate(scenario.robots):
        setting: Mapping[str, int] = {}
        if group.netlist is not None:
            path = group.netlist
            if not os.path.isfile(path):
                # Name the scenario key, not just the file: the path was resolved
                # against the scenario's folder, which the user may not expect.
                raise LogicbotsError(
                    f"{scenario.source}: robots[{k}].netlist: no such file '{path}' "
                    "(a relative path is read from the scenario file's folder)"
                )
        elif netlist_path is not None:
            path = os.fspath(netlist_path)
            setting = switches or {}
        else:
            raise LogicbotsError(
                "a robot group has no netlist: give one on the command line "
                "or as 'netlist:' in the scenario"
            )
        key = (path, tuple(setting.items()))
        if key not in cache:
            cache[key] = load_netlist(path, parts=parts, switches=setting)
        out.append(cache[key])
    check_sensor_overrides(scenario, (s.name for nl in out for s in nl.sensors))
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
    chips: Sequence[str | os.PathLike] = (),
    overrides: Sequence[Override] = (),
) -> tuple[Simulation, int]:
    """Build the simulation a ``simulate`` command line describes; returns it and the seed.

    ``chips`` (``--chip``): the robots' logic comes from these fuse maps
    (:func:`chip_logic`) instead of ``evaluator``.  ``overrides`` (``--set``):
    scenario values by key path, checked as the file's own keys are
    (:mod:`logicbots.world.overrides`), before ``robots`` and ``steps``.
    """
    scenario = scenario_with(scenario_path or None, overrides)
    if robots is not None:
        scenario = scenario.with_robots(robots)
    if scenario.n_robots == 0:
        raise LogicbotsError("the run has no robots: give --robots N (N >= 1) or a robot count in the scenario")
    if steps is not None:
        if not 0 <= steps <= MAX_STEPS:
            raise LogicbotsError(f"--steps must be from 0 to {MAX_STEPS:,}, got {steps}")
        scenario = replace(scenario, steps=steps)
    if seed is not None and seed < 0:
        raise LogicbotsError(f"--seed must be >= 0, got {seed}")
    if vcd_robot is not None and not 0 <= vcd_robot < scenario.n_robots:
        raise LogicbotsError(
            f"--robot {vcd_robot} is out of range: the run has {scenario.n_robots} robots (0..{scenario.n_robots - 1})"
        )
    netlists = load_population(scenario, netlist_path)
    logic = chip_logic(chips, netlists) if chips else evaluator  # every chip checked before the run
    seed = draw_seed() if seed is None else seed
    probes = None if vcd_robot is None else [vcd_nets(nl) for nl in netlists]
    sim = Simulation(
        scenario,
        netlists,
        np.random.default_rng(seed),
        sensing=sensing,
        evaluator=logic,
        probes=probes,
    )
    return sim, seed


def chip_logic(chips: Sequence[str | os.PathLike], netlists: Sequence[Netlist]) -> LogicFactory:
    """The logic of ``--chip``: the fuse maps, resolved against the one netlist every robot group runs.

    A chip is made for one netlist, so a population mixing netlists is
    refused (which groups would carry it is not said).
    """
    distinct = list({id(nl): nl for nl in netlists}.values())
    if len(distinct) != 1:
        names = ", ".join(nl.name for nl in distinct)
        raise LogicbotsError(f"--chip needs every robot group to run one netlist; this population runs {names}")
    return load_chips(chips, distinct[0]).logic


def vcd_nets(netlist: Netlist) -> tuple[int, ...]:
    """The nets worth a waveform: every named signal (inputs, wires, registers, outputs)."""
    named = [n for n, name in enumerate(netlist.net_names) if not name.startswith("$")]
    named += [o.net for o in netlist.outputs if o.net not in named]
    return tuple(named)


def driving_behavior(sim: Simulation, record: TickRecord) -> list[str]:
    """Per robot, the behaviour whose bits drive its wheel motors this tick ("-": none).

    Follows the arbitration the netlist declares (``Netlist.arbiters``) from
    the arbiter feeding the motors (:func:`motor_sources`) down to one
    behaviour: in a suppressor the first active member wins, and the last one
    when no other is active, whatever its own ``active``; a member that is
    itself a suppressor or inhibitor is followed in turn; an inhibitor whose
    signal is 1 passes no behaviour ("-": its bits are all 0).  With no
    arbiter feeding the motors, a lone behaviour feeding them drives; of
    several, the first active in declaration order (the netlist does not say).
    """
    names = ["-"] * sim.world.n_robots
    for c, probes in zip(sim.controllers, record.probes):
        if not len(c.robots):
            continue
        rows = {net: k for k, net in enumerate(c.probe_nets)}
        winner = _winners(c.netlist, lambda net: probes[rows[net]], len(c.robots))
        for lane, robot in enumerate(c.robots):
            if winner[lane] >= 0:
                names[robot] = c.netlist.behaviors[winner[lane]].name
    return names


def motor_sources(netlist: Netlist) -> tuple[str, ...]:
    """Who feeds the wheel motors: the outermost arbiter, or else the behaviours.

    Walks the motor bits' fan-in within one tick (not back through
    registers).  If suppressors or inhibitors feed the motors, the answer is
    the one that no other of them contains (the last declared, if several
    do); otherwise it is every behaviour whose bits feed the motors, in
    declaration order.
    """
    out_net = {o.name: o.net for o in netlist.outputs}
    todo = [out_net[bit] for a in netlist.actuators if a.kind == "motor" for bit in a.bits]
    cone: set[int] = set()
    while todo:
        net = todo.pop()
        if net not in cone:
            cone.add(net)
            if netlist.cells[net].op is not Op.DFF:
                todo.extend(netlist.cells[net].args)
    feeding = [a for a in netlist.arbiters if any(n in cone for _, n in a.outputs)]
    inner = {m for a in feeding for m in a.members}
    tops = [a.name for a in feeding if a.name not in inner]
    if tops:
        return (tops[-1],)
    return tuple(b.name for b in netlist.behaviors if any(n in cone for _, n in b.outputs))


def _winners(netlist: Netlist, value: Callable[[int], np.ndarray], lanes: int) -> np.ndarray:
    """Per lane, the index in ``netlist.behaviors`` of the behaviour driving the motors (-1: none).

    ``value(net)`` is that net's bit in every lane this tick.
    """
    behaviors = {b.name: k for k, b in enumerate(netlist.behaviors)}
    arbiters = {a.name: a for a in netlist.arbiters}

    def active(name: str) -> np.ndarray:
        if name in behaviors:
            return value(netlist.behaviors[behaviors[name]].active)
        return value(arbiters[name].active)

    def resolve(name: str) -> np.ndarray:
        if name in behaviors:
            return np.full(lanes, behaviors[name])
        a = arbiters[name]
        if a.kind == "inhibit":
            return np.where(value(a.signal), -1, resolve(a.members[0]))
        won = resolve(a.members[-1])
        for m in reversed(a.members[:-1]):
            won = np.where(active(m), resolve(m), won)
        return won

    sources = motor_sources(netlist)
    if len(sources) == 1:
        return resolve(sources[0])
    won = np.full(lanes, -1)
    for name in reversed(sources):
        won = np.where(active(name), behaviors[name], won)
    return won


class TraceWriter:
    """``--trace``: one JSON object a line per tick with every robot's state.

    A line for tick ``t`` holds what each robot sensed at ``t`` (analog
    readings, thresholded input bits, active behaviours), the motor commands
    it chose, and the poses (x, y, heading in radians) and box centre those
    commands led to at the end of the tick.  Floats are rounded to 9 digits so
    the text is a stable fingerprint of a run.
    """

    def __init__(self, sim: Simulation, out: IO[str]) -> None:
        self.sim = sim
        self.out = out

    def __call__(self, record: TickRecord) -> None:
        world = self.sim.world
        robots: list[dict] = [{} for _ in range(world.n_robots)]
        for c, r, b, p in zip(self.sim.controllers, record.readings, record.bits, record.probes):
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
            x, y = world.positions[robot]
            d["pose"] = [round(float(x), 9), round(float(y), 9), round(float(world.headings[robot]), 9)]
        line = {
            "tick": record.tick,
            "box": [round(float(v), 9) for v in world.box_position],
            "robots": robots,
        }
        self.out.write(json.dumps(line, separators=(",", ":")) + "\n")


class VcdRecorder:
    """``--vcd FILE --robot K``: one robot's named logic signals, tick by tick.

    The simulation must probe ``vcd_nets`` of every netlist (``prepare`` does
    when given ``vcd_robot``).
    """

    def __init__(self, sim: Simulation, robot: int) -> None:
        if not 0 <= robot < sim.world.n_robots:
            raise LogicbotsError(f"--robot {robot} is out of range: the run has {sim.world.n_robots} robots")
        self.sim = sim
        self.group = int(sim.world.robot_groups[robot])
        c = sim.controllers[self.group]
        self.lane = int(np.flatnonzero(c.robots == robot)[0])
        self.netlist = c.netlist
        try:
            timescale(sim.world.dt)  # refused before the run, not after it
        except ValueError as err:
            raise LogicbotsError(f"--vcd: {err}") from None
        nets = vcd_nets(c.netlist)
        row = {net: k for k, net in enumerate(c.probe_nets)}
        missing = [n for n in nets if n not in row]
        if missing:
            raise ValueError("the simulation does not probe the VCD nets: prepare it with vcd_robot")
        self.names = [c.netlist.net_names[n] for n in nets]
        self.rows = np.array([row[n] for n in nets], dtype=np.intp)
        self.values: list[np.ndarray] = []

    def __call__(self, record: TickRecord) -> None:
        self.values.append(record.probes[self.group][self.rows, self.lane].astype(np.uint8))

    def text(self) -> str:
        """The VCD file, each tick ``world.dt`` seconds after the last (``export.vcd.timescale``)."""
        values = np.array(self.values, dtype=np.uint8).reshape(len(self.values), len(self.names))
        return format_vcd(self.names, values, self.sim.world.dt, scope=self.netlist.name)


def fan_out(callbacks: Sequence[Callable[[TickRecord], None]]) -> Callable[[TickRecord], None]:
    """One on_tick callback that calls each of ``callbacks`` in turn."""

    def call(record: TickRecord) -> None:
        for cb in callbacks:
            cb(record)

    return call


__all__ = [
    "RunSummary",
    "TraceWriter",
    "chip_logic",
    "VcdRecorder",
    "draw_seed",
    "driving_behavior",
    "fan_out",
    "load_population",
    "motor_sources",
    "prepare",
    "vcd_nets",
]
