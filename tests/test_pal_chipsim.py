"""The fuse-level simulator on hand-made fuse maps: the device facts it encodes."""

from __future__ import annotations

import numpy as np
import pytest

from logicbots.errors import JedecError
from logicbots.pal.chipsim import Chip
from logicbots.pal.devices import GAL16V8, GAL22V10, PAL16L8, columns

ONE = np.ones(1, dtype=bool)
ZERO = np.zeros(1, dtype=bool)


def g16(mode: str) -> np.ndarray:
    f = np.zeros(2194, dtype=np.uint8)
    f[2128:2192] = 1  # PTD: every row on
    f[2192], f[2193] = {"simple": (1, 0), "complex": (1, 1), "registered": (0, 1)}[mode]
    return f


def connect(f, row, pin, positive, cols, width=32):
    f[row * width + cols[pin] + (0 if positive else 1)] = 0


def open_row(f, row, width=32):
    f[row * width : (row + 1) * width] = 1  # TRUE


def test_simple_mode_unused_cell_drives_high_and_product_works():
    f = g16("simple")
    cols = columns(GAL16V8, "simple")
    open_row(f, 0)  # pin 19, row 0: a & /b
    f[0:32] = 1
    connect(f, 0, 2, True, cols)
    connect(f, 0, 3, False, cols)
    f[2048] = 1  # pin 19 active high
    chip = Chip(GAL16V8, f)
    for a in (0, 1):
        for b in (0, 1):
            t = chip.evaluate({2: np.array([a], bool), 3: np.array([b], bool)}, {})
            assert t.values[19][0] == (a == 1 and b == 0)
            assert t.driven[12][0] and t.values[12][0]  # unused cell: rows 0, XOR 0 -> high


def test_simple_mode_ac1_makes_an_input():
    f = g16("simple")
    f[2120 + 0] = 1  # AC1 of pin 19
    t = Chip(GAL16V8, f).evaluate({19: ONE}, {})
    assert not t.driven[19][0] and t.values[19][0]


def test_registered_mode_powers_up_high_and_oe_tristates():
    f = g16("registered")
    chip = Chip(GAL16V8, f)
    q = chip.powerup(1)
    t = chip.evaluate({11: ZERO}, q)
    assert t.driven[19][0] and t.values[19][0]  # pin = /Q = 1
    assert not chip.evaluate({11: ONE}, q).driven[19][0]  # /OE high: off
    f[2048] = 1  # XOR 1: pin = sum at the clock
    open_row(f, 0)
    chip = Chip(GAL16V8, f)
    t = chip.evaluate({11: ZERO}, chip.powerup(1))
    after = chip.register_pin(chip.cells[0], t.next_q[19])
    assert after[0]  # sum TRUE -> pin 1 after the clock
    f[2048] = 0
    chip = Chip(GAL16V8, f)
    t = chip.evaluate({11: ZERO}, chip.powerup(1))
    assert not chip.register_pin(chip.cells[0], t.next_q[19])[0]


def test_ptd_removes_a_row():
    f = g16("simple")
    f[0:32] = 1
    f[2048] = 1
    assert Chip(GAL16V8, f).evaluate({}, {}).values[19][0]
    f[2128] = 0
    assert not Chip(GAL16V8, f).evaluate({}, {}).values[19][0]


def test_complex_mode_feedback_loop_is_reported_unsettled():
    f = g16("complex")
    cols = columns(GAL16V8, "complex")
    open_row(f, 8)  # pin 18 enable row: always on
    open_row(f, 9)  # pin 18 = /pin18 (an inverter looped on itself)
    connect(f, 9, 18, False, cols)
    f[2048 + 1] = 1
    f[2120 + 1] = 1
    t = Chip(GAL16V8, f).evaluate({2: ZERO}, {})
    assert not t.settled[0]


def test_gal22v10_registered_feedback_is_not_q_and_reset_preset():
    f = np.zeros(5892, dtype=np.uint8)
    cols = columns(GAL22V10, None)
    # pin 23 registered (S1=0), active high (S0=1); rows 1 (enable), 2 (D = /feedback = Q toggles)
    f[5808] = 1
    open_row(f, 1, 44)
    open_row(f, 2, 44)
    connect(f, 2, 23, True, cols, 44)  # true column of pin 23 carries /Q: D = /Q, a toggle
    chip = Chip(GAL22V10, f)
    q = chip.powerup(1)
    t = chip.evaluate({}, q)
    assert not t.values[23][0]  # active high, Q = 0 after power-up -> low
    assert t.next_q[23][0]  # toggles to 1
    open_row(f, 0, 44)  # asynchronous reset row TRUE
    assert not Chip(GAL22V10, f).evaluate({}, q).next_q[23][0]
    f[0:44] = 0
    open_row(f, 131, 44)  # synchronous preset TRUE
    chip = Chip(GAL22V10, f)
    assert chip.evaluate({}, {23: ONE}).next_q[23][0]


def test_pal16l8_outputs_are_active_low_and_enable_row():
    f = np.zeros(2048, dtype=np.uint8)
    open_row(f, 0)  # pin 19 enabled
    open_row(f, 1)  # sum TRUE -> pin low
    t = Chip(PAL16L8, f).evaluate({}, {})
    assert t.driven[19][0] and not t.values[19][0]
    assert not t.driven[18][0]  # rows all 0: enable FALSE


def test_bad_architecture_bits():
    f = g16("simple")
    f[2192] = 0
    with pytest.raises(JedecError, match="SYN=0 AC0=0"):
        Chip(GAL16V8, f)
    with pytest.raises(JedecError, match="2194 fuses"):
        Chip(GAL16V8, np.zeros(10, dtype=np.uint8))
