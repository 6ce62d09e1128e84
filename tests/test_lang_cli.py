"""``logicbots check`` and ``logicbots lower`` through the real CLI entry point."""

from __future__ import annotations

import json
from pathlib import Path

from logicbots.cli import main
from logicbots.lang import load_netlist, lower_text

AGF = str(Path(__file__).resolve().parent.parent / "netlists" / "avoid_goal_find.net")


def test_check_prints_a_summary(capsys):
    assert main(["check", AGF]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert out == (
        f"{AGF}: robot avoid_goal_find is well formed: 5 sensors (ir_l, ir_r, photo_l, "
        "photo_r, pushed), 7 thresholded inputs (ir_l, ir_r, lit_l, lit_r, amb_l, amb_r, "
        "pushed), 0 random bits, 0 registers, 47 cells (32 gates), 4 outputs (left.1, "
        "left.0, right.1, right.0), 3 behaviours (avoid, goal, find); pins assigned for GAL16V8.\n"
    )


def test_check_json(capsys):
    assert main(["check", "--json", AGF]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["robot"] == "avoid_goal_find"
    assert data["inputs"] == ["ir_l", "ir_r", "lit_l", "lit_r", "amb_l", "amb_r", "pushed"]
    assert data["behaviors"] == ["avoid", "goal", "find"]
    assert data["actuators"] == ["left", "right"]
    assert (data["cells"], data["gates"], data["registers"], data["random_bits"]) == (47, 32, 0, 0)
    assert data["pal_device"] == "GAL16V8"


def test_lower_prints_lower_text(capsys):
    assert main(["lower", AGF]) == 0
    assert capsys.readouterr().out == lower_text(load_netlist(AGF))


def test_warnings_go_to_stderr(tmp_path, capsys):
    path = tmp_path / "w.net"
    path.write_text("robot w\nsensor a = switch(ahead) > 0.5\nsensor b = light(left)\noutput o = 1\n")
    assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    assert "well formed" in out
    assert err.splitlines()[0] == f"{path}:3:1: warning: sensor 'b' is never read"
    assert f"{path}:2:26: warning: input 'a' is never read" in err


def test_bad_netlist_exits_1_with_location_and_no_traceback(tmp_path, capsys):
    path = tmp_path / "bad.net"
    path.write_text("robot bad\nsensor ir = infrared(left) > 0.5\nwire a = ir & irr\noutput o = a\n")
    for cmd in ("check", "lower"):
        assert main([cmd, str(path)]) == 1
        out, err = capsys.readouterr()
        assert out == ""
        assert err.splitlines() == [
            f"{path}:3:15: error: unknown signal 'irr' (did you mean 'ir'?)",
            "    3 | wire a = ir & irr",
            "      |               ^",
        ]
        assert "Traceback" not in err


def test_missing_directory_and_binary_files_exit_1(tmp_path, capsys):
    binary = tmp_path / "x.net"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    for path, message in [
        (tmp_path / "missing.net", "no such file"),
        (tmp_path, "is a directory, not a netlist file"),
        (binary, "not UTF-8 text: byte 0xff cannot be decoded"),
    ]:
        assert main(["check", str(path)]) == 1
        err = capsys.readouterr().err
        assert err.startswith(f"{path}:1:1: error: {message}")
        assert "Traceback" not in err
