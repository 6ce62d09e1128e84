"""Rendering: frames show the box, robots and path; files come out as asked."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from logicbots.errors import LogicbotsError
from logicbots.ir import SensorSpec
from logicbots.world import World, parse_scenario
from logicbots.world import render
from logicbots.world.render import render_frames, save_animation

SPECS = [SensorSpec("ir", "infrared", 0, 30, 1.5), SensorSpec("eye", "light", 0, 360, 6)]


def frames(n: int = 6) -> tuple[World, list[Image.Image]]:
    w = World(parse_scenario("robots:\n  - poses: [[19.4, 16.9, 90], [20.6, 16.9, 90], [5, 5, 0]]\n"),
              np.random.default_rng(0))
    snaps = [w.snapshot()]
    for _ in range(n):
        for _ in range(10):
            w.drive(np.full(3, 0.1), np.full(3, 0.1))
            w.step()
        snaps.append(w.snapshot())
    return w, render_frames(snaps, SPECS, np.array([0, 0, 1]), size=400)


def test_frame_shows_box_and_robots():
    w, fr = frames()
    img = fr[-1]
    assert img.size == (400, 400) and img.mode == "RGB"
    view = render._View(40.0, 400)
    bx, by = (v / render.SCALE for v in view.xy(w.box_position[0] + 1.5, w.box_position[1]))
    r, g, b = img.getpixel((int(bx), int(by)))
    assert r > 200 and g > 150 and b < 130  # box yellow
    x, y = (v / render.SCALE for v in view.xy(5.0 + 0.1 * 59, 5.0 + 0.25))
    assert img.getpixel((int(x), int(y)))[0] > 200  # group-1 robot is drawn red-ish
    assert fr[0].tobytes() != fr[-1].tobytes()


def test_gif_png_and_errors(tmp_path, monkeypatch):
    _, fr = frames(3)
    gif = tmp_path / "run.gif"
    save_animation(fr, gif, fps=10)
    with Image.open(gif) as im:
        assert im.n_frames == len(fr) and im.size == (400, 400)
    png = tmp_path / "last.png"
    save_animation(fr, png)
    with Image.open(png) as im:
        assert im.format == "PNG" and im.convert("RGB").tobytes() == fr[-1].tobytes()  # the last frame, lossless
    monkeypatch.setattr(render, "mp4_encoder", lambda: None)
    with pytest.raises(LogicbotsError, match="MP4 needs an encoder"):
        save_animation(fr, tmp_path / "run.mp4")
    with pytest.raises(LogicbotsError, match="use a .gif, .png or .mp4"):
        save_animation(fr, tmp_path / "run.avi")
    with pytest.raises(LogicbotsError, match="no frames"):
        save_animation([], gif)
