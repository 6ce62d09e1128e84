"""The tick loop: the one place a world and netlists meet.

The world (``logicbots.world``) knows nothing of netlists and the evaluator
(``logicbots.sim``) nothing of pymunk.  Each tick this module hands plain
numpy arrays between them::

    readings = world.sense(sensors)          # analog, (n_sensors, n)
    bits     = thresholders(readings)        # the InputSpecs, (n_inputs, n)
    rand     = random_bits(nl, world, idx)   # each robot's seeded Generator
    outputs  = evaluator.step(bits, rand)    # motor bits, behaviour probes
    world.drive(decode(left), decode(right)) # motor codes -> wheel speeds
    world.step()

A population may mix netlists: every scenario robot group is a
:class:`Controller` — one :class:`Logic` stepping all that group's robots
as lanes.  The logic is one of three implementations behind that one
interface, each its own class: :class:`CompiledLogic` (the compiled
evaluator, the default), :class:`InterpretedLogic` (the reference
interpreter robot by robot: the naive baseline of ``logicbots bench``) and
``logicbots.pal.inloop.ChipLogic`` (the fuse maps of ``simulate --chip``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Collection, Mapping, Protocol, Sequence

import numpy as np

from .errors import NetlistError
from .ir import Netlist
from .sim.compiled import Evaluator, draw_random_bits, draw_random_bits_runs
from .sim.interpreter import Interpreter
from .world import Scenario, World


@dataclass(frozen=True)
class Thresholders:
    """Every InputSpec of a netlist as arrays: ``bit = reading[sensor] <cmp> threshold``.

    ``r < t`` is exactly ``-r > -t`` (negation is exact), so both comparisons
    are one: ``sign * r > sign * t``, with ``sign`` +1 for '>' and -1 for '<'.
    Input pins named ``held`` have no sensor: their rows come from
    :class:`Controller`'s held values; ``rows`` are the sensor-driven ones.
    """

    sensor: np.ndarray  # (n_sensed,) row of each sensed input's sensor in netlist.sensors
    sign: np.ndarray  # (n_sensed, 1)
    signed_threshold: np.ndarray  # (n_sensed, 1) sign * threshold
    #: rows of netlist.inputs the sensors drive (None: every row)
    rows: np.ndarray | None = None

    @classmethod
    def of(cls, netlist: Netlist, held: Collection[str] = ()) -> "Thresholders":
        """The netlist's InputSpecs, each pointed at its sensor's row in ``netlist.sensors``.

        An input pin (``input NAME``) has no sensor, so nothing in a world can
        drive it: such a netlist is refused here, before any tick, unless the
        pin is ``held`` (a value per robot for the whole run, e.g. a ROM's).
        """
        pins = [i.name for i in netlist.inputs if i.is_pin and i.name not in held]
        if pins:
            first = next(i for i in netlist.inputs if i.is_pin and i.name not in held)
            raise NetlistError(
                f"robot '{netlist.name}' has {len(pins)} input pin(s) no sensor drives "
                f"({', '.join(pins)}): it is a part (e.g. an arbiter), not a controller the "
                "world can run; use it inside a controller that drives those inputs",
                first.loc,
            )
        sensed = [k for k, i in enumerate(netlist.inputs) if not i.is_pin]
        specs = [netlist.inputs[k] for k in sensed]
        row = {s.name: k for k, s in enumerate(netlist.sensors)}
        sensor = np.array([row[i.sensor] for i in specs], dtype=np.intp)
        sign = np.array([[1.0 if i.compare == ">" else -1.0] for i in specs]).reshape(-1, 1)
        threshold = np.array([[i.threshold] for i in specs], dtype=np.float64).reshape(-1, 1)
        rows = None if len(sensed) == len(netlist.inputs) else np.array(sensed, dtype=np.intp)
        return cls(sensor, sign, sign * threshold, rows)

    def __call__(self, readings: np.ndarray) -> np.ndarray:
        """Bits ``(n_sensed, n)`` of the sensed inputs (every input, when none is held) from readings ``(n_sensors, n)``."""
        return readings[self.sensor] * self.sign > self.signed_threshold


def motor_bits(netlist: Netlist, side: str) -> tuple[int, int] | None:
    """Output rows (msb, lsb) of the two-bit wheel motor on ``side``, if declared."""
    for act in netlist.actuators:
        if act.kind == "motor" and act.side == side:  # two bits: ir.check_io
            names = [o.name for o in netlist.outputs]
            return names.index(act.bits[0]), names.index(act.bits[1])
    return None


class Logic(Protocol):
    """What the tick loop asks of a robot group's logic, whatever computes it.

    ``step`` takes this tick's input bits ``(n_inputs, n)`` and random bits
    ``(n_rand, n)`` (lane ``k`` is the group's ``k``-th robot), returns the
    outputs ``(n_outputs, n)`` in ``netlist.outputs`` order and the probes
    ``(n_probes, n)``, and advances the registers by one clock.
    """

    def step(self, bits: np.ndarray, rand: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


#: Makes a group's logic: ``(netlist, lanes, probe nets) -> Logic``.
LogicFactory = Callable[[Netlist, int, tuple[int, ...]], Logic]


class CompiledLogic:
    """The compiled evaluator: every robot of the group a lane of one bit-packed evaluation."""

    def __init__(self, netlist: Netlist, lanes: int, probes: tuple[int, ...]) -> None:
        self._evaluator = Evaluator(netlist, max(lanes, 1), probes=probes)

    def step(self, bits: np.ndarray, rand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        res = self._evaluator.step(bits, rand)
        return res.outputs, res.probes


class InterpretedLogic:
    """The reference interpreter, one robot at a time (the bench's naive baseline)."""

    def __init__(self, netlist: Netlist, lanes: int, probes: tuple[int, ...]) -> None:
        self._n_outputs = len(netlist.outputs)
        self._probes = probes
        self._robots = [Interpreter(netlist) for _ in range(lanes)]

    def step(self, bits: np.ndarray, rand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        outs = np.zeros((self._n_outputs, len(self._robots)), dtype=bool)
        probes = np.zeros((len(self._probes), len(self._robots)), dtype=bool)
        for k, robot in enumerate(self._robots):
            outs[:, k] = robot.step(bits[:, k], rand[:, k])
            probes[:, k] = [robot.values[n] for n in self._probes]
        return outs, probes


#: The netlist evaluators by the name ``Simulation(evaluator=...)`` takes.
EVALUATORS: dict[str, LogicFactory] = {"compiled": CompiledLogic, "interpreter": InterpretedLogic}


class Controller:
    """One netlist driving a group of robots, through a :class:`Logic` that holds the register state.

    ``robots`` are the world's indices of the group's robots; robot
    ``robots[k]`` is lane ``k`` of every array this controller takes and gives.
    ``evaluator`` names one of :data:`EVALUATORS` or is a :data:`LogicFactory`
    (``simulate --chip`` passes the fuse maps' one).
    The probes are every behaviour's ``active`` net, then ``probes``, then
    ``arbiter_nets`` (each suppressor's and inhibitor's ``active`` net and
    each inhibiting signal: what ``simulate.driving_behavior`` follows).
    ``held``: input pin name -> its bit for each of ``robots``, held for the
    whole run (an arbiter ROM's table, :mod:`logicbots.aln.rom`).
    """

    def __init__(
        self,
        netlist: Netlist,
        robots: np.ndarray,
        evaluator: str | LogicFactory = "compiled",
        probes: Sequence[int] = (),
        held: Mapping[str, np.ndarray] | None = None,
    ) -> None:
        self.netlist = netlist
        self.robots = robots
        held = held or {}
        self.thresholders = Thresholders.of(netlist, held)
        self._bits: np.ndarray | None = None  # every input row, the held ones filled once
        if held:
            self._bits = np.zeros((len(netlist.inputs), len(robots)), dtype=bool)
            for k, spec in enumerate(netlist.inputs):
                if spec.name in held:
                    self._bits[k] = np.asarray(held[spec.name], dtype=bool).reshape(len(robots))
        self.left = motor_bits(netlist, "left")
        self.right = motor_bits(netlist, "right")
        # Row w of this matrix weighs wheel w's (msb, lsb) outputs by (2, 1); a missing motor's row is 0.
        self._motor_weights = np.zeros((2, len(netlist.outputs)), dtype=np.int64)
        for w, rows in enumerate((self.left, self.right)):
            if rows is not None:
                self._motor_weights[w, rows[0]] += 2
                self._motor_weights[w, rows[1]] += 1
        self.behavior_nets = tuple(b.active for b in netlist.behaviors)
        self.arbiter_nets = tuple(dict.fromkeys(
            n for a in netlist.arbiters for n in (a.active, a.signal) if n is not None
        ))
        self.probe_nets = self.behavior_nets + tuple(probes) + self.arbiter_nets
        if isinstance(evaluator, str):
            if evaluator not in EVALUATORS:
                raise ValueError(f"evaluator must be one of {', '.join(EVALUATORS)}, got {evaluator!r}")
            evaluator = EVALUATORS[evaluator]
        self.logic: Logic = evaluator(netlist, len(robots), self.probe_nets)

    def input_bits(self, readings: np.ndarray) -> np.ndarray:
        """This tick's input bits ``(n_inputs, n)``: the thresholders' over the held pins' values."""
        sensed = self.thresholders(readings)
        if self._bits is None:
            return sensed
        bits = self._bits.copy()
        bits[self.thresholders.rows] = sensed
        return bits

    def step(self, bits: np.ndarray, rand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Outputs ``(n_outputs, n)`` and probes ``(n_probes, n)`` for this tick."""
        return self.logic.step(bits, rand)

    def motor_codes(self, outputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Left and right wheel command codes 0..3 (``ir.MOTOR_COMMANDS``)."""
        codes = self._motor_weights @ outputs  # 2 * msb + lsb per wheel, one call for both
        return codes[0], codes[1]


@dataclass
class TickRecord:
    """What every robot sensed and decided in one tick (for traces, VCD and --step).

    The lists hold one array per controller, in ``Simulation.controllers``
    order — a group with no robots gets arrays with zero columns — so
    ``zip(sim.controllers, record.readings)`` always pairs them up.
    """

    tick: int
    readings: list[np.ndarray]  # per controller (n_sensors, n)
    bits: list[np.ndarray]  # per controller (n_inputs, n)
    probes: list[np.ndarray]  # per controller (n_probes, n)
    left: np.ndarray  # (N,) motor codes
    right: np.ndarray


#: Below this box displacement (diameters, the summary's printed precision)
#: "steps per diameter" is not reported: physics jitter is not progress.
MIN_DISPLACEMENT = 0.01


@dataclass
class RunSummary:
    """The answer to "did they push the box?" — the CLI's summary and ``--json``."""

    finished: bool
    steps: int
    box_displacement: float
    seed: int
    robots: int
    collisions: int
    netlists: list[str]
    steps_per_diameter: float | None = None
    finished_at: int | None = None

    def as_dict(self) -> dict:
        """The fields as plain JSON values (``--json``)."""
        return dict(self.__dict__)


class TickWorld(Protocol):
    """What the tick loop asks of a world: :class:`~logicbots.world.World`, or many arenas as one batch.

    ``robot_groups[i]`` is the controller (netlist) of robot ``i``;
    ``sense`` gives readings ``(len(specs), len(robots))`` (noise included);
    ``generators(robots)`` says which random generator serves which of
    ``robots``, as consecutive runs ``(generator, count)`` — a run whose
    generator is None is idle (a finished arena of a batch: its random bits
    are zeros and nothing is drawn); ``drive`` takes every robot's wheel
    speeds; ``step`` advances one tick; ``finished`` is the stop condition.
    (``logicbots.world.batch.BatchWorld`` is the batch.)
    """

    n_robots: int
    robot_groups: np.ndarray
    tick: int

    def sense(self, specs: Sequence, robots: np.ndarray | None = None) -> np.ndarray: ...

    def generators(self, robots: np.ndarray) -> list[tuple[np.random.Generator | None, int]]: ...

    def drive(self, left: np.ndarray, right: np.ndarray) -> None: ...

    def step(self) -> None: ...

    @property
    def finished(self) -> bool: ...


def random_bits(netlist: Netlist, world: TickWorld, robots: np.ndarray) -> np.ndarray:
    """This tick's RAND bits for ``robots``, each drawn from the generator the world gives it."""
    runs = world.generators(robots)
    if len(runs) == 1 and runs[0][0] is not None:
        return draw_random_bits(netlist, runs[0][0], runs[0][1])
    return draw_random_bits_runs(netlist, runs)


class Simulation:
    """A world plus one controller per robot group; ``tick()`` advances both."""

    def __init__(
        self,
        scenario: Scenario,
        netlists: Sequence[Netlist],
        rng: np.random.Generator,
        *,
        sensing: str = "fast",
        evaluator: str | LogicFactory = "compiled",
        probes: Sequence[Sequence[int]] | None = None,
        world: TickWorld | None = None,
        held: Sequence[Mapping[str, np.ndarray] | None] | None = None,
    ) -> None:
        """``evaluator``: a name in :data:`EVALUATORS` or a :data:`LogicFactory`, for every group.

        ``world``: an already built :class:`TickWorld` (a batch of arenas)
        instead of ``World(scenario, rng, sensing=sensing)``; then
        ``netlists[k]`` runs the robots whose ``robot_groups`` is ``k``, and
        ``scenario`` gives only the wheel speeds per motor code.
        ``held``: per netlist, its held input pins' values over its robots (:class:`Controller`).
        """
        if world is None and len(netlists) != len(scenario.robots):
            raise ValueError("one netlist per scenario robot group")
        self.scenario = scenario
        self.rng = rng
        self.world = World(scenario, rng, sensing=sensing) if world is None else world
        groups = self.world.robot_groups
        self.controllers = [
            Controller(
                nl,
                np.flatnonzero(groups == k),
                evaluator,
                probes[k] if probes else (),
                held[k] if held else None,
            )
            for k, nl in enumerate(netlists)
        ]
        self._speed = np.array(scenario.speeds.table(), dtype=np.float64)
        n = self.world.n_robots
        self._left = np.zeros(n, dtype=np.int64)
        self._right = np.zeros(n, dtype=np.int64)

    def tick(self) -> TickRecord:
        """Sense, think, act, step: one tick for every robot."""
        readings, bits, probes = [], [], []
        for c in self.controllers:
            if len(c.robots):
                r = self.world.sense(c.netlist.sensors, c.robots)
                b = c.input_bits(r)
                rand = random_bits(c.netlist, self.world, c.robots)
                out, pr = c.step(b, rand)
                self._left[c.robots], self._right[c.robots] = c.motor_codes(out)
            else:
                r = np.zeros((len(c.netlist.sensors), 0))
                b = np.zeros((len(c.netlist.inputs), 0), dtype=bool)
                pr = np.zeros((len(c.probe_nets), 0), dtype=bool)
            readings.append(r)
            bits.append(b)
            probes.append(pr)
        record = TickRecord(
            self.world.tick, readings, bits, probes, self._left.copy(), self._right.copy()
        )
        self.world.drive(self._speed[self._left], self._speed[self._right])
        self.world.step()
        return record

    def run(
        self,
        steps: int | None = None,
        on_tick: Callable[[TickRecord], None] | None = None,
        stop_when_finished: bool = True,
    ) -> int:
        """Tick until the stop condition or ``steps`` (default: the scenario's limit)."""
        limit = self.scenario.steps if steps is None else steps
        for _ in range(limit):
            record = self.tick()
            if on_tick:
                on_tick(record)
            if stop_when_finished and self.world.finished:
                break
        return self.world.tick

    def summary(self, seed: int) -> RunSummary:
        """The run so far, for the seed it was started with."""
        w = self.world
        disp = w.box_displacement
        return RunSummary(
            finished=w.finished,
            steps=w.tick,
            box_displacement=round(disp, 6),
            seed=seed,
            robots=w.n_robots,
            collisions=w.collisions,
            netlists=[c.netlist.name for c in self.controllers],
            steps_per_diameter=round(w.tick / disp, 3) if disp >= MIN_DISPLACEMENT else None,
            finished_at=w.tick if w.finished else None,
        )
