"""JEDEC writer and reader: checksums, layout, and clear errors on bad files."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from logicbots.errors import JedecError
from logicbots.pal.devices import DEVICES, GAL16V8
from logicbots.pal.jedec import fuse_checksum, read_jedec, transmission_checksum, write_jedec


def test_worked_checksum_example_from_design_notes():
    fuses = np.zeros(2194, dtype=np.uint8)
    fuses[0:8] = [0, 1, 0, 1, 0, 1, 0, 1]
    fuses[8:16] = [0, 1, 0, 1, 0, 1, 1, 1]
    fuses[1000:1004] = [0, 1, 0, 1]
    assert fuse_checksum(fuses) == 0x019E
    data = write_jedec(GAL16V8, fuses, "example", [])
    assert b"*C019E\r\n" in data


def test_checksum_wraps_to_sixteen_bits():
    fuses = np.ones(5892, dtype=np.uint8)
    # 736 full bytes of 0xFF and 4 bits: 736*255 + 15 = 187695 -> mod 65536
    assert fuse_checksum(fuses) == (736 * 255 + 15) & 0xFFFF
    data = write_jedec(DEVICES["GAL22V10"], fuses, "all ones", [])
    text = data.decode("ascii")
    c_line = next(line for line in text.split("\r\n") if line.startswith("*C"))
    assert len(c_line) == 6  # four hex digits, never five


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(sorted(DEVICES)), st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_write_read_round_trip(name, seed, density):
    dev = DEVICES[name]
    fuses = (np.random.default_rng(seed).random(dev.n_fuses) < density).astype(np.uint8)
    data = write_jedec(dev, fuses, f"{name} random", ["NETLIST x x.net", "PIN 2 a INPUT"])
    jed = read_jedec(data)
    assert np.array_equal(jed.fuses, fuses)
    assert jed.qf == dev.n_fuses and jed.qp == dev.n_pins
    assert jed.notes == ("NETLIST x x.net", "PIN 2 a INPUT")
    assert jed.fuse_checksum == fuse_checksum(fuses)
    assert jed.transmission_checksum == transmission_checksum(data)


def test_layout_crlf_uppercase_and_transmission_checksum_over_written_bytes():
    fuses = np.zeros(2194, dtype=np.uint8)
    fuses[2048:2056] = 1
    fuses[40] = 1
    data = write_jedec(GAL16V8, fuses, "layout", ["NETLIST t t.net"])
    assert data.startswith(b"\x02\r\n")
    body, tail = data.split(b"\x03")
    assert b"\n" not in body.replace(b"\r\n", b"")  # every line ends CR LF
    assert tail == b"%04X\r\n" % (sum(body + b"\x03") & 0xFFFF)
    assert tail.decode().strip() == tail.decode().strip().upper()
    lines = body.decode().split("\r\n")
    assert "*F0" in lines and "*G0" in lines and "*QF2194" in lines and "*QP20" in lines
    # AND-array rows that are all 0 are left to F0; the architecture fields always appear.
    assert "*L0032 00000000100000000000000000000000" in lines
    assert not any(line.startswith("*L0000") for line in lines)
    for addr in ("2048", "2056", "2120", "2128", "2192", "2193"):
        assert any(line.startswith(f"*L{addr} ") for line in lines)


def _good() -> bytes:
    fuses = np.zeros(2194, dtype=np.uint8)
    fuses[5] = 1
    return write_jedec(GAL16V8, fuses, "good", ["PIN 2 a INPUT"])


def _retransmit(data: bytes) -> bytes:
    body = data[: data.index(b"\x03") + 1]
    return body + b"%04X\r\n" % (sum(body[body.index(b"\x02"):]) & 0xFFFF)


def test_bad_fuse_checksum_names_the_line():
    good = _good()
    c = good.split(b"*C")[1][:4]
    assert c != b"FFFF"
    data = _retransmit(good.replace(b"*C" + c, b"*CFFFF"))
    with pytest.raises(JedecError) as err:
        read_jedec(data, "x.jed")
    msg = err.value.render()
    assert "fuse checksum CFFFF does not match" in msg
    assert msg.startswith("x.jed:")
    line = int(msg.split(":")[1])
    assert data.split(b"\n")[line - 1].startswith(b"*CFFFF")


def test_bad_transmission_checksum():
    data = _good()
    bad = data[:-6] + b"0001\r\n"
    with pytest.raises(JedecError, match="transmission checksum is 0001"):
        read_jedec(bad, "x.jed")
    # 0000 means "not computed" and is accepted.
    assert read_jedec(data[:-6] + b"0000\r\n").qf == 2194


def test_flipped_fuse_fails_the_fuse_checksum():
    data = bytearray(_good())
    i = data.index(b"*L0000 ") + 7
    data[i] = ord("1") if data[i] == ord("0") else ord("0")
    with pytest.raises(JedecError):
        read_jedec(_retransmit(bytes(data)))


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.replace(b"\x02", b""), "no STX"),
        (lambda d: d[: d.index(b"\x03")], "no ETX"),
        (lambda d: _retransmit(d.replace(b"*QF2194", b"*QFabc")), "malformed Q field"),
        (lambda d: _retransmit(d.replace(b"*L2048 ", b"*L2048 x")), "malformed L field"),
        (lambda d: _retransmit(d.replace(b"*L2193 0", b"*L2193 000")), "runs past QF2194"),
        (lambda d: _retransmit(d.replace(b"*F0", b"*F7")), "malformed F field"),
        (lambda d: _retransmit(d.replace(b"*C", b"*C12345")), "malformed C field"),
        (lambda d: _retransmit(d.replace(b"*QF2194\r\n", b"")), "no QF field"),
        (lambda d: d[:-6] + b"zz\r\n", "4 hex digits"),
        (lambda d: _retransmit(d.replace(b"*G0", b"*Hello")), "unknown JEDEC field"),
        (lambda d: _retransmit(d.replace(b"*QP20", b"QP20")),
         r"field 'QF2194' runs on into 'QP20' on the next line: a '\*' is missing before 'QP20'"),
        (lambda d: _retransmit(d.replace(b"*L2193", b"L2193")), r"runs on into 'L2193'.*'\*' is missing"),
    ],
)
def test_malformed_files_raise_jedec_error(mutate, message):
    with pytest.raises(JedecError, match=message):
        read_jedec(mutate(_good()), "bad.jed")


def test_reader_accepts_lowercase_checksums_as_galasm_writes_them():
    data = _good()
    c = data.split(b"*C")[1][:4]
    lower = _retransmit(data.replace(b"*C" + c, b"*C" + c.lower()))
    assert read_jedec(lower).fuse_checksum == int(c, 16)


def test_missing_star_points_at_the_line_that_lost_it():
    data = _retransmit(_good().replace(b"*QP20", b"QP20"))
    with pytest.raises(JedecError) as err:
        read_jedec(data, "bad.jed")
    line = data[: data.index(b"QP20")].count(b"\n") + 1
    assert (err.value.loc.file, err.value.loc.line, err.value.loc.col) == ("bad.jed", line, 1)


def test_l_digits_may_wrap_over_lines():
    data = _good()
    i = data.index(b"*L0000 ") + 7 + 16
    wrapped = _retransmit(data[:i] + b"\r\n" + data[i:])
    assert np.array_equal(read_jedec(wrapped).fuses, read_jedec(data).fuses)
