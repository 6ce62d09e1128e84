"""A sweep killed with SIGKILL mid-run continues with --resume and ends with exactly the rows of an uninterrupted run."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from logicbots.cli import main
from logicbots.sweep.store import read_rows, without

SPEC = """\
netlist: subsumption
grid:
  robots: [3, 4]
trials: 10
steps: 200
seed: 11
"""
TOTAL = 2 * 10


def committed_rows(path: Path) -> int:
    """Rows committed so far (0 before the table exists); read while the sweep writes."""
    if not path.exists():  # connecting would make the file, which the sweep then refuses as existing
        return 0
    try:
        db = sqlite3.connect(path, timeout=5)
        try:
            return db.execute("SELECT count(*) FROM trials").fetchone()[0]
        finally:
            db.close()
    except sqlite3.OperationalError:
        return 0


def start_sweep(spec: Path, out: Path, *options: str, quiet: bool = False) -> subprocess.Popen:
    """``logicbots sweep SPEC -o OUT --workers 2 OPTIONS`` as a child process (output piped, or dropped)."""
    where = subprocess.DEVNULL if quiet else subprocess.PIPE
    return subprocess.Popen([sys.executable, "-m", "logicbots", "sweep", str(spec), "-o", str(out), "--workers", "2",
                             *options], stdout=where, stderr=where)


def wait_until(ready, proc: subprocess.Popen, seconds: float = 120) -> None:
    """Poll ``ready()`` until it holds, the sweep ends, or ``seconds`` pass."""
    deadline = time.monotonic() + seconds
    while not ready() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)


@pytest.mark.slow
def test_kill_9_mid_sweep_then_resume_gives_the_uninterrupted_rows(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    killed, whole = tmp_path / "killed.sqlite", tmp_path / "whole.sqlite"
    # --batch 1: trials committed one by one, so the kill lands between rows (batched: the test below).
    proc = start_sweep(spec, killed, "--batch", "1", quiet=True)
    wait_until(lambda: committed_rows(killed) >= 3, proc)
    assert proc.poll() is None, "the sweep ended before it could be killed: give it more trials"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    at_kill = committed_rows(killed)
    assert 3 <= at_kill < TOTAL
    assert main(["sweep", str(spec), "-o", str(killed), "--resume", "--workers", "2"]) == 0
    assert f"{TOTAL} trials ({TOTAL - at_kill} run now" in capsys.readouterr().err
    assert main(["sweep", str(spec), "-o", str(whole), "--workers", "1"]) == 0
    got, want = read_rows(killed), read_rows(whole)
    assert len(got) == TOTAL
    assert without(got, "id", "wall_time") == without(want, "id", "wall_time")


def test_sigterm_keeps_the_finished_trials_and_says_how_to_go_on(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "r.sqlite"
    proc = start_sweep(spec, out, "--batch", "1")
    wait_until(lambda: committed_rows(out) >= 1, proc)
    assert proc.poll() is None, "the sweep ended before it could be stopped: give it more trials"
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 143
    kept = committed_rows(out)
    assert f"{out} keeps {kept} of {TOTAL} trials; run the same command with --resume to continue" in stderr.decode()
    assert stdout == b""  # no table of a sweep that did not finish
    assert 1 <= kept < TOTAL


def test_an_empty_file_left_before_the_tables_were_made_is_started_afresh(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC.replace("trials: 10", "trials: 1").replace("steps: 200", "steps: 5"))
    out = tmp_path / "r.sqlite"
    out.write_bytes(b"")
    assert main(["sweep", str(spec), "-o", str(out), "--resume", "--workers", "1"]) == 0
    assert "2 trials (2 run now" in capsys.readouterr().err


def _children(pid: int) -> list[int]:
    """Live processes whose parent is ``pid`` (Linux /proc)."""
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    state, ppid = f.read().rsplit(")", 1)[1].split()[:2]
            except OSError:
                continue
            if int(ppid) == pid and state != "Z":
                out.append(int(entry))
    return out


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads /proc for the worker processes")
def test_a_worker_killed_from_outside_is_one_error_line_and_the_rows_are_kept(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "r.sqlite"
    proc = start_sweep(spec, out, "--batch", "1")
    wait_until(lambda: committed_rows(out) >= 1, proc)
    workers = _children(proc.pid)
    assert proc.poll() is None and workers, "the sweep ended before a worker could be killed"
    os.kill(workers[0], signal.SIGKILL)  # as the OOM killer would
    _, stderr = proc.communicate(timeout=60)
    err = stderr.decode()
    assert proc.returncode == 1, err
    assert "Traceback" not in err
    assert "error: a worker process died (killed from outside, or out of memory)" in err
    assert f"{out} keeps {committed_rows(out)} of {TOTAL} trials; run the same command with --resume" in err


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads /proc for the worker processes")
def test_a_batched_worker_killed_mid_batch_is_one_error_line_and_the_rows_are_kept(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC.replace("steps: 200", "steps: 3000"))  # long batches: the kill comes mid-batch
    out = tmp_path / "r.sqlite"
    proc = start_sweep(spec, out)
    wait_until(lambda: len(_children(proc.pid)) >= 2, proc)
    time.sleep(1.0)  # the workers' batches under way
    workers = _children(proc.pid)
    assert proc.poll() is None and workers, "the sweep ended before a worker could be killed"
    os.kill(workers[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=120)
    err = stderr.decode()
    assert proc.returncode == 1, err
    assert "Traceback" not in err
    assert "error: a worker process died (killed from outside, or out of memory)" in err
    kept = committed_rows(out)
    assert f"{out} keeps {kept} of {TOTAL} trials; run the same command with --resume" in err
    assert kept < TOTAL
    assert main(["sweep", str(spec), "-o", str(out), "--resume", "--workers", "2"]) == 0
    assert f"{TOTAL} trials ({TOTAL - kept} run now" in capsys.readouterr().err
    whole = tmp_path / "whole.sqlite"
    assert main(["sweep", str(spec), "-o", str(whole), "--workers", "1"]) == 0
    assert without(read_rows(out), "id", "wall_time") == without(read_rows(whole), "id", "wall_time")
