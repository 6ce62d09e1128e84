"""Single-output Boolean functions as minterm bitsets, and cubes over them.

Why bitsets: a chip function has at most ~20 variables, so its whole truth
table fits one Python int (bit ``m`` = value on minterm ``m``, where bit ``i``
of ``m`` is variable ``i``).  Containment, union and "does this cube touch the
off-set" then cost one big-int operation each, which keeps both the exact and
the heuristic minimiser short and fast.

A *cube* (product term) is ``(mask, value)``: variable ``i`` appears in the
product iff bit ``i`` of ``mask`` is set, positively iff bit ``i`` of
``value`` is set.  ``(0, 0)`` is the empty product, TRUE.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

Cube = tuple[int, int]


@lru_cache(maxsize=32)
def var_bitsets(n: int) -> tuple[int, ...]:
    """``V[i]``: the bitset of minterms where variable ``i`` is 1."""
    m = np.arange(1 << n, dtype=np.int64)
    return tuple(from_table((m >> i) & 1) for i in range(n))


def universe(n: int) -> int:
    """The bitset of all ``2**n`` minterms."""
    return (1 << (1 << n)) - 1


def cube_bits(cube: Cube, n: int) -> int:
    """The minterms a cube covers, as a bitset."""
    mask, value = cube
    full = universe(n)
    bits = full
    for i, v in enumerate(var_bitsets(n)):
        if mask >> i & 1:
            bits &= v if value >> i & 1 else full ^ v
    return bits


def cover_bits(cubes: list[Cube] | tuple[Cube, ...], n: int) -> int:
    """The minterms a sum of products covers."""
    bits = 0
    for c in cubes:
        bits |= cube_bits(c, n)
    return bits


def n_literals(cube: Cube) -> int:
    """How many variables a product mentions (its AND-array links)."""
    return cube[0].bit_count()


def minterms(bits: int) -> list[int]:
    """The set bits of a bitset, ascending."""
    if not bits:
        return []
    raw = np.frombuffer(bits.to_bytes((bits.bit_length() + 7) // 8, "little"), dtype=np.uint8)
    return np.flatnonzero(np.unpackbits(raw, bitorder="little")).tolist()


def from_table(values: np.ndarray) -> int:
    """A bitset from a 0/1 array indexed by minterm."""
    bits = np.asarray(values, dtype=np.uint8) & 1
    return int.from_bytes(np.packbits(bits, bitorder="little").tobytes(), "little")


def to_table(bits: int, n: int) -> np.ndarray:
    """A 0/1 uint8 array of length ``2**n`` from a bitset."""
    size = 1 << n
    raw = np.frombuffer(bits.to_bytes((size + 7) // 8, "little"), dtype=np.uint8)
    return np.unpackbits(raw, bitorder="little")[:size]


@dataclass(frozen=True)
class BoolFunc:
    """An incompletely specified function: on-set and don't-care set over ``n`` vars."""

    n: int
    on: int
    dc: int = 0

    @property
    def off(self) -> int:
        return universe(self.n) & ~(self.on | self.dc)

    def complement(self) -> "BoolFunc":
        return BoolFunc(self.n, self.off, self.dc)

    def agrees(self, cubes: list[Cube] | tuple[Cube, ...]) -> bool:
        """True when a cover is 1 on the whole on-set and 0 on the whole off-set."""
        bits = cover_bits(cubes, self.n)
        return (bits & self.on) == self.on and not (bits & self.off)
