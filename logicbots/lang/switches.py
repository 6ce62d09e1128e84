"""Switches: a netlist's constant wires set when it is read, before elaboration.

A switch is a wire the netlist declares as a constant, ``wire monitor_on = 1``
(or ``= 0``).  An experiment's variants set switches (the stagnation monitor
off, the cycle detector on) without a copy of the text: :func:`set_switches`
replaces the constant of each switch's ``wire`` statement in the parsed
program, and elaboration then builds the netlist from it as from any other
program — one path, text -> AST -> IR, so a netlist read with a switch set is
the netlist whose text says that value.  A switch is plain data (name -> 0 or
1) that a process pool or a Dask worker pickles with the rest of a trial's
arguments.

Setting a name the netlist does not declare as a constant wire is refused,
naming it: an experiment must never measure the unmodified netlist while
believing a switch was set.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path
from typing import Mapping

from ..errors import NetlistError, did_you_mean
from . import ast

#: A netlist's switch settings: constant wire name -> 0 or 1.
Switches = Mapping[str, int]


def switch_wires(program: ast.Program) -> dict[str, ast.Wire]:
    """The program's switches: its wires whose right side is a constant bit, by name."""
    return {s.name: s for s in program.statements if isinstance(s, ast.Wire) and isinstance(s.expr, ast.Const)}


def set_switches(program: ast.Program, switches: Switches) -> ast.Program:
    """``program`` with each switch's constant set; refuses an undeclared switch, a non-constant wire, a value not 0/1."""
    if not switches:
        return program
    declared = switch_wires(program)
    for name, value in switches.items():
        if not isinstance(value, int) or value not in (0, 1):
            raise NetlistError(f"{program.filename}: switch '{name}' set to {value!r}: a switch is 0 or 1")
        if name not in declared:
            raise _not_a_switch(program, name, declared)
    statements = tuple(
        replace(s, expr=replace(s.expr, value=int(switches[s.name])))
        if isinstance(s, ast.Wire) and s.name in switches else s
        for s in program.statements
    )
    return replace(program, statements=statements)


def _not_a_switch(program: ast.Program, name: str, declared: Mapping[str, ast.Wire]) -> NetlistError:
    """The refusal for setting ``name``: located at its definition when it has one."""
    how = f"a switch is declared 'wire {name} = 0' or '= 1'"
    for s in program.statements:
        if getattr(s, "name", None) == name and not isinstance(s, ast.Robot):
            what = "its wire is not a constant 0 or 1" if isinstance(s, ast.Wire) else "it is not a wire"
            return NetlistError(f"'{name}' is not a switch: {what} ({how})", s.loc)
    known = ", ".join(declared) or "none"
    return NetlistError(
        f"{program.filename}: no switch '{name}' to set{did_you_mean(name, declared)} ({how}; "
        f"this netlist's switches: {known})"
    )


def switched_name(path: str | os.PathLike, switches: Switches) -> str:
    """A netlist's file name with its switch settings: ``subsumption.monitor_on0.cycle_on0.net``.

    The name a trial records for the netlist it ran (the name the text copies
    of earlier experiments had, so their committed results still replay).
    """
    if not switches:
        return Path(path).name
    return f"{Path(path).stem}.{'.'.join(f'{k}{int(v)}' for k, v in switches.items())}.net"


__all__ = ["Switches", "set_switches", "switch_wires", "switched_name"]
