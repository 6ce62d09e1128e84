"""Evaluating netlists: the reference interpreter, the compiled bit-packed
evaluator (N robots at once) and bit-parallel truth tables.

The tick loop uses :class:`Evaluator` and :func:`draw_random_bits`; tests hold
:class:`Interpreter` and :class:`Evaluator` against each other and against
:func:`truth_table`.
"""

from .compiled import Evaluator, StepResult, compile_netlist, draw_random_bits, pack, unpack
from .interpreter import Interpreter, evaluate
from .truthtable import MAX_SOURCES, TruthTable, truth_table, write_table

__all__ = [
    "Evaluator",
    "StepResult",
    "compile_netlist",
    "draw_random_bits",
    "pack",
    "unpack",
    "Interpreter",
    "evaluate",
    "MAX_SOURCES",
    "TruthTable",
    "truth_table",
    "write_table",
]
