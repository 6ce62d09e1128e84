"""Batched trials (``logicbots.batched``, ``logicbots.world.batch``): every trial exactly as it runs alone."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from logicbots.batched import run_trials_batched
from logicbots.experiment import run_trial
from logicbots.lang import load_netlist
from logicbots.resources import resolve_netlist
from logicbots.run import Simulation
from logicbots.world import default_scenario
from logicbots.world.backends import NumpySensing, ScalarSensing
from logicbots.world.batch import BatchWorld
from logicbots.world.scalar import SCALAR_BELOW
from logicbots.world.world import World
from logicbots.sweep.arbiters import Arbiter

AGF = str(resolve_netlist("avoid_goal_find"))
SUB = str(resolve_netlist("subsumption"))


def job(netlist: str, robots: int, seed: int, steps: int) -> dict:
    return dict(netlist_path=netlist, scenario_path=None, robots=robots, seed=seed, steps=steps)


def test_batched_results_equal_lone_trials_and_come_as_each_finishes():
    jobs = [job(AGF, 5, 1, 400), job(AGF, 5, 2, 400), job(AGF, 7, 3, 150), job(SUB, 12, 4, 150),
            job(AGF, 17, 5, 100), job(AGF, 3, 6, 0), job(AGF, 9, 7, 400), job(SUB, 6, 9, 450),
            job(AGF, 1, 10, 50)]
    got = list(run_trials_batched(jobs, batch=5))  # two batches, the second of four
    assert sorted(p for p, _ in got) == list(range(len(jobs)))
    for position, result in got:
        assert result == run_trial(**jobs[position]), position
    first = [p for p, _ in got[:5]]  # the first batch: each trial yielded when it finishes
    assert [r["steps"] for _, r in got[:5]] == sorted(r["steps"] for _, r in got[:5]) and set(first) == set(range(5))
    assert any(r["finished"] for _, r in got) and not all(r["finished"] for _, r in got)
    assert any(r["steps"] > 404 for _, r in got)  # the Fig 6 reading at step 404 is compared too


def test_every_tick_of_every_arena_equals_its_lone_run():
    # Arenas of different sizes, netlists and noise, one above SCALAR_BELOW (sensed by its own numpy back end).
    big = SCALAR_BELOW + 2
    cases = [(AGF, 5, 11), (SUB, 8, 12), (AGF, 13, 13), (AGF, big, 14), (SUB, 2, 15)]
    netlists = {AGF: load_netlist(AGF), SUB: load_netlist(SUB)}
    order = [AGF, SUB]
    base = default_scenario()
    worlds, groups, lone = [], [], []
    for path, n, seed in cases:
        # One arena with a scenario-wide sensor noise: its noise rows differ from the others'.
        scenario = (replace(base, noise=0.02) if seed == 13 else base).with_robots(n)
        worlds.append(World(scenario, np.random.default_rng(seed)))
        groups.append(np.full(n, order.index(path)))
        lone.append(Simulation(scenario, [netlists[path]], np.random.default_rng(seed)))
    assert isinstance(worlds[3].sensor, NumpySensing) and isinstance(worlds[0].sensor, ScalarSensing)
    batch = BatchWorld(worlds, groups)
    sim = Simulation(base, [netlists[p] for p in order], None, world=batch)
    for tick in range(60):
        record = sim.tick()
        lone_records = [s.tick() for s in lone]
        for k, (s, r) in enumerate(zip(lone, lone_records)):
            assert worlds[k].state_hash() == s.world.state_hash(), (tick, k)
            c = sim.controllers[order.index(cases[k][0])]
            lanes = np.flatnonzero(batch.arena_of[c.robots] == k)
            assert np.array_equal(record.readings[order.index(cases[k][0])][:, lanes], r.readings[0])
            assert np.array_equal(record.bits[order.index(cases[k][0])][:, lanes], r.bits[0])
            assert np.array_equal(record.left[batch.base[k]:batch.base[k + 1]], r.left)
        if tick == 30:
            batch.retire([1])  # an arena leaves: the others go on as alone
            lone[1] = None
            lone = [s for s in lone if s is not None]
            worlds.pop(1)
            cases.pop(1)
            break
    # After the retirement: the remaining arenas still equal their lone runs.
    kept = [k for k in range(len(batch.worlds)) if batch.active[k]]
    for tick in range(20):
        sim.tick()
        for s in lone:
            s.tick()
        for k, s in zip(kept, lone):
            assert batch.worlds[k].state_hash() == s.world.state_hash(), (tick, k)
    assert batch.worlds[1].tick == 31  # the retired arena stopped


def test_jobs_that_cannot_be_batched_are_refused():
    with pytest.raises(ValueError, match="chips"):
        list(run_trials_batched([job(AGF, 5, 1, 10) | {"chips": ("pal/avoid_goal_find.jed",)}]))
    with pytest.raises(ValueError, match="batch must be"):
        list(run_trials_batched([job(AGF, 5, 1, 10)], batch=0))


def test_arenas_each_with_its_own_netlist_share_one_sensing_pass():
    # One arbiter per trial means one netlist object per arena: equal sensor lists are still read
    # in one lane pass, and every arena still runs as alone.
    base = default_scenario()
    cases = [(5, 21), (7, 22), (6, 23)]
    netlists = [load_netlist(AGF) for _ in cases]  # equal, but distinct objects
    worlds = [World(base.with_robots(n), np.random.default_rng(seed)) for n, seed in cases]
    batch = BatchWorld(worlds, [np.full(n, k) for k, (n, _) in enumerate(cases)])
    sim = Simulation(base, netlists, None, world=batch)
    lone = [Simulation(base.with_robots(n), [load_netlist(AGF)], np.random.default_rng(seed)) for n, seed in cases]
    for tick in range(40):
        sim.tick()
        for k, s in enumerate(lone):
            s.tick()
            assert worlds[k].state_hash() == s.world.state_hash(), (tick, k)
    assert len(sim.controllers) == 3 and len(batch._passes) == 1


def test_mixed_populations_from_a_scenario_file(tmp_path):
    # Two groups running different netlists in every arena: the batch's controllers span arenas and groups.
    path = tmp_path / "mixed.yaml"
    path.write_text(f"robots:\n  - {{netlist: {AGF}, count: 3}}\n  - {{netlist: {SUB}, count: 2}}\n", encoding="utf-8")
    jobs = [dict(netlist_path=None, scenario_path=str(path), robots=n, seed=s, steps=120)
            for n, s in ((None, 31), (7, 32), (4, 33))]
    for position, result in run_trials_batched(jobs):
        assert result == run_trial(**jobs[position]), position


ALN = str(resolve_netlist("aln_box_pushing"))
TEACHER = str(resolve_netlist("arbiters/priority"))


def test_trials_with_their_own_aln_arbiters_equal_their_lone_runs():
    # Every trial its own arbiter (qualities 32 down to 22, each from its own seed): one ROM controller
    # runs them all as lanes, and every result equals the trial run alone with its real ALN netlist.
    jobs = [dict(job(ALN, n, seed, 450), aln=Arbiter(TEACHER, "arb", q, seed))
            for n, seed, q in [(5, 1, 32), (7, 2, 31), (6, 3, 27), (9, 4, 22), (5, 5, 25), (15, 6, 29), (13, 8, 32)]]
    jobs.append(job(ALN, 6, 7, 450))  # the shipped 32/32 arbiter as its part line reads it, in the same batch
    got = dict(run_trials_batched(jobs))
    assert sorted(got) == list(range(len(jobs)))
    for position, result in got.items():
        assert result == run_trial(**jobs[position]), position
    assert {r.get("aln_quality") for r in got.values()} == {32, 31, 27, 22, 25, 29, None}
    assert any(r["finished"] for r in got.values()) and not all(r["finished"] for r in got.values())


@pytest.mark.parametrize("quality,seed", [(32, 0), (30, 8), (26, 3), (22, 19)])
def test_an_arbiters_rom_holds_the_truth_table_of_its_net_file(quality, seed, tmp_path):
    from logicbots.sim.truthtable import truth_table
    from logicbots.sweep.arbiters import arbiter_text, rom_shape, rom_words

    a = Arbiter(TEACHER, "arb", quality, seed)
    path = tmp_path / "arb.net"
    path.write_text(arbiter_text(a))
    table = truth_table(load_netlist(path))
    shape = rom_shape(a)
    assert tuple(table.result_names) == shape.outputs and tuple(table.source_names) == shape.inputs
    words = rom_words(a).reshape(len(shape.outputs), shape.addresses)
    assert np.array_equal(words, table.columns().astype(bool))


@given(st.lists(st.tuples(st.integers(1, 9), st.booleans(), st.integers(0, 2**32 - 1)), min_size=1, max_size=6))
@settings(max_examples=60, deadline=None)
def test_random_bits_of_many_runs_are_each_runs_own_draws(runs):
    # The batch draws every arena's random bits into one buffer; each must be the bits, and leave
    # the generator where, drawing alone would (an idle run: zeros, nothing drawn).
    from logicbots.sim.compiled import draw_random_bits, draw_random_bits_runs

    netlist = load_netlist(SUB)
    ours = [(np.random.default_rng(seed), n, idle) for n, idle, seed in runs]
    alone = [(np.random.default_rng(seed), n, idle) for n, idle, seed in runs]
    got = draw_random_bits_runs(netlist, [(None if idle else g, n) for g, n, idle in ours])
    want = np.concatenate([np.zeros((len(netlist.rand_nets), n), dtype=bool) if idle else draw_random_bits(netlist, g, n)
                           for g, n, idle in alone], axis=1)
    assert np.array_equal(got, want)
    assert [g.random() for g, _, _ in ours] == [g.random() for g, _, _ in alone]
