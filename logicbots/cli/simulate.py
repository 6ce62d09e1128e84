"""``logicbots simulate``: run a swarm in the box-pushing world and say what happened."""

from __future__ import annotations

import argparse
import json
import sys
from contextlib import ExitStack

from ..errors import LogicbotsError
from ..ir import MOTOR_COMMANDS
from ..simulate import TraceWriter, VcdRecorder, driving_behavior, fan_out, prepare
from .progress import Progress


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "simulate",
        help="run robots in the box-pushing world",
        description=(
            "Run a population of robots, each controlled by a netlist, in the "
            "pymunk box-pushing world until the box is pushed off the edge of "
            "the world or the step limit is reached. Without --scenario the "
            "paper's world is used (40 d arena, one lit 5 d box, 5 robots)."
        ),
    )
    p.add_argument("netlist", nargs="?", help=".net file for robot groups that name none")
    p.add_argument("--scenario", metavar="FILE", help="scenario YAML (see README)")
    p.add_argument("--robots", type=int, metavar="N", help="override the robot count")
    p.add_argument("--steps", type=int, metavar="N", help="override the step limit")
    p.add_argument("--seed", type=int, metavar="S", help="random seed (drawn and printed when not given)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--render", metavar="FILE", help="draw the run: .gif (animation), .png (last frame), .mp4")
    p.add_argument("--fps", type=int, default=20, help="frames per second of --render (default 20)")
    p.add_argument("--every", type=int, default=2, metavar="K", help="render every K-th tick (default 2)")
    p.add_argument("--trace", metavar="FILE", help="write per-tick, per-robot JSON lines")
    p.add_argument("--vcd", metavar="FILE", help="write one robot's logic signals as VCD (with --robot)")
    p.add_argument("--robot", type=int, default=0, metavar="K", help="robot for --vcd (default 0)")
    p.add_argument("--step", action="store_true", help="single-step in the terminal, showing every robot")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    sim, seed = prepare(
        args.netlist,
        args.scenario,
        robots=args.robots,
        steps=args.steps,
        seed=args.seed,
        vcd_robot=args.robot if args.vcd else None,
    )
    callbacks = []
    with ExitStack() as stack:
        if args.trace:
            out = stack.enter_context(_open(args.trace))
            callbacks.append(TraceWriter(sim, out))
        vcd = VcdRecorder(sim, args.robot) if args.vcd else None
        if vcd:
            callbacks.append(vcd)
        frames = None
        if args.render:
            from ..world.render import Renderer

            renderer = Renderer(sim.world, [c.netlist.sensors for c in sim.controllers])
            frames = [renderer.frame()]

            def draw(record, every=max(args.every, 1)):  # noqa: ANN001
                if sim.world.tick % every == 0 or sim.world.finished:
                    frames.append(renderer.frame())

            callbacks.append(draw)
        if args.step:
            callbacks.append(_Stepper(sim))
        bar = stack.enter_context(Progress(sim.scenario.steps, "simulate"))
        callbacks.append(lambda record: bar.update(sim.world.tick))
        try:
            sim.run(on_tick=fan_out(callbacks))
        except _Quit:
            pass
    if vcd:
        vcd.write(args.vcd)
    if frames is not None:
        from ..world.render import save_frames

        save_frames(frames, args.render, fps=args.fps)
    summary = sim.summary(seed)
    if args.json:
        print(json.dumps(summary.as_dict()))
    else:
        print(_describe(summary))
    return 0


def _open(path: str):  # noqa: ANN202
    try:
        return open(path, "w", encoding="utf-8")
    except OSError as err:
        raise LogicbotsError(f"cannot write {path}: {err.strerror}") from None


def _describe(s) -> str:  # noqa: ANN001
    status = f"finished at step {s.finished_at}" if s.finished else f"not finished after {s.steps} steps"
    per = f"{s.steps_per_diameter} steps per diameter" if s.steps_per_diameter else "the box did not move"
    return (
        f"{', '.join(sorted(set(s.netlists)))}: {s.robots} robots, {status}\n"
        f"box moved {s.box_displacement:.2f} diameters ({per})\n"
        f"collisions: {s.collisions}\n"
        f"seed: {s.seed}"
    )


class _Quit(Exception):
    """The user typed q at the --step prompt."""


class _Stepper:
    """The paper's single-step mode: every robot's readings and its driving behaviour."""

    def __init__(self, sim) -> None:  # noqa: ANN001
        self.sim = sim
        self.running = False

    def __call__(self, record) -> None:  # noqa: ANN001
        if self.running:
            return
        sim = self.sim
        driving = driving_behavior(sim, record)
        lines = [f"tick {record.tick}   box at ({sim.world.box_position[0]:.2f}, {sim.world.box_position[1]:.2f})"]
        for c, readings in zip(sim.controllers, record.readings):
            names = [s.name for s in c.netlist.sensors]
            for lane, robot in enumerate(c.robots):
                values = " ".join(f"{n}={readings[k, lane]:.2f}" for k, n in enumerate(names))
                lines.append(
                    f"  robot {robot:>3} [{driving[robot]:>8}] L={MOTOR_COMMANDS[int(record.left[robot])]:<12} "
                    f"R={MOTOR_COMMANDS[int(record.right[robot])]:<12} {values}"
                )
        print("\n".join(lines), file=sys.stderr)
        try:
            answer = input("[enter] step  [c] continue  [q] quit > ").strip().lower()
        except EOFError:
            answer = "c"
        if answer == "q":
            raise _Quit
        if answer == "c":
            self.running = True
