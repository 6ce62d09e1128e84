"""The VCD writer: exact structure and time stamps, and a tiny reader recovers every value."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from logicbots.export.vcd import _identifier, format_vcd, timescale, write_vcd


def read_vcd(text: str, step: int = 1) -> tuple[str, list[str], np.ndarray]:
    """Parse our subset of VCD, ticks ``step`` time units apart: (timescale, names, values per tick)."""
    tokens = text.split()
    timescale, names, codes = "", [], []
    i = 0
    while tokens[i] != "$enddefinitions":
        if tokens[i] == "$timescale":
            end = tokens.index("$end", i)
            timescale = " ".join(tokens[i + 1 : end])
            i = end
        elif tokens[i] == "$var":
            kind, width, code, name, end = tokens[i + 1 : i + 6]
            assert (kind, width, end) == ("wire", "1", "$end")
            codes.append(code)
            names.append(name)
            i += 5
        i += 1
    i += 2  # "$enddefinitions $end"
    index = {c: k for k, c in enumerate(codes)}
    current = [None] * len(codes)
    rows: list[list[int]] = []
    time = 0
    for tok in tokens[i:]:
        if tok in ("$dumpvars", "$end"):
            continue
        if tok.startswith("#"):
            stamp = int(tok[1:])
            assert stamp % step == 0, stamp
            t = stamp // step
            assert t >= time
            while len(rows) < t:
                rows.append(list(current))
            time = t
        else:
            current[index[tok[1:]]] = int(tok[0])
    assert len(rows) == time
    return timescale, names, np.array(rows, dtype=int).reshape(len(rows), len(names))


def test_exact_text():
    text = format_vcd(["a", "b c"], np.array([[0, 1], [0, 1], [1, 1], [1, 0]]), 0.01, "bot")
    assert text == (
        "$version logicbots $end\n"
        "$timescale 10 ms $end\n"
        "$scope module bot $end\n"
        "$var wire 1 ! a $end\n"
        '$var wire 1 " b_c $end\n'
        "$upscope $end\n"
        "$enddefinitions $end\n"
        "#0\n$dumpvars\n0!\n1\"\n$end\n"
        "#2\n1!\n"
        '#3\n0"\n'
        "#4\n"
    )


def test_identifiers_are_unique_printable():
    ids = [_identifier(i) for i in range(20_000)]
    assert len(set(ids)) == len(ids)
    assert all(33 <= ord(c) <= 126 for code in ids for c in code)
    assert ids[0] == "!" and ids[93] == "~" and ids[94] == "!!"


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 40), st.integers(1, 120), st.integers(0, 2**32 - 1))
def test_round_trip(ticks, n, seed):
    values = (np.random.default_rng(seed).random((ticks, n)) < 0.3).astype(int)
    names = [f"s{k}" for k in range(n)]
    unit, got_names, got = read_vcd(format_vcd(names, values, 1e-6))
    assert unit == "1 us" and got_names == names
    assert np.array_equal(got, values)


def test_write_vcd_and_bad_arguments(tmp_path):
    path = tmp_path / "t.vcd"
    write_vcd(path, ["x"], np.array([[1], [0]], dtype=bool), 0.001)
    assert read_vcd(path.read_text())[2].tolist() == [[1], [0]]
    with pytest.raises(ValueError, match="shape"):
        format_vcd(["x", "y"], np.zeros((3, 1)), 0.1)
    with pytest.raises(ValueError, match="0 or 1"):
        format_vcd(["x"], np.array([[2]]), 0.1)
    for bad in (0.0, -0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="positive number of seconds"):
            format_vcd(["x"], np.zeros((1, 1)), bad)
    with pytest.raises(ValueError, match="whole number of femtoseconds"):
        format_vcd(["x"], np.zeros((1, 1)), 1 / 3)


@pytest.mark.parametrize(
    "tick, unit, step",
    [
        (1.0, "1 s", 1),
        (0.1, "100 ms", 1),
        (0.05, "10 ms", 5),
        (0.025, "1 ms", 25),
        (0.5, "100 ms", 5),
        (250.0, "10 s", 25),
        (0.0333, "100 us", 333),
        (2e-15, "1 fs", 2),
    ],
)
def test_timescale_is_the_largest_unit_dividing_the_tick(tick, unit, step):
    assert timescale(tick) == (unit, step)


@pytest.mark.parametrize(
    "tick, unit, stamps",
    [
        (0.1, "100 ms", ["#0", "#2", "#3", "#4"]),
        (0.05, "10 ms", ["#0", "#10", "#15", "#20"]),
        (0.025, "1 ms", ["#0", "#50", "#75", "#100"]),
        (1.0, "1 s", ["#0", "#2", "#3", "#4"]),
    ],
)
def test_time_stamps_advance_by_the_tick(tick, unit, stamps):
    """Rows 0..3 change at rows 2 and 3; the last stamp closes row 3: all in whole units."""
    text = format_vcd(["a", "b"], np.array([[0, 1], [0, 1], [1, 1], [1, 0]]), tick)
    lines = text.splitlines()
    assert f"$timescale {unit} $end" in lines
    assert [line for line in lines if line.startswith("#")] == stamps
    step = int(stamps[-1][1:]) // 4
    assert read_vcd(text, step)[2].tolist() == [[0, 1], [0, 1], [1, 1], [1, 0]]
