"""``logicbots sweep``: one SQLite row per trial, a unique key per trial, the spec checked on resume."""

from __future__ import annotations

import io
import json
import sqlite3
import sys
from pathlib import Path

import pytest

from logicbots.cli import main
from logicbots.experiment import run_trial as experiment_trial
from logicbots.sweep.executors import Batched, Pool, Serial
from logicbots.sweep.grid import trial_seed
from logicbots.sweep.spec import normalised, parse_spec
from logicbots.sweep.store import open_store, read_rows, without

SPEC = """\
netlist: subsumption
grid:
  robots: [2, 3]
  box.friction: [10, 30]
trials: 2
steps: 50
seed: 4
"""


@pytest.fixture
def spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "spec.yaml"
    path.write_text(SPEC)
    return path


def test_a_sweep_records_one_row_per_trial_with_its_parameters_and_seed(spec_file, tmp_path, capsys):
    out = tmp_path / "r.sqlite"
    assert main(["sweep", str(spec_file), "-o", str(out), "--workers", "1"]) == 0
    captured = capsys.readouterr()
    rows = read_rows(out)
    assert len(rows) == 2 * 2 * 2
    assert {(r["robots"], r["box.friction"], r["trial"]) for r in rows} == {
        (n, f, t) for n in (2, 3) for f in (10, 30) for t in (0, 1)}
    for r in rows:
        assert r["netlist"] == "subsumption.net"
        assert r["seed"] == trial_seed(4, "subsumption.net", r["robots"], r["trial"])  # the experiment's seeds
        result = json.loads(r["result"])
        assert (r["finished"], r["steps"], r["box_travel"]) == (result["finished"], result["steps"],
                                                                 result["box_displacement"])
        assert json.loads(r["events"]) == result["events"]
        assert r["wall_time"] > 0 and r["code_version"].startswith("0.")
    # the default friction is the experiment's world: the same trial, number for number
    plain = json.loads(next(r["result"] for r in rows if r["box.friction"] == 30 and r["robots"] == 3))
    assert plain == experiment_trial(str(Path(__file__).parent.parent / "netlists" / "subsumption.net"),
                                     None, 3, plain["seed"], 50)
    # stdout: the cell table only
    lines = captured.out.strip().splitlines()
    assert lines[0].split()[:3] == ["netlist", "robots", "box.friction"] and len(lines) == 1 + 4
    assert "8 trials (8 run now" in captured.err


def test_the_store_refuses_a_second_row_for_a_trial(tmp_path):
    spec = parse_spec(SPEC, str(tmp_path / "s.yaml"))
    job = spec.grid.jobs()[0]
    with open_store(tmp_path / "r.sqlite", normalised(spec), spec.axes, resume=False) as store:
        result = {"finished": False, "steps": 50, "box_displacement": 0.0, "events": {}}
        store.add(job, result, 0.1, "v")
        with pytest.raises(sqlite3.IntegrityError):
            store.add(job, result, 0.1, "v")
        assert len(store.rows()) == 1


def test_an_existing_file_is_refused_without_resume_and_a_changed_spec_with_it(spec_file, tmp_path, capsys):
    out = tmp_path / "r.sqlite"
    assert main(["sweep", str(spec_file), "-o", str(out), "--workers", "1"]) == 0
    capsys.readouterr()
    assert main(["sweep", str(spec_file), "-o", str(out), "--workers", "1"]) == 1
    assert capsys.readouterr().err.strip() == (
        f"error: {out} already exists: give --resume to continue that sweep, or choose another file")
    spec_file.write_text(SPEC.replace("trials: 2", "trials: 3").replace("[10, 30]", "[10, 20]"))
    assert main(["sweep", str(spec_file), "-o", str(out), "--resume"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {out} was made by another spec; --resume continues only the same sweep: ")
    assert err.endswith("sweep: grid.box.friction: [10, 30] -> [10, 20]; trials: 2 -> 3")
    spec_file.write_text(SPEC)
    assert main(["sweep", str(spec_file), "-o", str(out), "--resume", "--seed", "5"]) == 1
    assert "seed: 4 -> 5" in capsys.readouterr().err
    assert len(read_rows(out)) == 8  # nothing added, nothing lost


def test_a_changed_netlist_file_is_a_changed_spec(tmp_path, capsys):
    net = tmp_path / "mine.net"
    net.write_text((Path(__file__).parent.parent / "netlists" / "subsumption.net").read_text())
    spec = tmp_path / "spec.yaml"
    spec.write_text("netlist: mine.net\ngrid:\n  robots: [2]\ntrials: 1\nsteps: 5\n")
    out = tmp_path / "r.sqlite"
    assert main(["sweep", str(spec), "-o", str(out), "--workers", "1"]) == 0
    net.write_text(net.read_text() + "\n# edited\n")
    assert main(["sweep", str(spec), "-o", str(out), "--resume"]) == 1
    assert "netlist_sha256: " in capsys.readouterr().err


def test_a_file_that_is_not_a_results_file_is_refused(spec_file, tmp_path, capsys):
    out = tmp_path / "notes.sqlite"
    out.write_text("not a database\n")
    assert main(["sweep", str(spec_file), "-o", str(out), "--resume"]) == 1
    assert capsys.readouterr().err.startswith(f"error: {out}: not a sweep results file")
    assert out.read_text() == "not a database\n"


def test_resume_runs_only_the_missing_trials(spec_file, tmp_path, capsys):
    whole, part = tmp_path / "whole.sqlite", tmp_path / "part.sqlite"
    assert main(["sweep", str(spec_file), "-o", str(whole), "--workers", "1"]) == 0
    spec = parse_spec(SPEC, str(spec_file))
    with open_store(part, normalised(spec), spec.axes, resume=False) as store:  # three trials done, then stopped
        from logicbots.sweep.runner import record

        record(spec.grid.jobs()[2:5], store, Serial())
    capsys.readouterr()
    assert main(["sweep", str(spec_file), "-o", str(part), "--resume", "--workers", "1"]) == 0
    assert "8 trials (5 run now" in capsys.readouterr().err
    assert without(read_rows(part), "id", "wall_time") == without(read_rows(whole), "id", "wall_time")


def test_the_pool_and_batches_give_the_rows_one_process_gives(spec_file, tmp_path):
    spec = parse_spec(SPEC, str(spec_file))
    got = {}
    for name, executor in (("serial", Serial()), ("pool", Pool(2)), ("batched", Batched(1, batch=3)),
                           ("batched-pool", Batched(2))):
        with open_store(tmp_path / f"{name}.sqlite", normalised(spec), spec.axes, resume=False) as store:
            from logicbots.sweep.runner import record

            record(spec.grid.jobs(), store, executor)
        got[name] = without(read_rows(tmp_path / f"{name}.sqlite"), "id", "wall_time")
    assert got["serial"] == got["pool"] == got["batched"] == got["batched-pool"] and len(got["pool"]) == 8


def test_bad_options_are_refused_before_any_trial(spec_file, tmp_path, capsys):
    out = tmp_path / "r.sqlite"
    for extra, message in ((["--workers", "0"], "--workers must be from 1 to"),
                           (["--workers", "100000"], "--workers must be from 1 to"),
                           (["--seed", "-1"], "--seed must be >= 0, got -1"),
                           (["--workers", "2", "--cluster", "tcp://127.0.0.1:1"], "--workers is for a local run")):
        assert main(["sweep", str(spec_file), "-o", str(out), *extra]) == 1
        assert message in capsys.readouterr().err
    assert main(["sweep", str(spec_file), "-o", str(tmp_path / "no" / "r.sqlite")]) == 1
    assert "no such folder" in capsys.readouterr().err
    assert main(["sweep", str(spec_file), "-o", str(spec_file)]) == 1
    assert "it is the input" in capsys.readouterr().err
    assert not out.exists()


class _Terminal(io.StringIO):
    """A stderr that says it is a terminal, so the progress bar draws."""

    def isatty(self) -> bool:
        return True


def test_progress_goes_to_a_terminals_stderr_and_stdout_has_only_the_table(spec_file, tmp_path, capsys, monkeypatch):
    err = _Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    assert main(["sweep", str(spec_file), "-o", str(tmp_path / "r.sqlite"), "--workers", "1"]) == 0
    drawn = err.getvalue()
    assert "\rsweep [" in drawn and "8/8" in drawn and "/s " in drawn and "ETA" in drawn
    assert "not finished" in drawn
    out = capsys.readouterr().out
    assert out.startswith("netlist") and "sweep [" not in out


def test_the_same_sweep_resumes_from_another_working_folder(tmp_path, capsys, monkeypatch):
    (tmp_path / "mine.net").write_text((Path(__file__).parent.parent / "netlists" / "subsumption.net").read_text())
    (tmp_path / "spec.yaml").write_text("netlist: mine.net\ngrid:\n  robots: [2]\ntrials: 3\nsteps: 5\n")
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "spec.yaml", "-o", "r.sqlite", "--workers", "1"]) == 0
    db = sqlite3.connect(tmp_path / "r.sqlite")
    assert json.loads(dict(db.execute("SELECT key, value FROM meta"))["files"])["netlists"] == ["mine.net"]
    db.execute("DELETE FROM trials WHERE trial = 2")
    db.commit()
    db.close()
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    capsys.readouterr()
    assert main(["sweep", "../spec.yaml", "-o", "../r.sqlite", "--resume", "--workers", "1"]) == 0
    assert "3 trials (1 run now" in capsys.readouterr().err


def test_a_results_file_records_its_versions_and_refuses_to_resume_under_another_physics(spec_file, tmp_path, capsys):
    import json
    import sqlite3

    from logicbots.provenance import provenance

    out = tmp_path / "r.sqlite"
    assert main(["sweep", str(spec_file), "-o", str(out), "--workers", "1"]) == 0
    db = sqlite3.connect(out)
    recorded = json.loads(db.execute("SELECT value FROM meta WHERE key = 'provenance'").fetchone()[0])
    assert recorded["pymunk"] == provenance()["pymunk"] and recorded["chipmunk"] == provenance()["chipmunk"]
    with db:
        db.execute("UPDATE meta SET value = ? WHERE key = 'provenance'", (json.dumps(recorded | {"pymunk": "7.3.1"}),))
    db.close()
    capsys.readouterr()
    assert main(["sweep", str(spec_file), "-o", str(out), "--resume", "--workers", "1"]) == 1
    assert f"pymunk 7.3.1 -> {provenance()['pymunk']}" in capsys.readouterr().err


@pytest.mark.parametrize("workers", [1, 2])
def test_batches_report_their_work_done_as_they_tick(spec_file, workers):
    # What the progress bar follows when batched: the batches' ticks over their step limits, over all
    # shares, rising to 1.0 (the trials themselves come in bursts, the slow ones last).
    spec = parse_spec(SPEC, str(spec_file))
    executor = Batched(workers, batch=3)
    seen: list[float] = []
    executor.on_work = seen.append
    assert len(list(executor.run(spec.grid.jobs()))) == 8
    assert seen and seen[-1] == 1.0 and all(0.0 <= a <= b <= 1.0 for a, b in zip(seen, seen[1:]))
