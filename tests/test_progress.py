"""The progress bar: count, rate, elapsed time and ETA, on a terminal only (scripted clock)."""

from __future__ import annotations

import io

from logicbots.cli.progress import Progress, clock_text


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_clock_text():
    assert clock_text(0) == "0:00"
    assert clock_text(59.9) == "0:59"
    assert clock_text(61) == "1:01"
    assert clock_text(3725) == "1:02:05"


def test_bar_shows_elapsed_and_eta_from_the_rate_so_far():
    now = [100.0]
    bar = Progress(100, "sweep", stream=Tty(), width=10, clock=lambda: now[0])
    assert bar.line(0, 100.0) == "sweep [----------] 0/100 0.00/s 0:00 elapsed, ETA ?"
    # 25 of 100 in 10 s: 2.5/s, so 75 more take 30 s
    assert bar.line(25, 110.0) == "sweep [##--------] 25/100 2.50/s 0:10 elapsed, ETA 0:30"
    assert bar.line(100, 190.0) == "sweep [##########] 100/100 1.11/s 1:30 elapsed, ETA 0:00"
    now[0] = 110.0
    bar.update(25, "cell 3")
    assert bar.stream.getvalue() == "\rsweep [##--------] 25/100 2.50/s 0:10 elapsed, ETA 0:30 cell 3   "


def test_no_bar_off_a_terminal():
    stream = io.StringIO()
    with Progress(10, "sweep", stream=stream) as bar:
        bar.update(5)
    assert stream.getvalue() == ""


def test_a_known_fraction_of_the_work_drives_the_bar_and_the_eta():
    # Batched trials finish in bursts, the slow ones last: 1 of 100 done but half the work done
    # means about as long again, not 99 times as long.
    bar = Progress(100, "sweep", stream=io.StringIO(), width=10, clock=lambda: 100.0)
    assert bar.line(1, 120.0, work=0.5) == "sweep [#####-----] 1/100 0.05/s 0:20 elapsed, ETA 0:20"
    assert bar.line(0, 110.0, work=0.0).endswith("ETA ?") and bar.line(0, 110.0, work=0.005).endswith("ETA ?")
