"""Trained arbiters pinned by hash, so that making training faster cannot change what it trains.

Every arbiter a sweep uses, and every file ``train-aln`` writes, is a
function of its seed: the random draws in their order, the trees, the
epochs and the degrade path.  A change that keeps the tests of what
training *reaches* (32/32, exactly K) can still change *which* arbiter it
reaches, and with it every sweep result.  These hashes are of the ``.net``
text plus each bit's epochs and restarts and the degrade steps, recorded
before the trainer was optimised; a deliberate change to the procedure
must re-record them and say so.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from logicbots.aln.data import from_teacher
from logicbots.aln.netfile import arbiter_text
from logicbots.aln.train import train_to_quality
from logicbots.lang import load_netlist

ARBITERS = Path(__file__).resolve().parents[1] / "netlists" / "arbiters"

#: (teacher, seed, quality or None for as trained, train_to_quality options, sha256 prefix)
PINNED = [
    ("priority", 0, 32, {}, "4d2e4bdbf24efd21"),
    ("priority", 0, 29, {}, "df22d675715198c1"),
    ("priority", 0, 22, {}, "dca38d2328d88845"),
    ("priority", 7, 26, {}, "ba66f2a74de6d999"),
    # 32 leaves: seed 2 restarts a stalled tree once
    ("priority", 2, 31, {"leaves": 32}, "ab8c5dee9f5d7746"),
    ("priority", 1, 27, {"leaves": 32, "forest": 3}, "f76d80d2888ed42e"),
    ("priority", 2, 30, {"cmax": 3}, "89b540a7c8ea2c57"),
    ("priority10", 0, None, {"leaves": 512, "cmax": 5}, "678a1d774d707a4f"),
]


@pytest.mark.parametrize("teacher, seed, k, options, digest", PINNED)
def test_a_seed_trains_the_arbiter_it_always_trained(teacher, seed, k, options, digest):
    netlist = load_netlist(ARBITERS / f"{teacher}.net")
    data = from_teacher(netlist)
    arbiter = train_to_quality(data, data, k, seed=seed, **options)
    record = arbiter_text(arbiter, netlist, []) + repr(([(b.epochs, b.restarts) for b in arbiter.bits],
                                                        arbiter.degrade_steps))
    assert hashlib.sha256(record.encode()).hexdigest()[:16] == digest
