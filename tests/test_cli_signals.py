"""SIGTERM and Ctrl-C: the command stops, its worker processes end, and no output file is replaced.

Each test starts ``logicbots`` in a subprocess and reads ``/proc`` (Linux) for
its worker processes; the waits are upper bounds, not timings.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from logicbots.cli import STATUS_INTERRUPTED, STATUS_TERMINATED

ROOT = Path(__file__).resolve().parent.parent
AGF = str(ROOT / "netlists" / "avoid_goal_find.net")
pytestmark = pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads /proc for child processes")


def children(pid: int) -> list[int]:
    """Live (not zombie) processes whose parent is ``pid``."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                state, ppid = f.read().rsplit(")", 1)[1].split()[:2]
        except OSError:
            continue  # ended while we looked
        if int(ppid) == pid and state != "Z":
            out.append(int(entry))
    return out


def alive(pids: list[int]) -> list[int]:
    gone = []
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                    gone.append(pid)
        except OSError:
            gone.append(pid)
    return [p for p in pids if p not in gone]


def wait_for(condition, limit: float = 60.0) -> None:
    end = time.monotonic() + limit
    while not condition():
        if time.monotonic() > end:
            raise AssertionError("condition not reached")
        time.sleep(0.05)


def start(*args: str, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "logicbots", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def sweep(out: Path) -> list[str]:
    return ["experiment", "box-push", "--netlists", AGF, "--robots", "5", "--seeds", "40", "--steps", "1000",
            "--workers", "2", "-o", str(out)]


@pytest.mark.parametrize(("send", "status", "message"), [
    ("term", STATUS_TERMINATED, "terminated (SIGTERM): a file not finished keeps its old contents; a sweep's results keep every finished trial\n"),
    ("int", STATUS_INTERRUPTED, "interrupted\n"),
])
def test_a_stopped_experiment_ends_its_workers_and_writes_nothing(tmp_path, send, status, message):
    out = tmp_path / "results"
    proc = start(*sweep(out), start_new_session=True)
    try:
        wait_for(lambda: len(children(proc.pid)) >= 2)
        workers = children(proc.pid)
        if send == "term":
            proc.send_signal(signal.SIGTERM)
        else:  # Ctrl-C reaches the whole foreground process group
            os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        wait_for(lambda: not alive(workers), limit=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert (proc.returncode, err) == (status, message)
    assert not out.exists()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the parent-death signal is Linux's")
def test_workers_end_when_the_experiment_is_killed(tmp_path):
    proc = start(*sweep(tmp_path / "results"))
    try:
        wait_for(lambda: len(children(proc.pid)) >= 2)
        workers = children(proc.pid)
        proc.kill()  # SIGKILL: no handler runs in the parent
        proc.communicate(timeout=30)
        wait_for(lambda: not alive(workers), limit=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert alive(workers) == []


def test_sigterm_during_a_run_keeps_the_old_trace(tmp_path):
    trace = tmp_path / "old.jsonl"
    trace.write_bytes(b"the old trace\n")
    proc = start("simulate", AGF, "--steps", "100000", "--seed", "1", "--trace", str(trace))
    try:
        wait_for(lambda: len(os.listdir(tmp_path)) == 2)  # the trace's temporary file: the run has begun
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == STATUS_TERMINATED and "Traceback" not in err
    assert trace.read_bytes() == b"the old trace\n"
    assert os.listdir(tmp_path) == ["old.jsonl"]
