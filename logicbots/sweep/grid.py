"""Which trials a sweep runs: cells, their job keys and every trial's seed.

A grid is netlists × ALN qualities (when the controller takes an arbiter,
:mod:`logicbots.sweep.arbiters`) × robot counts × the scenario axes
(``box.friction``, any key path) × trial indices.  Each trial is a :class:`Job`: the cell it belongs
to (axis -> value, always with ``netlist`` and ``robots``), its index in the
cell, its seed, and the :func:`~logicbots.sweep.trial.run_trial` arguments.
The pair (cell, trial index) is the job's key: a results store holds at most
one row per key, and a resumed sweep runs exactly the keys it lacks.

Seeds (:func:`trial_seed`) come from (base seed, netlist name, robots, trial
index) — the scheme ``logicbots experiment`` has always used, so its results
do not change.  Our choice for the other axes: they do not enter the seed, so
the cells of one population differ only in the value swept (paired trials,
as the experiment's switch variants are), and a difference between cells is
the parameter's, not the dice's.
"""

from __future__ import annotations

import itertools
import json
import os
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..resources import shipped_name
from ..world.overrides import Override, scenario_with
from .arbiters import AlnAxis


def trial_seed(base: int, netlist: str, robots: int, trial: int) -> int:
    """A 32-bit seed from (base, netlist name, robots, trial) via SeedSequence."""
    key = zlib.crc32(Path(netlist).name.encode("utf-8"))
    ss = np.random.SeedSequence([base, key, robots, trial])
    return int(ss.generate_state(1, dtype=np.uint32)[0])


def portable_path(path: str | os.PathLike | None) -> str | None:
    """``path`` relative to the working directory when it lies inside it, else as given.

    Reports record which files they ran; an absolute path would tie a committed
    result to one machine's checkout.  A shipped file outside the working
    directory is recorded as ``netlists/NAME.net``, which names it from any folder.
    """
    if path is None:
        return None
    full, here = os.path.abspath(path), os.getcwd()
    if os.path.commonpath([full, here]) == here:
        return os.path.relpath(full, here)
    return shipped_name(path) or os.fspath(path)


@dataclass(frozen=True)
class Job:
    """One trial of a grid: its cell, index, seed and ``run_trial`` arguments."""

    #: position in grid order (netlist, robots, scenario axes, trial)
    index: int
    #: the cell's parameters: ``netlist`` (its label), ``robots``, then each scenario axis
    cell: tuple[tuple[str, Any], ...]
    trial: int
    seed: int
    #: keyword arguments of :func:`logicbots.sweep.trial.run_trial`
    kwargs: dict

    @property
    def params(self) -> dict[str, Any]:
        """The cell as a dict, axis -> value."""
        return dict(self.cell)

    @property
    def cell_key(self) -> str:
        """The cell as canonical JSON: with the trial index, the job's unique key in a store."""
        return cell_key(self.params)


def cell_key(params: dict[str, Any]) -> str:
    """Canonical JSON of a cell's parameters (sorted keys, no spaces)."""
    return json.dumps(params, sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True)
class Grid:
    """Every netlist × robot count × scenario-axis value × trial index."""

    netlists: tuple[str, ...]
    #: robot counts; None: the scenario's own population (its groups and poses as written)
    robots: tuple[int, ...] | None
    trials: int
    steps: int
    base_seed: int = 0
    scenario: str | None = None
    #: a name per netlist for reports and cells (default: its file name)
    labels: tuple[str, ...] | None = None
    #: seed every netlist's trials from this name instead of its own (paired variants)
    seed_key: str | None = None
    #: per netlist, the fuse maps its robots run from (``--chip``; empty: the netlist itself)
    chips: tuple[tuple[str, ...], ...] | None = None
    #: scenario axes: (key path, the overrides of its values), swept in this order
    axes: tuple[tuple[str, tuple[Override, ...]], ...] = ()
    #: the ``aln_quality`` axis: each trial's controller takes an arbiter of that quality
    aln: AlnAxis | None = None
    #: per netlist, the switches set on it, (constant wire, 0 or 1) pairs (an experiment's variants; empty: as written)
    switches: tuple[tuple[tuple[str, int], ...], ...] | None = None

    def record(self) -> dict:
        """The grid as a report records it, its paths made portable (:func:`portable_path`).

        The scenario and ALN axes appear only when the grid has them, so an
        experiment's record is what it was before they existed; a netlist's
        switches follow its path, ``netlists/subsumption.net [monitor_on=0 cycle_on=0]``.
        """
        chips = {"chips": [[portable_path(c) for c in cs] for cs in self.chips]} if self.chips else {}
        axes = {"axes": {key: [o.value for o in values] for key, values in self.axes}} if self.axes else {}
        aln = {"aln": self.aln.__dict__ | {"teacher": portable_path(self.aln.teacher)}} if self.aln else {}
        switches = self.switches or ((),) * len(self.netlists)
        return {k: v for k, v in self.__dict__.items() if k not in ("chips", "axes", "aln", "switches")} | chips | axes | aln | {
            "netlists": [portable_path(nl) + (f" [{' '.join(f'{k}={v}' for k, v in sw)}]" if sw else "")
                         for nl, sw in zip(self.netlists, switches)],
            "scenario": portable_path(self.scenario),
        }

    def label(self, k: int) -> str:
        """Netlist ``k``'s name in cells and reports."""
        return self.labels[k] if self.labels else Path(self.netlists[k]).name

    def jobs(self) -> list[Job]:
        """Every trial: netlist by netlist, then ALN quality, robots, the scenario axes in order, trial."""
        out: list[Job] = []
        qualities = self.aln.qualities if self.aln else (None,)
        for k, nl in enumerate(self.netlists):
            label = self.label(k)
            chips = {"chips": self.chips[k]} if self.chips and self.chips[k] else {}
            switches = {"switches": dict(self.switches[k])} if self.switches and self.switches[k] else {}
            for q in qualities:
                for n in self.robots if self.robots is not None else (None,):
                    for combo in itertools.product(*(values for _, values in self.axes)):
                        overrides = tuple(combo)
                        robots = n if n is not None else scenario_with(self.scenario, overrides).n_robots
                        cell = ((("netlist", label),) + ((("aln_quality", q),) if self.aln else ())
                                + (("robots", robots),) + tuple((o.key, o.value) for o in overrides))
                        for t in range(self.trials):
                            seed = trial_seed(self.base_seed, self.seed_key or label, robots, t)
                            kwargs = dict(netlist_path=nl, scenario_path=self.scenario, robots=n, seed=seed,
                                          steps=self.steps) | chips | switches | ({"overrides": overrides} if overrides else {})
                            if self.aln and q is not None:
                                kwargs["aln"] = self.aln.arbiter(q, seed, self.base_seed)
                            out.append(Job(len(out), cell, t, seed, kwargs))
        return out


__all__ = ["Grid", "Job", "cell_key", "portable_path", "trial_seed"]
