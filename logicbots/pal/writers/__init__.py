"""Text writers for a fitted design: GALasm, CUPL, PALASM and the wiring sheet.

All read one :class:`~logicbots.pal.fit.Fit` and the chip-level names from
:mod:`.names`, so every file describes the same pins and products.
"""

from .cupl import write_cupl
from .galasm import write_galasm
from .palasm import write_palasm
from .pinout import write_pinout

__all__ = ["write_cupl", "write_galasm", "write_palasm", "write_pinout"]
