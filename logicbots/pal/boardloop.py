"""Combinational loops through chips' pins, found from the fuses before any simulation or proof.

Why: a netlist is acyclic except through its registers, so chips that
compute one have no loop of combinational logic either.  A wrong fuse can
make one: a product row of one chip reads a pin whose value, through the
board's wires and the other chips' arrays, depends on that row's own
output.  Such a loop has no one value — real chips latch or oscillate on
it, by gate delays nothing here models — so berkeley-abc refuses to read
the joined BLIF, and the simulator, which settles feedback by iteration,
would only report where its starting point led.  So a loop is a finding of
its own: the chips do not compute the netlist, and the message names every
pin and wire on the loop.

Our choice, and why: a loop is refused even where no input combination
happens to make it change (it may be harmless then).  The exporter never
makes one, abc cannot read one, and whether real chips settle on it
depends on their timing.

The graph: a node per chip pin; an edge from each pin a chip's array reads
to the cell pin it reads it for (:meth:`~.chipsim.Chip.combinational_reads`:
registers break the path), and from a wire's driving pin to each pin it
goes to.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

from .board import Net

if TYPE_CHECKING:  # chipsim finds each chip's own loops with this module
    from .chipsim import Chip

Pin = tuple[int, int]  # (chip index, pin number)


@dataclass(frozen=True)
class Loop:
    """A combinational loop: each pin on it, and the wire from it to the next (None: the chip's own array)."""

    steps: tuple[tuple[Pin, str | None], ...]
    refs: tuple[str, ...]  # chip references (U1, ...); empty for one chip

    def pin_name(self, pin: Pin) -> str:
        chip, number = pin
        return f"{self.refs[chip]} pin {number}" if self.refs else f"pin {number}"

    def __str__(self) -> str:
        """One line: ``U2 pin 16 -[out4]-> U1 pin 2 -> U1 pin 12 -[out1]-> U2 pin 5 -> U2 pin 16``."""
        text = self.pin_name(self.steps[0][0])
        for k, (_, wire) in enumerate(self.steps):
            nxt = self.steps[(k + 1) % len(self.steps)][0]
            text += f" -[{wire}]-> " if wire is not None else " -> "
            text += self.pin_name(nxt)
        legend = "A -> B: the fuses make B read A" + ("; -[w]->: board wire w" if any(w for _, w in self.steps) else "")
        return f"combinational loop through the pins, no register on it: {text} ({legend})"


def find_loop(chips: Sequence["Chip"], nets: Sequence[Net] = (), refs: Sequence[str] = ()) -> Loop | None:
    """The first combinational loop through ``chips`` joined by the wires ``nets``, or None.

    ``refs`` names the chips in the message (none: one chip, its pins by
    number).  Deterministic: the search starts from the lowest chip and pin,
    and the loop is given from its lowest pin.
    """
    edges: dict[Pin, list[tuple[Pin, str | None]]] = {}
    for k, chip in enumerate(chips):
        for pin, reads in chip.combinational_reads().items():
            for p in sorted(reads):
                edges.setdefault((k, p), []).append(((k, pin), None))
    for net in nets:
        if net.driver is not None:
            for load in net.loads:
                edges.setdefault((net.driver.chip, net.driver.pin), []).append(((load.chip, load.pin), net.name))
    cycle = _cycle(edges)
    if cycle is None:
        return None
    start = min(range(len(cycle)), key=lambda i: cycle[i][0])
    return Loop(tuple(cycle[start:] + cycle[:start]), tuple(refs))


def _cycle(edges: dict[Pin, list[tuple[Pin, str | None]]]) -> list[tuple[Pin, str | None]] | None:
    """A cycle of the graph as (node, label of the edge to the next), by depth-first search without recursion."""
    done: set[Pin] = set()
    for root in sorted(edges):
        if root in done:
            continue
        path: list[tuple[Pin, str | None]] = []  # the nodes being searched, each with the edge taken from it
        on_path: dict[Pin, int] = {}
        stack = [(root, iter(edges.get(root, ())))]
        on_path[root] = 0
        while stack:
            node, todo = stack[-1]
            step = next(todo, None)
            if step is None:
                stack.pop()
                del on_path[node]
                done.add(node)
                if path:
                    path.pop()
                continue
            nxt, label = step
            if nxt in on_path:
                cycle = [*path, (node, label)]
                return cycle[on_path[nxt]:]
            if nxt in done:
                continue
            path.append((node, label))
            on_path[nxt] = len(path)
            stack.append((nxt, iter(edges.get(nxt, ()))))
    return None
