"""The Netlist IR: flat, immutable, one-bit nets, every cell with its source.

This is the single contract between the front end (``logicbots.lang``) and
every back end (evaluators, truth tables, BLIF, PAL/JEDEC, ALN compilation).
Back ends read only this module's types, never the AST or the source text.

Shape
-----
* A *net* is one bit, named by an int.  Net ``i`` is driven by ``cells[i]``:
  exactly one driver per net by construction.
* A :class:`Cell` is ``(op, args, param, loc)``; ``args`` are net ids.
* Primary inputs are ``INPUT`` cells.  Each has an :class:`InputSpec`: the
  thresholder (comparator) that turns one analog sensor reading into this
  bit, or, for ``input NAME`` in the language, nothing: a chip input pin that
  no sensor drives (an arbiter's S bits; the tick loop refuses such a netlist,
  truth tables and the exporters treat it like any other input).  A
  threshold driven by another signal (paper Fig 3) lowers to several
  comparator inputs and a ``MUX`` — exactly the hardware: comparators, then
  logic.  The comparator outputs are what a PAL chip sees on its input pins.
* ``RAND`` cells are seeded random bits: the tick loop draws them from the one
  ``numpy.random.Generator`` and hands them to the evaluator as inputs, so
  both evaluators see the same bits and a run is reproducible.
* ``DFF`` cells are registers clocked once per tick: the cell's output is the
  present state, ``args[0]`` the next state, ``param`` the initial value.

Op table (arity, param):

=========  ======  ==========================================
op         arity   meaning
=========  ======  ==========================================
const      0       ``param`` (0 or 1)
input      0       thresholded sensor bit or input pin (``Netlist.inputs``)
rand       0       1 with probability ``param`` each tick
buf        1       a
not        1       ~a
and/or     >= 2    AND / OR of all args
xor        >= 2    parity of all args
nand/nor   >= 2    complement of AND / OR
xnor       >= 2    complement of parity
mux        3       args (s, a, b): a if s else b
dff        1       register: next state args[0], initial ``param``
=========  ======  ==========================================
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable, Mapping, Sequence

from .errors import NetlistError, SourceLoc

#: Sensor kinds the world can read: the paper's five (§4.1.1: sonar, acoustic,
#: infrared, light, switch) plus two of ours, a robot sensor for Fig 1's robot
#: sensor and the wheel-motion sensor used by progress monitors.
SENSOR_KINDS = ("infrared", "light", "sonar", "acoustic", "switch", "robot", "motion")

#: Longest sensor range, robot diameters (netlist ``range=`` and scenario
#: overrides alike): ten times the diagonal of the largest arena (100,000 d),
#: so no sensor is cut short by it, while every square the sensors take of a
#: range stays a finite float.
MAX_SENSOR_RANGE = 1e6
#: Largest sensor direction either way, degrees: a whole turn.
MAX_DIRECTION = 360.0

#: Actuator kinds the paper names; only motors move a simulated robot.
ACTUATOR_KINDS = ("motor", "hand", "plow", "solenoid")

#: Wheel-motor command table, code = 2*b1 + b0.  Our encoding: the paper gives
#: each motor two control bits and four commands in its Table 1, which is
#: missing from our copy (docs/paper_vs_ours.md).
MOTOR_COMMANDS = {0: "stop", 1: "slow forward", 2: "fast forward", 3: "reverse"}


class Op(str, enum.Enum):
    """A cell's operation; the value is the name the ``.net`` language and ``lower`` print."""

    CONST = "const"
    INPUT = "input"
    RAND = "rand"
    BUF = "buf"
    NOT = "not"
    AND = "and"
    OR = "or"
    XOR = "xor"
    NAND = "nand"
    NOR = "nor"
    XNOR = "xnor"
    MUX = "mux"
    DFF = "dff"


#: (minimum, maximum) number of args; None = no maximum.
ARITY: Mapping[Op, tuple[int, int | None]] = {
    Op.CONST: (0, 0),
    Op.INPUT: (0, 0),
    Op.RAND: (0, 0),
    Op.BUF: (1, 1),
    Op.NOT: (1, 1),
    Op.AND: (2, None),
    Op.OR: (2, None),
    Op.XOR: (2, None),
    Op.NAND: (2, None),
    Op.NOR: (2, None),
    Op.XNOR: (2, None),
    Op.MUX: (3, 3),
    Op.DFF: (1, 1),
}

#: Ops whose output is a source in one tick (no combinational dependence).
SOURCE_OPS = frozenset({Op.CONST, Op.INPUT, Op.RAND, Op.DFF})

#: Gate ops: everything evaluated combinationally inside a tick.
GATE_OPS = frozenset(ARITY) - SOURCE_OPS


@dataclass(frozen=True)
class Cell:
    """The driver of one net: ``op`` over the nets ``args`` (see the op table above)."""

    op: Op
    args: tuple[int, ...] = ()
    param: float | int | None = None
    loc: SourceLoc | None = None


@dataclass(frozen=True)
class SensorSpec:
    """An analog sensor the world reads for every robot each tick.

    ``direction`` is degrees from the heading, positive to the left
    (counter-clockwise); ``fov`` the view-angle width in degrees; ``range`` in
    robot diameters.  ``options`` holds kind-specific extras (e.g. noise).
    """

    name: str
    kind: str
    direction: float = 0.0
    fov: float = 360.0
    range: float = 1.0
    options: tuple[tuple[str, float | str], ...] = ()
    loc: SourceLoc | None = None


@dataclass(frozen=True)
class InputSpec:
    """A thresholder: ``bit = reading(sensor) <compare> threshold``.

    ``sensor``, ``compare`` and ``threshold`` are all None for an input pin
    (``input NAME``): a bit from outside the netlist that no sensor drives.
    """

    net: int
    name: str
    sensor: str | None
    compare: str | None  # ">" or "<"
    threshold: float | None
    loc: SourceLoc | None = None

    @property
    def is_pin(self) -> bool:
        """True for an input pin, which no sensor drives."""
        return self.sensor is None


@dataclass(frozen=True)
class OutputSpec:
    """A named output bit (motor control bits, other actuators)."""

    name: str
    net: int
    loc: SourceLoc | None = None


@dataclass(frozen=True)
class ActuatorSpec:
    """An actuator and the output bits that command it, most significant first.

    Motors have two bits (``MOTOR_COMMANDS``); ``side`` is "left"/"right".
    """

    name: str
    kind: str
    side: str | None
    bits: tuple[str, ...]
    loc: SourceLoc | None = None


@dataclass(frozen=True)
class BehaviorSpec:
    """A behaviour group as written: its ``active`` net and its output nets."""

    name: str
    active: int
    outputs: tuple[tuple[str, int], ...]
    loc: SourceLoc | None = None


@dataclass(frozen=True)
class ArbiterSpec:
    """A ``suppress`` chain or an ``inhibit`` as written: who wins the outputs.

    The cells compute the arbitration, but no longer say whose bits won, so
    this keeps it for tools that report which behaviour drives a robot.

    * ``kind == "suppress"``: ``members`` are behaviour or arbiter names,
      highest priority first.  The first active member drives ``outputs``;
      the last drives them when no other is active, whatever its own ``active``.
    * ``kind == "inhibit"``: ``members`` is ``(target,)``; while the
      ``signal`` net is 1 every output is 0, else the target passes through.

    ``active`` is the arbiter's own ``active`` net, ``outputs`` its other
    bits as ``(port bit name, net)`` like :class:`BehaviorSpec`.
    """

    name: str
    kind: str
    members: tuple[str, ...]
    active: int
    outputs: tuple[tuple[str, int], ...] = ()
    signal: int | None = None
    loc: SourceLoc | None = None


#: The two arbiter kinds (:class:`ArbiterSpec`).
ARBITER_KINDS = ("suppress", "inhibit")


@dataclass(frozen=True)
class PinBlock:
    """The optional ``pal`` line: a device and signal-name → pin assignments."""

    device: str
    pins: tuple[tuple[str, int], ...]
    loc: SourceLoc | None = None


@dataclass(frozen=True)
class Netlist:
    """A whole robot controller, flat and immutable."""

    name: str
    cells: tuple[Cell, ...]
    net_names: tuple[str, ...]
    sensors: tuple[SensorSpec, ...] = ()
    inputs: tuple[InputSpec, ...] = ()
    outputs: tuple[OutputSpec, ...] = ()
    actuators: tuple[ActuatorSpec, ...] = ()
    behaviors: tuple[BehaviorSpec, ...] = ()
    pins: PinBlock | None = None
    source: str = "<netlist>"
    #: Combinational cells in an order where every arg is computed first.
    order: tuple[int, ...] = field(default=(), compare=False)
    #: Suppressors and inhibitors in declaration order (empty for netlists
    #: with no behaviour arbitration, e.g. ones not built from ``.net`` text).
    arbiters: tuple[ArbiterSpec, ...] = ()

    @property
    def n_nets(self) -> int:
        return len(self.cells)

    def nets_of(self, op: Op) -> tuple[int, ...]:
        """Every net driven by an ``op`` cell, in net order."""
        return tuple(i for i, c in enumerate(self.cells) if c.op is op)

    @property
    def input_nets(self) -> tuple[int, ...]:
        """INPUT nets in ``inputs`` order (the order evaluators take them)."""
        return tuple(spec.net for spec in self.inputs)

    @cached_property
    def rand_nets(self) -> tuple[int, ...]:
        """RAND nets in net order (the rows of the tick's random bits); cached: the tick loop asks every tick."""
        return self.nets_of(Op.RAND)

    @cached_property
    def dff_nets(self) -> tuple[int, ...]:
        """DFF nets in net order (cached, as ``rand_nets``)."""
        return self.nets_of(Op.DFF)

    @property
    def output_nets(self) -> tuple[int, ...]:
        return tuple(o.net for o in self.outputs)

    def net(self, name: str) -> int:
        """The net id of a named signal (KeyError if there is none)."""
        try:
            return self.net_names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def output(self, name: str) -> int:
        """The net of a named output bit (KeyError if there is none)."""
        for o in self.outputs:
            if o.name == name:
                return o.net
        raise KeyError(name)


class NetlistBuilder:
    """Append-only construction of a :class:`Netlist`; ``build()`` checks it.

    Used by the elaborator, the ALN compiler and property tests, so every
    producer of IR goes through the same checks.
    """

    def __init__(self, name: str, source: str = "<netlist>") -> None:
        self.name = name
        self.source = source
        self.cells: list[Cell] = []
        self.net_names: list[str] = []
        self.sensors: list[SensorSpec] = []
        self.inputs: list[InputSpec] = []
        self.outputs: list[OutputSpec] = []
        self.actuators: list[ActuatorSpec] = []
        self.behaviors: list[BehaviorSpec] = []
        self.arbiters: list[ArbiterSpec] = []
        self.pins: PinBlock | None = None

    def add(
        self,
        op: Op,
        args: Sequence[int] = (),
        param: float | int | None = None,
        loc: SourceLoc | None = None,
        name: str | None = None,
    ) -> int:
        """Add a cell; returns the net it drives.  ``name`` defaults to ``$<id>``."""
        net = len(self.cells)
        self.cells.append(Cell(Op(op), tuple(args), param, loc))
        self.net_names.append(name if name is not None else f"${net}")
        return net

    def set_arg(self, net: int, index: int, value: int) -> None:
        """Patch one arg (registers and forward references are wired late)."""
        cell = self.cells[net]
        args = list(cell.args)
        args[index] = value
        self.cells[net] = Cell(cell.op, tuple(args), cell.param, cell.loc)

    def rename(self, net: int, name: str) -> None:
        """Name a net after it is made (a wire's top cell takes the wire's name)."""
        self.net_names[net] = name

    def add_input(
        self,
        name: str,
        sensor: str,
        compare: str,
        threshold: float,
        loc: SourceLoc | None = None,
    ) -> int:
        """Add an INPUT cell and its thresholder together, so neither exists alone."""
        net = self.add(Op.INPUT, (), None, loc, name)
        self.inputs.append(InputSpec(net, name, sensor, compare, float(threshold), loc))
        return net

    def add_pin(self, name: str, loc: SourceLoc | None = None) -> int:
        """Add an INPUT cell that no sensor drives: a chip input pin."""
        net = self.add(Op.INPUT, (), None, loc, name)
        self.inputs.append(InputSpec(net, name, None, None, None, loc))
        return net

    def build(self) -> Netlist:
        order = check(self.cells, self.net_names, self.inputs)
        check_io(self.cells, self.sensors, self.inputs, self.outputs, self.actuators)
        check_arbiters(self.arbiters, self.behaviors, len(self.cells))
        return Netlist(
            name=self.name,
            cells=tuple(self.cells),
            net_names=tuple(self.net_names),
            sensors=tuple(self.sensors),
            inputs=tuple(self.inputs),
            outputs=tuple(self.outputs),
            actuators=tuple(self.actuators),
            behaviors=tuple(self.behaviors),
            pins=self.pins,
            source=self.source,
            order=order,
            arbiters=tuple(self.arbiters),
        )


def check(
    cells: Sequence[Cell], net_names: Sequence[str], inputs: Iterable[InputSpec] = ()
) -> tuple[int, ...]:
    """Check arity, arg ranges, params and loops; return the levelised order.

    Raises :class:`NetlistError` naming the cell, and for a combinational loop
    lists every member with its source line.
    """
    n = len(cells)
    for i, cell in enumerate(cells):
        lo, hi = ARITY[cell.op]
        if len(cell.args) < lo or (hi is not None and len(cell.args) > hi):
            want = f"{lo}" if lo == hi else f"at least {lo}"
            raise NetlistError(
                f"'{net_names[i]}': {cell.op.value} takes {want} inputs, got {len(cell.args)}",
                cell.loc,
            )
        for a in cell.args:
            if not 0 <= a < n:
                raise NetlistError(f"'{net_names[i]}': arg {a} is not a net", cell.loc)
        if cell.op is Op.CONST and cell.param not in (0, 1):
            raise NetlistError(f"'{net_names[i]}': constant must be 0 or 1", cell.loc)
        if cell.op is Op.DFF and cell.param not in (0, 1):
            raise NetlistError(f"'{net_names[i]}': register init must be 0 or 1", cell.loc)
        if cell.op is Op.RAND and not (
            isinstance(cell.param, (int, float)) and 0.0 <= float(cell.param) <= 1.0
        ):
            raise NetlistError(
                f"'{net_names[i]}': random-bit probability must be in [0, 1]", cell.loc
            )
    input_nets = {spec.net for spec in inputs}
    for i, cell in enumerate(cells):
        if cell.op is Op.INPUT and i not in input_nets:
            raise NetlistError(f"'{net_names[i]}': input has no thresholder", cell.loc)
    return levelise(cells, net_names)


def check_io(
    cells: Sequence[Cell],
    sensors: Sequence[SensorSpec],
    inputs: Sequence[InputSpec],
    outputs: Sequence[OutputSpec],
    actuators: Sequence[ActuatorSpec],
) -> None:
    """Inputs, outputs and actuators refer to things that exist, and motors are two bits.

    What the tick loop and the back ends take for granted (so a builder-made
    netlist fails here with its name, not later as a KeyError in a tick):
    every input is an INPUT cell reading a declared sensor through ``>`` or
    ``<`` (or is a pin, reading none); every output is on a net; output
    names are unique; every actuator's bits are outputs; a motor is the
    ``left`` or ``right`` wheel with a 2-bit command word (``MOTOR_COMMANDS``),
    any other actuator one bit.
    """
    n = len(cells)
    sensor_names = [s.name for s in sensors]
    seen_nets: set[int] = set()
    for spec in inputs:
        if not 0 <= spec.net < n or cells[spec.net].op is not Op.INPUT:
            raise NetlistError(f"input '{spec.name}': net {spec.net} is not an input cell", spec.loc)
        if spec.net in seen_nets:
            raise NetlistError(f"input '{spec.name}': net {spec.net} has two thresholders", spec.loc)
        seen_nets.add(spec.net)
        if spec.is_pin:
            if spec.compare is not None or spec.threshold is not None:
                raise NetlistError(f"input pin '{spec.name}' has a comparison but no sensor", spec.loc)
            continue
        if spec.sensor not in sensor_names:
            known = f" (declared: {', '.join(sensor_names)})" if sensor_names else " (none is declared)"
            raise NetlistError(
                f"input '{spec.name}' reads sensor '{spec.sensor}', which is not declared{known}", spec.loc)
        if spec.compare not in (">", "<"):
            raise NetlistError(f"input '{spec.name}': comparison must be '>' or '<', got {spec.compare!r}", spec.loc)
        if not isinstance(spec.threshold, (int, float)) or spec.threshold != spec.threshold:
            raise NetlistError(f"input '{spec.name}': threshold must be a number, got {spec.threshold!r}", spec.loc)
    out_names: dict[str, OutputSpec] = {}
    for o in outputs:
        if not 0 <= o.net < n:
            raise NetlistError(
                f"output '{o.name}' is on net {o.net}, which does not exist (nets 0..{n - 1})", o.loc)
        if o.name in out_names:
            raise NetlistError(f"output '{o.name}' is defined twice", o.loc)
        out_names[o.name] = o
    for a in actuators:
        if a.kind not in ACTUATOR_KINDS:
            raise NetlistError(f"actuator '{a.name}': unknown kind {a.kind!r}", a.loc)
        for bit in a.bits:
            if bit not in out_names:
                raise NetlistError(f"{a.kind} '{a.name}': bit '{bit}' is not an output", a.loc)
        if a.kind == "motor":
            if a.name not in ("left", "right") or a.side != a.name:
                raise NetlistError(f"a motor is 'left' or 'right' (the two wheels), got '{a.name}'", a.loc)
            if len(a.bits) != 2:
                raise NetlistError(
                    f"motor '{a.name}' takes a 2-bit command word (e.g. fast, or "
                    f"drive.{a.name}), got {len(a.bits)} bit(s)", a.loc)
        elif len(a.bits) != 1:
            raise NetlistError(f"{a.kind} '{a.name}' takes one bit, got {len(a.bits)}", a.loc)


def check_arbiters(
    arbiters: Sequence[ArbiterSpec], behaviors: Sequence[BehaviorSpec], n_nets: int
) -> None:
    """Every arbiter's members exist, its nets are nets, and no arbiter contains itself."""
    groups = {b.name for b in behaviors} | {a.name for a in arbiters}
    by_name = {a.name: a for a in arbiters}
    for a in arbiters:
        if a.kind not in ARBITER_KINDS:
            raise NetlistError(f"arbiter '{a.name}': kind must be suppress or inhibit, got {a.kind!r}", a.loc)
        if a.kind == "suppress" and len(a.members) < 2:
            raise NetlistError(f"arbiter '{a.name}': a suppressor has at least 2 members", a.loc)
        if a.kind == "inhibit" and (len(a.members) != 1 or a.signal is None):
            raise NetlistError(f"arbiter '{a.name}': an inhibitor has 1 member and a signal", a.loc)
        for m in a.members:
            if m not in groups:
                raise NetlistError(f"arbiter '{a.name}': '{m}' is not a behaviour or arbiter", a.loc)
        nets = [a.active, *(n for _, n in a.outputs), *([a.signal] if a.signal is not None else [])]
        if any(not 0 <= n < n_nets for n in nets):
            raise NetlistError(f"arbiter '{a.name}': a net is out of range", a.loc)
    done: set[str] = set()
    for a in arbiters:
        if a.name in done:
            continue
        stack, path = [(a.name, iter(by_name[a.name].members))], [a.name]
        while stack:
            name, it = stack[-1]
            m = next(it, None)
            if m is None:
                done.add(name)
                stack.pop()
                path.pop()
            elif m in path:
                raise NetlistError(f"arbiter '{m}' contains itself ({' -> '.join([*path, m])})", by_name[m].loc)
            elif m in by_name and m not in done:
                stack.append((m, iter(by_name[m].members)))
                path.append(m)


def levelise(cells: Sequence[Cell], net_names: Sequence[str]) -> tuple[int, ...]:
    """Topological order of the gate cells; a loop raises with every member."""
    WHITE, GREY, BLACK = 0, 1, 2
    colour = [WHITE] * len(cells)
    order: list[int] = []
    for root in range(len(cells)):
        if colour[root] != WHITE or cells[root].op in SOURCE_OPS:
            continue
        # Iterative DFS keeping the path, so a loop can be printed in order.
        stack: list[tuple[int, int]] = [(root, 0)]
        colour[root] = GREY
        while stack:
            net, k = stack[-1]
            args = cells[net].args
            if k < len(args):
                stack[-1] = (net, k + 1)
                child = args[k]
                if cells[child].op in SOURCE_OPS or colour[child] == BLACK:
                    continue
                if colour[child] == GREY:
                    path = [s for s, _ in stack]
                    loop = path[path.index(child):]
                    raise _loop_error(cells, net_names, loop)
                colour[child] = GREY
                stack.append((child, 0))
            else:
                colour[net] = BLACK
                order.append(net)
                stack.pop()
    return tuple(order)


def _loop_error(cells: Sequence[Cell], net_names: Sequence[str], loop: list[int]) -> NetlistError:
    named = [net for net in loop if not net_names[net].startswith("$")] or loop
    first = named[0]
    chain = " -> ".join(net_names[n] for n in [*loop, loop[0]] if not net_names[n].startswith("$"))
    notes = []
    seen_lines: set[tuple[str, int]] = set()
    for net in loop:
        loc = cells[net].loc
        if loc and (loc.file, loc.line) not in seen_lines:
            seen_lines.add((loc.file, loc.line))
            notes.append((f"'{net_names[net]}' is part of the loop", loc))
    return NetlistError(
        f"combinational loop: {chain or net_names[first]} (put a register in the loop)",
        cells[first].loc,
        notes,
    )
