"""logicbots: the combinational-logic robots of Kube & Zhang (1993).

Data path: ``.net`` text → AST (``logicbots.lang``) → Netlist IR
(``logicbots.ir``) → back ends (evaluators, truth tables, BLIF, PAL/JEDEC).
The pymunk world (``logicbots.world``) knows nothing of netlists; the tick
loop is the only place the two meet, through numpy arrays.
"""

__version__ = "0.1.0"
