"""``logicbots simulate --live``: the pygame window, under SDL's dummy video driver.

The window must not change the run (same summary, trace and frames as
without it), must show the render module's picture of the run, must answer
its keys (pause, step, quit) posted as pygame events, and must fail with one
clear line when pygame or a display is missing.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import pytest

pygame = pytest.importorskip("pygame")

from logicbots import live
from logicbots.cli import main
from logicbots.simulate import prepare
from logicbots.world import render

ROOT = Path(__file__).resolve().parent.parent
AGF = str(ROOT / "netlists" / "avoid_goal_find.net")
RUN = ["simulate", AGF, "--steps", "20", "--seed", "3"]


@pytest.fixture
def dummy_video(monkeypatch):
    """A window that opens nowhere, no hold at the end, and a clean pygame afterwards."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setattr(live, "HOLD_SECONDS", 0.0)
    pygame.display.init()  # so a test can post events before the window opens
    yield
    pygame.display.quit()


def post_keys(*keys: int) -> None:
    for key in keys:
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key))


def summary(capsys, *args: str) -> dict:
    assert main([*RUN, "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


def to_pixel(snap, x: float, y: float, size: int) -> tuple[int, int]:
    """World (diameters, y up) to window pixels, from render's margin (not its private view)."""
    pad = snap.arena_size * render.MARGIN
    k = size / (snap.arena_size + 2 * pad)
    return round((x + pad) * k), round((snap.arena_size + pad - y) * k)


# ------------------------------------------------------------- the same run


def test_the_window_does_not_change_the_run(dummy_video, capsys, tmp_path):
    plain = summary(capsys, "--trace", str(tmp_path / "a.jsonl"), "--render", str(tmp_path / "a.png"))
    watched = summary(capsys, "--live", "--fps", "1000", "--trace", str(tmp_path / "b.jsonl"),
                      "--render", str(tmp_path / "b.png"))
    assert watched == plain
    assert plain["steps"] == 20 and plain["seed"] == 3
    assert (tmp_path / "b.jsonl").read_bytes() == (tmp_path / "a.jsonl").read_bytes()
    assert (tmp_path / "b.png").read_bytes() == (tmp_path / "a.png").read_bytes()
    assert len((tmp_path / "b.jsonl").read_text().splitlines()) == 20


def test_ticks_are_paced_to_fps(dummy_video, capsys):
    start = time.monotonic()
    summary(capsys, "--live", "--fps", "50")
    # 20 ticks at 50 a second: at least 19 waits of 20 ms (drawing runs inside them).
    assert time.monotonic() - start >= 19 / 50


# ------------------------------------------------------------- what it shows


def test_the_window_shows_the_render_frame_with_the_box_and_robots(dummy_video):
    sim, _ = prepare(AGF, seed=3, steps=5)
    world = sim.world

    def draw(caption: str):
        return render.render_frame(world.snapshot(), world.box_path, caption=caption)

    with live.LiveWindow(draw, fps=1000, title="test") as window:
        sim.run(on_tick=window)
        surface = pygame.display.get_surface()
        frame = draw("")
        assert surface.get_size() == frame.size == (560, 560)
        assert pygame.image.tobytes(surface, "RGB") == frame.tobytes()  # exactly the render module's picture

        snap = world.snapshot()
        assert snap.tick == 5
        bx, by = snap.box_position
        # Half-way from the lamp at the centre to the box's edge: the box's fill.
        assert tuple(surface.get_at(to_pixel(snap, bx + snap.box_size / 4, by, 560)))[:3] == render.BOX
        # Behind each robot's centre (away from its heading mark): its group colour, give or
        # take the resampling's ringing from the dark rim and mark 3 px away.
        for (x, y), h in zip(snap.positions, snap.headings):
            px = to_pixel(snap, x - 0.25 * math.cos(h), y - 0.25 * math.sin(h), 560)
            colour = tuple(surface.get_at(px))[:3]
            assert max(abs(a - b) for a, b in zip(colour, render.PALETTE[0])) <= 6, colour


# ------------------------------------------------------------- keys


@pytest.mark.parametrize(
    "event",
    [
        pygame.event.Event(pygame.QUIT),
        pygame.event.Event(pygame.KEYDOWN, key=pygame.K_q),
        pygame.event.Event(pygame.KEYDOWN, key=pygame.K_ESCAPE),
    ],
    ids=["close", "q", "esc"],
)
def test_quit_before_the_run_stops_it_after_the_first_tick(dummy_video, capsys, event):
    # Events are read after each tick is shown, so a quit already waiting stops at step 1.
    pygame.event.post(event)
    stopped = summary(capsys, "--live", "--fps", "1000")
    assert stopped["steps"] == 1 and not stopped["finished"]
    assert stopped == summary(capsys, "--steps", "1") | {"steps": 1}


def test_pause_then_step_runs_one_tick_a_key(dummy_video, capsys):
    # Tick 1, pause; each s (or right arrow) runs one more tick; the quit comes after tick 4.
    post_keys(pygame.K_SPACE, pygame.K_s, pygame.K_RIGHT, pygame.K_s)
    pygame.event.post(pygame.event.Event(pygame.QUIT))
    assert summary(capsys, "--live", "--fps", "1000")["steps"] == 4


def test_a_step_key_while_running_is_ignored_and_space_resumes(dummy_video, capsys):
    # s while running does nothing; space, space pauses and resumes: the run goes to its end.
    post_keys(pygame.K_s, pygame.K_SPACE, pygame.K_SPACE)
    assert summary(capsys, "--live", "--fps", "1000") == summary(capsys)


def test_the_human_summary_says_how_far_it_got(dummy_video, capsys):
    post_keys(pygame.K_SPACE, pygame.K_s, pygame.K_q)
    assert main([*RUN, "--live", "--fps", "1000"]) == 0
    assert "not finished after 2 steps" in capsys.readouterr().out


def test_the_last_frame_is_held_until_a_key(dummy_video, monkeypatch):
    monkeypatch.setattr(live, "HOLD_SECONDS", 0.3)
    window = live.LiveWindow(lambda caption: render.Image.new("RGB", (40, 40)), fps=1000, title="hold")
    start = time.monotonic()
    window.__exit__(None, None, None)
    assert time.monotonic() - start >= 0.3

    monkeypatch.setattr(live, "HOLD_SECONDS", 30.0)
    window = live.LiveWindow(lambda caption: render.Image.new("RGB", (40, 40)), fps=1000, title="hold")
    post_keys(pygame.K_a)
    start = time.monotonic()
    window.__exit__(None, None, None)
    assert time.monotonic() - start < 5


# ------------------------------------------------------------- refusals


def refused(capsys, monkeypatch, *args: str) -> str:
    ran = []
    monkeypatch.setattr("logicbots.run.Simulation.tick", lambda self: ran.append(1))
    assert main([*RUN, *args]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and "Traceback" not in captured.err
    assert ran == []  # nothing was simulated
    return captured.err


def test_without_pygame_it_says_how_to_install_it(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)  # import pygame raises ImportError
    err = refused(capsys, monkeypatch, "--live")
    assert err == 'error: --live needs pygame, which is not installed: pip install -e ".[live]" in the logicbots checkout, or pip install pygame\n'


def test_without_a_display_it_says_so(capsys, monkeypatch):
    for name in ("SDL_VIDEODRIVER", "DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    err = refused(capsys, monkeypatch, "--live")
    assert err.startswith("error: no display to open the --live window on: neither DISPLAY nor WAYLAND_DISPLAY")
    assert err.count("\n") == 1


def test_an_sdl_driver_that_cannot_open_is_an_error_not_a_traceback(capsys, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "no_such_driver")
    assert refused(capsys, monkeypatch, "--live").startswith("error: cannot open the --live window: ")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--live", "--step"], "error: --live and --step cannot be combined: the window single-steps (space, then s)\n"),
        (["--live", "--fps", "0"], "error: --fps must be >= 1, got 0\n"),
    ],
)
def test_refused_options(dummy_video, capsys, monkeypatch, args, message):
    assert refused(capsys, monkeypatch, *args) == message


def test_a_refused_live_leaves_an_earlier_trace_alone(capsys, monkeypatch, tmp_path):
    # The checks run before the trace file is opened (which would empty it).
    trace = tmp_path / "run.jsonl"
    trace.write_text("an earlier run\n")
    for name in ("SDL_VIDEODRIVER", "DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    assert refused(capsys, monkeypatch, "--live", "--trace", str(trace)).startswith("error: no display")
    assert trace.read_text() == "an earlier run\n"


def test_render_and_live_share_each_frame(dummy_video, capsys, monkeypatch, tmp_path):
    drawn = []
    original = render.render_frame
    monkeypatch.setattr(render, "render_frame", lambda *a, **k: drawn.append(1) or original(*a, **k))
    summary(capsys, "--live", "--render", str(tmp_path / "run.gif"), "--every", "1")
    assert len(drawn) == 21  # tick 0 and each of the 20 ticks, drawn once for both
