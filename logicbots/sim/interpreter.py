"""The reference interpreter: one robot, plain Python, obviously correct.

It exists to be trusted, not to be fast: every cell is evaluated from the op
table in :mod:`logicbots.ir`, one bit at a time, in the netlist's levelised
order.  The compiled evaluator and the truth table are tested against it.

API::

    it = Interpreter(netlist)
    it.reset()                          # registers to their init values
    outs = it.step(inputs, rand)        # -> tuple of output bits, one tick
    it.values                           # every net's value in the last tick
    it.state                            # present register state (dff_nets order)
    evaluate(netlist, inputs, rand, state)   # pure: every net's value

``inputs`` are bits in ``netlist.inputs`` order, ``rand`` in
``netlist.rand_nets`` order, ``state`` in ``netlist.dff_nets`` order.
"""

from __future__ import annotations

from functools import reduce
from typing import Sequence

from ..ir import Netlist, Op


def gate_value(op: Op, a: list[int]) -> int:
    """The op table of :mod:`logicbots.ir` for one gate on 0/1 args."""
    if op is Op.BUF:
        return a[0]
    if op is Op.NOT:
        return 1 - a[0]
    if op is Op.AND:
        return int(all(a))
    if op is Op.OR:
        return int(any(a))
    if op is Op.XOR:
        return reduce(lambda x, y: x ^ y, a)
    if op is Op.NAND:
        return 1 - int(all(a))
    if op is Op.NOR:
        return 1 - int(any(a))
    if op is Op.XNOR:
        return 1 - reduce(lambda x, y: x ^ y, a)
    if op is Op.MUX:
        s, x, y = a
        return x if s else y
    raise ValueError(f"{op.value} is not a gate")


def initial_state(netlist: Netlist) -> list[int]:
    """Every register's init value, in ``netlist.dff_nets`` order (the state after reset)."""
    return [int(netlist.cells[n].param) for n in netlist.dff_nets]


def evaluate(
    netlist: Netlist,
    inputs: Sequence[int | bool],
    rand: Sequence[int | bool] = (),
    state: Sequence[int | bool] | None = None,
) -> list[int]:
    """Every net's value (0/1) for one tick from its sources.

    ``state`` defaults to the registers' initial values.
    """
    if len(inputs) != len(netlist.inputs):
        raise ValueError(f"expected {len(netlist.inputs)} input bits, got {len(inputs)}")
    if len(rand) != len(netlist.rand_nets):
        raise ValueError(f"expected {len(netlist.rand_nets)} random bits, got {len(rand)}")
    if state is None:
        state = initial_state(netlist)
    if len(state) != len(netlist.dff_nets):
        raise ValueError(f"expected {len(netlist.dff_nets)} register bits, got {len(state)}")
    values: list[int | None] = [None] * netlist.n_nets
    for net, bit in zip(netlist.input_nets, inputs):
        values[net] = int(bool(bit))
    for net, bit in zip(netlist.rand_nets, rand):
        values[net] = int(bool(bit))
    for net, bit in zip(netlist.dff_nets, state):
        values[net] = int(bool(bit))
    for net, cell in enumerate(netlist.cells):
        if cell.op is Op.CONST:
            values[net] = int(cell.param)
    for net in netlist.order:
        cell = netlist.cells[net]
        args = [values[a] for a in cell.args]
        assert None not in args, "levelised order evaluates every arg first"
        values[net] = gate_value(cell.op, args)  # type: ignore[arg-type]
    return values  # type: ignore[return-value]


class Interpreter:
    """One robot stepping through ticks; registers latch after each tick."""

    def __init__(self, netlist: Netlist) -> None:
        self.netlist = netlist
        self.reset()

    def reset(self) -> None:
        """Registers back to their init values; no tick evaluated yet."""
        self.state = initial_state(self.netlist)
        self.values: list[int] = []

    def step(self, inputs: Sequence[int | bool], rand: Sequence[int | bool] = ()) -> tuple[int, ...]:
        """Evaluate one tick, latch every register at once, return the outputs."""
        nl = self.netlist
        self.values = evaluate(nl, inputs, rand, self.state)
        self.state = [self.values[nl.cells[n].args[0]] for n in nl.dff_nets]
        return tuple(self.values[n] for n in nl.output_nets)
