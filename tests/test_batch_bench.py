"""The bench's batch section: structure and the checks it reports (no timing asserted)."""

from __future__ import annotations

from logicbots.bench import batch, suite


def test_batch_section_rows_and_checks(monkeypatch):
    monkeypatch.setattr(batch, "FLOOR_ROBOTS", (5, 40))
    monkeypatch.setattr(batch, "QUICK_TRIALS", (150, 30))  # 9 trials of the paper grid, 30 steps
    monkeypatch.setattr(batch, "SHARED_ROBOTS", 5)
    section = batch.batch_section(quick=True)
    assert section["not_run"] == []
    alone, batched = section["rows"]
    assert (alone["trials"], batched["trials"]) == ("one at a time", "batched")
    for row in (alone, batched):
        assert row["trials_per_s"] > 0 and row["robot_ticks_per_s"] > 0 and row["paper_grid_s_on_2_cores"] > 0
    assert "batched results equal one-at-a-time results, trial for trial: yes" in section["notes"]
    assert [(r["tick"], r["robots"]) for r in section["floor"]] == [("alone", 5), ("alone", 40), ("batch of 100 x 5", 500)]
    assert all(r["whole_over_floor"] > 0 for r in section["floor"])
    assert set(section["shared_space"]) == {"identical", "first_difference_tick", "arena", "ticks"}
    assert "batch" in [name for name, _ in suite.SECTIONS]


def test_a_shared_space_is_checked_tick_by_tick():
    # Two 19-robot arenas in one Space leave the lone trajectories (pymunk 7.4.0: at tick 153, the
    # second arena): the reason a batch keeps one Space per arena.
    got = batch.shared_space_check(ticks=400, robots=19)
    assert got["identical"] is False and 1 <= got["first_difference_tick"] <= 400 and got["arena"] in (0, 1)
