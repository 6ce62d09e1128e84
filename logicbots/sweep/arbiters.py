"""ALN arbiters of a given quality, made for a trial and put into its controller's ``part`` line.

The paper's Tables 2 and 3 vary the arbiter's quality (32/32 down to 22/32)
over populations.  A sweep's ``aln_quality`` axis makes each trial's arbiter
here: trained on the teacher's full truth table from a seed, then degraded to
exactly K right patterns — the procedure and seed scheme of ``logicbots
train-aln --seed S --quality K`` (:mod:`logicbots.aln.train`), so any
trial's arbiter can be written out and inspected with that command.  The
arbiter's text goes to a temporary file that the controller's ``part`` line
reads instead of its own (``load_netlist(parts=...)``).

Which seed trains it is the spec's choice (``aln.arbiters``):

* ``per-trial`` — the trial's own seed: every trial has its own arbiter, so a
  cell's failures average over arbiters as well as worlds;
* ``per-quality`` — the base seed: one arbiter per quality, shared by every
  trial and population at that quality.

The paper does not say which it did.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from typing import Iterator

import numpy as np

from ..aln.data import TrainingSet, check_teacher, from_teacher
from ..aln.netfile import arbiter_text as netfile_text
from ..aln.rom import RomShape, rom_values
from ..aln.train import TrainedArbiter, TrainingError, outputs, train_to_quality
from ..errors import LogicbotsError
from ..ir import Netlist
from ..lang import load_netlist

#: How a spec's ``aln.arbiters`` makes arbiters (see the module docstring).
PER_TRIAL, PER_QUALITY = "per-trial", "per-quality"


@dataclass(frozen=True)
class Arbiter:
    """One arbiter to make: its teacher, quality and training seed, and the part it goes into."""

    #: the teacher netlist file whose truth table it is trained on
    teacher: str
    #: the controller's ``part`` name it replaces
    part: str
    quality: int
    seed: int
    leaves: int = 128
    forest: int = 1
    cmax: int = 1


@dataclass(frozen=True)
class AlnAxis:
    """A grid's ``aln_quality`` axis: the qualities swept and how each trial's arbiter is made."""

    qualities: tuple[int, ...]
    teacher: str
    part: str
    #: :data:`PER_TRIAL` or :data:`PER_QUALITY`
    arbiters: str = PER_TRIAL
    leaves: int = 128
    forest: int = 1
    cmax: int = 1

    def arbiter(self, quality: int, trial_seed: int, base_seed: int) -> Arbiter:
        """The arbiter of a trial at ``quality``: trained from its own seed, or the base seed (one per quality)."""
        seed = trial_seed if self.arbiters == PER_TRIAL else base_seed
        return Arbiter(self.teacher, self.part, quality, seed, self.leaves, self.forest, self.cmax)


@lru_cache(maxsize=64)
def _teacher(path: str) -> tuple[Netlist, TrainingSet]:
    """The teacher netlist and its whole truth table as training data (read once per process)."""
    teacher = load_netlist(path)
    check_teacher(teacher)
    return teacher, from_teacher(teacher)


@lru_cache(maxsize=64)
def trained(a: Arbiter) -> TrainedArbiter:
    """The arbiter trained and degraded to its quality (``train-aln``'s procedure for the same seed and quality).

    Cached: with ``per-quality`` a worker reuses one arbiter for every trial of a quality.
    """
    _, data = _teacher(a.teacher)
    try:
        return train_to_quality(data, data, a.quality, seed=a.seed, leaves=a.leaves, forest=a.forest, cmax=a.cmax)
    except TrainingError as err:
        raise LogicbotsError(f"aln_quality {a.quality}, arbiter seed {a.seed}: {err}") from None


def arbiter_text(a: Arbiter) -> str:
    """The arbiter as ``.net`` text (``train-aln``'s file for the same seed and quality)."""
    teacher, _ = _teacher(a.teacher)
    comment = (f"ALN arbiter: logicbots train-aln {os.path.basename(a.teacher)} --seed {a.seed} --leaves {a.leaves} "
               f"--forest {a.forest} --cmax {a.cmax} --quality {a.quality}")
    return netfile_text(trained(a), teacher, [comment])


def rom_shape(a: Arbiter) -> RomShape:
    """The ROM that holds an arbiter of ``a``'s teacher and part (:mod:`logicbots.aln.rom`)."""
    return RomShape.of(a.part, _teacher(a.teacher)[0])


def rom_words(a: Arbiter) -> np.ndarray:
    """The arbiter's truth table as the ROM pins' bits (:func:`logicbots.aln.rom.rom_values`).

    Read from the trained trees' masks over every row, the function its
    ``.net`` text compiles to (tested: the text's truth table is the same).
    """
    teacher, data = _teacher(a.teacher)
    shape = rom_shape(a)
    arbiter = trained(a)
    if tuple(bit.name for bit in arbiter.bits) != shape.outputs:
        raise ValueError(f"arbiter bits {[bit.name for bit in arbiter.bits]} are not the teacher's outputs {shape.outputs}")
    return rom_values(shape, outputs(arbiter, data.n_inputs, list(range(shape.addresses))))


@contextmanager
def arbiter_parts(a: Arbiter | None) -> Iterator[dict[str, str] | None]:
    """``parts`` for ``load_netlist``: the arbiter's part name -> a temporary file of its text (None: no arbiter)."""
    if a is None:
        yield None
        return
    with tempfile.TemporaryDirectory(prefix="logicbots-arbiter-") as folder:
        path = os.path.join(folder, f"aln_{a.quality}_{a.seed}.net")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(arbiter_text(a))
        yield {a.part: path}


__all__ = ["PER_QUALITY", "PER_TRIAL", "AlnAxis", "Arbiter", "arbiter_parts", "arbiter_text", "rom_shape", "rom_words",
           "trained"]
