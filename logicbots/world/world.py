"""The pymunk world: arena, lit box, differential-drive robots, one tick at a time.

Why it is built this way (the joint pattern is pymunk's ``examples/tank.py``;
the force claims are measured in ``tests/test_world_physics.py``):

* Robots are driven by *bounded* forces, never by setting their velocity:
  each robot has a kinematic control body joined to it by a ``PivotJoint``
  and a ``GearJoint`` with ``max_bias = 0`` (pymunk's tank pattern).  The
  joints pull the robot toward the control body's velocity with at most
  ``motor_force`` (and ``motor_force * axle / 2`` of torque), which is also
  the top-down friction that holds a stopped robot.  So one robot pushing the
  box (ground friction ``box.friction`` > ``motor_force``) cannot move it,
  and two pushing on the same side (2 × ``motor_force``) can.
* The box's ground friction is the same joint pair, hung on a shapeless
  static "ground" body that is *not* the wall body and not in the space.
* Walls keep robots in.  With ``edges: open`` the box does not collide with
  them, so it can be pushed over the edge line — the paper's "pushed off the
  edge of the world"; the run finishes when the box's centre leaves the arena.
* All body state moves through ``pymunk.batch`` (one numpy buffer for every
  body, rows in insertion order: box, robots, control bodies; columns where
  ``get_body_layout`` puts them, as pymunk 7.4 moved the angle); contacts come
  from ``get_space_arbiters``.  The space is single-threaded, never sleeps and
  steps with a fixed dt, so a run is reproducible bit for bit — with the same
  pymunk: 7.3.1 and 7.4.0 order contacts differently at some robot counts
  (``logicbots.provenance``), so the package pins one release.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk
import pymunk.batch as pb

from ..errors import ScenarioError
from ..ir import SensorSpec
from .scenario import Scenario, Speeds
from .backends import BodyDrive, Drive, PymunkSensing, Sensing, default_backends
from .chipmunk import Channel, step_space
from .contacts import BodyCodes, new_pairs, touching
from .sensing import Ambient, ContactSet, GroundTruth, Plan, resolve_specs
from .constants import CAT_BOX, CAT_ROBOT, CAT_WALL, RADIUS

#: Wall thickness, diameters (thick, so a crowd cannot squeeze a robot through).
WALL_THICKNESS = 4.0
#: Clearance kept between randomly placed robots and the box, diameters.
PLACEMENT_GAP = 0.1

_STATE = pb.BodyFields.POSITION | pb.BodyFields.ANGLE | pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
_VEL = pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
_ARB_INT = pb.ArbiterFields.BODY_A_ID | pb.ArbiterFields.BODY_B_ID | pb.ArbiterFields.CONTACT_COUNT
_ARB = _ARB_INT | pb.ArbiterFields.NORMAL  # (an enum flag OR costs ~0.5 us: not per tick)


def _position_angle_columns() -> tuple[slice, int]:
    """Where position and angle sit in a ``_STATE`` row of ``get_space_bodies``.

    pymunk 7.4 packs angle, x, y and says to ask ``get_body_layout`` rather
    than hard-code it; velocity and spin must sit in columns 3-5, the layout
    ``_vel`` is written back in: checked, not trusted.  pymunk 7.3 (x, y,
    angle, no ``get_body_layout``) is outside the pin but still runs, so that
    in such an environment the results replay reports which version differs
    instead of the import failing.
    """
    if not hasattr(pb, "get_body_layout"):  # pymunk 7.3
        return slice(0, 2), 2
    F = pb.BodyFields
    layout = pb.get_body_layout(_STATE)
    if (layout[F.VELOCITY][0], layout[F.ANGULAR_VELOCITY][0], layout.float_stride) != (3, 5, 6):
        raise RuntimeError("pymunk.batch no longer packs velocity and spin in columns 3-5")
    x = layout[F.POSITION][0]
    return slice(x, x + 2), layout[F.ANGLE][0]


_POS, _ANGLE = _position_angle_columns()


@dataclass(frozen=True)
class Snapshot:
    """One tick's state for rendering and traces (copies; lengths in diameters)."""

    tick: int
    positions: np.ndarray  # (N, 2)
    headings: np.ndarray  # (N,) radians, counter-clockwise from +x
    box_position: tuple[float, float]
    box_angle: float
    box_size: float
    arena_size: float
    light: float
    finished: bool


class World:
    """A scenario made physical.  ``rng`` is the only source of randomness.

    ``sensing="fast"`` reads state through ``pymunk.batch`` and senses and
    drives with the back ends :func:`~logicbots.world.backends.default_backends`
    picks for the robot count (plain floats for a few robots, where numpy's
    per-call cost dominates, numpy for many); ``sensing="reference"`` reads
    and writes body by body and senses with per-robot pymunk queries — the
    naive baseline, and the independent implementation the tests hold the
    fast one against.  A caller may instead pass the back ends themselves:
    ``sensing=`` a :class:`~logicbots.world.backends.Sensing`, ``drive=`` a
    :class:`~logicbots.world.backends.Drive` (:mod:`logicbots.world.backends`).
    """

    #: Up to this many arbiters, contacts are read in plain Python.
    FEW_CONTACTS = 64

    def __init__(
        self,
        scenario: Scenario,
        rng: np.random.Generator,
        n_robots: int | None = None,
        sensing: "str | Sensing" = "fast",
        drive: Drive | None = None,
    ) -> None:
        if isinstance(sensing, str) and sensing not in ("fast", "reference"):
            raise ValueError(f"sensing must be 'fast' or 'reference', got {sensing!r}")
        if n_robots is not None and n_robots != scenario.n_robots:
            scenario = scenario.with_robots(n_robots)
        self.scenario = scenario
        self.rng = rng
        self.n_robots = scenario.n_robots
        if sensing == "reference":
            self.sensor, self.driver = PymunkSensing(), BodyDrive()
        else:
            self.sensor, self.driver = default_backends(self.n_robots)
            if not isinstance(sensing, str):
                self.sensor = sensing
        if drive is not None:
            self.driver = drive
        # State moves through pymunk.batch unless the drive sets bodies one by one (then so do the reads).
        self.sensing = "fast" if self.driver.bulk else "reference"
        self.robot_groups = np.concatenate(
            [np.full(g.count, k, dtype=np.int64) for k, g in enumerate(scenario.robots)] or [np.zeros(0, np.int64)]
        )
        self.dt = scenario.physics.dt
        self.tick = 0
        self.collisions = 0
        self._build_space()
        starts = self._place_robots()
        self._add_robots(starts)
        self.ambient = Ambient.from_rng(scenario.ambient, scenario.arena.size, rng)
        self._body_ids = self._read_ids()
        n = self.n_robots
        self._rows_robot = slice(1, 1 + n)
        self._rows_ctrl = slice(1 + n, 1 + 2 * n)
        self._state_ch = Channel(_STATE)
        self._arb_ch = Channel(_ARB)
        self._vel_ch = Channel(_VEL)
        self._use_vel(np.zeros((len(self._body_ids), 3)))
        self.command = np.zeros(n)  # commanded forward speed, d/tick (for the back switch)
        self._pairs_prev = np.zeros(0, dtype=np.int64)
        self._pairs_prev_keys: set[int] | None = set()  # the same pairs as a set, when current
        self.contacts = ContactSet.empty()
        self._all = np.arange(n)
        self._plans: dict[int, tuple[object, Plan]] = {}
        self._read_state()
        self.box_start = self.box_position.copy()
        self.box_path: list[tuple[float, float]] = [tuple(self.box_position)]

    # ------------------------------------------------------------------ build

    def _build_space(self) -> None:
        s = self.scenario
        space = pymunk.Space()
        space.threads = 1
        space.iterations = s.physics.iterations
        space.sleep_time_threshold = math.inf
        space.collision_slop = 0.005
        space.gravity = (0.0, 0.0)
        self.space = space
        self.ground = pymunk.Body(body_type=pymunk.Body.STATIC)  # friction anchor, not in the space
        size, t = s.arena.size, WALL_THICKNESS
        wall_mask = CAT_ROBOT | (CAT_BOX if s.arena.edges == "walls" else 0)
        walls = [
            [(-t, -t), (0, -t), (0, size + t), (-t, size + t)],
            [(size, -t), (size + t, -t), (size + t, size + t), (size, size + t)],
            [(-t, -t), (size + t, -t), (size + t, 0), (-t, 0)],
            [(-t, size), (size + t, size), (size + t, size + t), (-t, size + t)],
        ]
        self.walls = []
        for verts in walls:
            shape = pymunk.Poly(space.static_body, verts)
            shape.friction = s.robot.friction
            shape.filter = pymunk.ShapeFilter(categories=CAT_WALL, mask=wall_mask)
            self.walls.append(shape)
        space.add(*self.walls)

        b = s.box
        box = pymunk.Body(b.mass, pymunk.moment_for_box(b.mass, (b.size, b.size)))
        box.position = s.box_start
        box.angle = math.radians(b.angle)
        shape = pymunk.Poly.create_box(box, (b.size, b.size))
        shape.friction = s.robot.friction
        shape.filter = pymunk.ShapeFilter(
            categories=CAT_BOX, mask=CAT_ROBOT | (CAT_WALL if s.arena.edges == "walls" else 0)
        )
        space.add(box, shape)
        self.box, self.box_shape = box, shape
        # Ground friction: a square plate under uniform pressure resists
        # turning with 0.383 * side * (sliding friction force).
        slide = pymunk.PivotJoint(self.ground, box, (0, 0), (0, 0))
        slide.max_bias, slide.max_force = 0.0, b.friction
        turn = pymunk.GearJoint(self.ground, box, 0.0, 1.0)
        turn.max_bias, turn.max_force = 0.0, 0.3827 * b.size * b.friction
        space.add(slide, turn)

    def _place_robots(self) -> np.ndarray:
        """Start poses (N, 3): given ones, then random non-overlapping ones from the rng."""
        s = self.scenario
        fixed = []
        for g in s.robots:
            poses = list(g.poses or ())[: g.count]
            fixed.append([(x, y, math.radians(h)) for x, y, h in poses] + [None] * (g.count - len(poses)))
        slots = [p for group in fixed for p in group]
        size = s.arena.size
        cell = 2 * RADIUS + PLACEMENT_GAP
        grid: dict[tuple[int, int], list[int]] = {}
        out = np.zeros((len(slots), 3))

        def clear(x: float, y: float) -> bool:
            cx, cy = int(x // cell), int(y // cell)
            for gx in (cx - 1, cx, cx + 1):
                for gy in (cy - 1, cy, cy + 1):
                    for j in grid.get((gx, gy), ()):
                        if (out[j, 0] - x) ** 2 + (out[j, 1] - y) ** 2 < cell * cell:
                            return False
            return True

        def put(k: int, x: float, y: float, h: float) -> None:
            out[k] = (x, y, h)
            grid.setdefault((int(x // cell), int(y // cell)), []).append(k)

        for k, p in enumerate(slots):
            if p is not None:
                put(k, *p)
        box_x, box_y = s.box_start
        ca, sa = math.cos(math.radians(s.box.angle)), math.sin(math.radians(s.box.angle))
        half = s.box.size / 2
        lo, hi = RADIUS + PLACEMENT_GAP / 2, size - RADIUS - PLACEMENT_GAP / 2
        batch = 32
        for k, p in enumerate(slots):
            if p is not None:
                continue
            for _attempt in range(200):
                xy = self.rng.uniform(lo, hi, size=(batch, 2))
                heading = self.rng.uniform(0.0, 2 * math.pi, size=batch)
                dx, dy = xy[:, 0] - box_x, xy[:, 1] - box_y
                lx, ly = ca * dx + sa * dy, -sa * dx + ca * dy
                ex = np.maximum(np.abs(lx) - half, 0.0)
                ey = np.maximum(np.abs(ly) - half, 0.0)
                off_box = ex * ex + ey * ey > (RADIUS + PLACEMENT_GAP) ** 2
                for c in np.flatnonzero(off_box):
                    if clear(xy[c, 0], xy[c, 1]):
                        put(k, xy[c, 0], xy[c, 1], heading[c])
                        break
                else:
                    continue
                break
            else:
                raise ScenarioError(
                    f"cannot place robot {k + 1} of {len(slots)} without overlap in the "
                    f"{size:g} x {size:g} d arena ({len(slots) * math.pi / 4 / size**2:.0%} of the floor "
                    f"would be robots); use a larger arena.size or fewer robots"
                )
        return out

    def _add_robots(self, starts: np.ndarray) -> None:
        s = self.scenario
        r = s.robot
        moment = pymunk.moment_for_circle(r.mass, 0, RADIUS)
        self.robots: list[pymunk.Body] = []
        self.robot_shapes: list[pymunk.Circle] = []
        self.controls: list[pymunk.Body] = []
        for k, (x, y, h) in enumerate(starts):
            body = pymunk.Body(r.mass, moment)
            body.position = (float(x), float(y))
            body.angle = float(h)
            shape = pymunk.Circle(body, RADIUS)
            shape.friction = r.friction
            shape.filter = pymunk.ShapeFilter(group=k + 1, categories=CAT_ROBOT)
            self.space.add(body, shape)
            self.robots.append(body)
            self.robot_shapes.append(shape)
        for k, body in enumerate(self.robots):
            ctrl = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            ctrl.position = body.position
            drive = pymunk.PivotJoint(ctrl, body, (0, 0), (0, 0))
            drive.max_bias, drive.max_force = 0.0, r.motor_force
            steer = pymunk.GearJoint(ctrl, body, 0.0, 1.0)
            steer.max_bias, steer.max_force = 0.0, r.motor_force * r.axle / 2
            self.space.add(ctrl, drive, steer)
            self.controls.append(ctrl)

    def _read_ids(self) -> np.ndarray:
        buf = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, buf)
        ids = np.frombuffer(buf.int_buf(), dtype=np.uintp).astype(np.uint64)
        want = [self.box.id] + [b.id for b in self.robots] + [c.id for c in self.controls]
        # Rows follow insertion order (box, robots, controls), then the wall
        # body; pymunk.batch is experimental, so check rather than trust.
        if ids[: len(want)].tolist() != want or len(ids) != len(want) + 1:
            raise RuntimeError("pymunk.batch body order differs from insertion order")
        # id -> code: robot k -> k, box -> N, anything else (walls) -> N + 1
        self._codes = BodyCodes([(ids[: 1 + self.n_robots], self.n_robots)])
        codes = [self.n_robots] + list(range(self.n_robots))
        self._code_dict = dict(zip(ids[: 1 + self.n_robots].tolist(), codes))
        return ids

    def _use_vel(self, vel: np.ndarray) -> None:
        """Write every body's velocity from ``vel`` (its rows, C-contiguous) at each step; a batch passes a view of its own."""
        self._vel = vel
        self._vel_ch.use_floats(vel)

    # ------------------------------------------------------------------ state

    def _read_state(self) -> None:
        n = self.n_robots
        if self.sensing == "fast":
            ch = self._state_ch
            ch.clear()
            ch.get_bodies(self.space)
            st = ch.float_array().reshape(-1, 6).copy()  # one copy; views below
            self._vel[:] = st[:, 3:6]
            x, y = st[0, _POS].tolist()
            self._take_state(st, x, y, st[0, _ANGLE].item())
        else:
            self.positions = np.array([tuple(b.position) for b in self.robots]).reshape(n, 2)
            self.headings = np.array([b.angle for b in self.robots])
            self.velocities = np.array([tuple(b.velocity) for b in self.robots]).reshape(n, 2)
            self.spins = np.array([b.angular_velocity for b in self.robots])
            self.box_position = np.array(tuple(self.box.position))
            self.box_angle = float(self.box.angle)
            self._box_xy = (float(self.box_position[0]), float(self.box_position[1]))
        self._read_contacts()

    def _take_state(self, st: np.ndarray, box_x: float, box_y: float, box_angle: float) -> None:
        """This tick's state from ``st``, this world's ``_STATE`` rows (fresh each tick: the arrays are views of it).

        ``box_x``, ``box_y``, ``box_angle``: row 0's position and angle as Python floats
        (a batch reads every arena's in one call).
        """
        rows = self._rows_robot
        self.positions = st[rows, _POS]
        self.headings = st[rows, _ANGLE]
        self.velocities = st[rows, 3:5]
        self.spins = st[rows, 5]
        self.box_position = st[0, _POS]
        self.box_angle = box_angle
        self._box_xy = (box_x, box_y)

    def _read_contacts(self) -> None:
        """Touching pairs after the step: for bump switches and the collision count."""
        ch = self._arb_ch
        ch.clear()
        ch.get_arbiters(self.space)
        flat = memoryview(ch.int_bytes()).cast("P")  # (body a id, body b id, contact count) per arbiter
        if len(flat) <= 3 * self.FEW_CONTACTS:
            self._few_contacts(flat.tolist(), ch.float_bytes())
            return
        ints = np.frombuffer(ch.int_bytes(), dtype=np.uintp).reshape(-1, 3)
        normals = ch.float_array().reshape(-1, 2)
        robot, nx, ny, _, keys = touching(self._codes, ints, normals, np.zeros(len(ints), np.int64))
        self.contacts = ContactSet(robot, nx, ny)
        self.collisions += len(new_pairs(keys, self._pairs_prev))
        self._pairs_prev = keys
        self._pairs_prev_keys = None

    def _few_contacts(self, flat: list, normal_bytes: object) -> None:
        """``_read_contacts`` in plain Python: a few dozen arbiters cost less this way.

        ``flat`` holds (body a id, body b id, contact count) per arbiter;
        ``normal_bytes`` is the raw buffer of their normals (x, y).

        The touching pairs are also kept as a Python set, so the next tick's
        count of new collisions is a set difference, with no array round trip.
        """
        n = self.n_robots
        wall = n + 1
        code = self._code_dict
        rows, keys = [], set()
        flat_normals = None
        triples = iter(flat)
        for r, (ia, ib, count) in enumerate(zip(triples, triples, triples)):
            if not count:
                continue
            a, b = code.get(ia, wall), code.get(ib, wall)
            if a >= n and b >= n:
                continue
            if flat_normals is None:
                flat_normals = memoryview(normal_bytes).cast("d")
            x, y = flat_normals[2 * r], flat_normals[2 * r + 1]
            if a < n:
                rows.append((a, x, y))
            if b < n:
                rows.append((b, -x, -y))
            keys.add(a * (n + 2) + b if a < b else b * (n + 2) + a)  # min * (n + 2) + max
        self.contacts = ContactSet.of_rows(rows)
        prev = self._pairs_prev_keys
        if prev is None:
            prev = set(self._pairs_prev.tolist())
        if keys != prev:
            self.collisions += len(keys - prev)
            self._pairs_prev = np.array(sorted(keys), dtype=np.int64)
        self._pairs_prev_keys = keys

    # ------------------------------------------------------------------ public

    @property
    def speeds(self) -> Speeds:
        """The scenario's wheel speeds per motor command (diameters per tick)."""
        return self.scenario.speeds

    def truth(self) -> GroundTruth:
        """The state sensors read, as plain arrays."""
        return GroundTruth(
            positions=self.positions,
            headings=self.headings,
            velocities=self.velocities,
            command=self.command,
            box_position=self.box_position,
            box_angle=self.box_angle,
            box_size=self.scenario.box.size,
            box_light=self.scenario.box.light,
            arena_size=self.scenario.arena.size,
            dt=self.dt,
            contacts=self.contacts,
        )

    def generators(self, robots: np.ndarray) -> list[tuple[np.random.Generator, int]]:
        """Which generator draws the random bits of ``robots``: the world's one, for all (``run.TickWorld``)."""
        return [(self.rng, len(robots))]

    def resolve_specs(self, specs: "list[SensorSpec] | tuple[SensorSpec, ...]") -> tuple[SensorSpec, ...]:
        """The specs with the scenario's per-name overrides applied (draw these cones)."""
        return resolve_specs(specs, self.scenario)

    def sense(self, specs: "list[SensorSpec] | tuple[SensorSpec, ...]", robots: np.ndarray | None = None) -> np.ndarray:
        """Readings, float64 (len(specs), len(robots)); all robots when ``robots`` is None.

        Noise (Gaussian, sigma from the spec's ``noise`` option, a scenario
        override, or the scenario's ``noise``) is drawn from the world's rng.
        """
        idx = self._all if robots is None else np.asarray(robots, dtype=np.int64)
        plan, noise = self._plan_and_noise(specs)
        out = self.sensor.sense(self, plan, idx)
        for rows, sigma in noise:
            out[rows] += self.rng.normal(0.0, sigma, size=(rows.stop - rows.start, len(idx)))
        return out

    def _noise(self, plan: Plan) -> list[tuple[slice, float]]:
        """Runs of consecutive noisy rows with one sigma (its own option, else the scenario's default).

        One draw per run, row after row, takes the same numbers from the
        generator as one draw per row, in fewer calls: a photocell pair is one run.
        """
        own = dict(plan.noise)
        runs: list[tuple[slice, float]] = []
        for k in range(len(plan.specs)):
            sigma = own.get(k, self.scenario.noise)
            if sigma <= 0:
                continue
            if runs and runs[-1][0].stop == k and runs[-1][1] == sigma:
                runs[-1] = (slice(runs[-1][0].start, k + 1), sigma)
            else:
                runs.append((slice(k, k + 1), sigma))
        return runs

    def _plan(self, specs: "list[SensorSpec] | tuple[SensorSpec, ...]") -> Plan:
        """The digested sensor list, cached by identity (the tick loop passes the same list)."""
        return self._plan_and_noise(specs)[0]

    def _plan_and_noise(
        self, specs: "list[SensorSpec] | tuple[SensorSpec, ...]"
    ) -> tuple[Plan, list[tuple[slice, float]]]:
        """The plan and its noisy rows (``_noise``), both made once per sensor list."""
        hit = self._plans.get(id(specs))
        if hit is None or hit[0] is not specs:
            if len(self._plans) >= 64:  # callers passing fresh lists: keep the cache small
                self._plans.clear()
            plan = Plan.of(self.resolve_specs(specs))
            hit = (specs, plan, self._noise(plan))
            self._plans[id(specs)] = hit
        return hit[1], hit[2]

    def drive(self, left: np.ndarray, right: np.ndarray) -> None:
        """Set wheel target speeds (diameters per tick) for every robot.

        The control bodies move at the differential-drive velocity; the
        bounded joints then pull each robot after its control body.
        """
        left = np.asarray(left, dtype=np.float64)
        right = np.asarray(right, dtype=np.float64)
        if left.shape != (self.n_robots,) or right.shape != (self.n_robots,):
            raise ValueError(f"drive wants two arrays of {self.n_robots} wheel speeds")
        self.driver.drive(self, left, right)

    def step(self) -> None:
        """Advance one tick (the scenario's dt, in ``physics.substeps`` pymunk steps)."""
        space = self.space
        if self.sensing == "fast":
            self._vel_ch.set_bodies(space)
        h = self.dt / self.scenario.physics.substeps
        for _ in range(self.scenario.physics.substeps):
            step_space(space, h)
        self.tick += 1
        self._read_state()
        self.box_path.append(self._box_xy)

    @property
    def box_displacement(self) -> float:
        """How far the box's centre is from where it started, diameters."""
        return float(np.hypot(*(self.box_position - self.box_start)))

    @property
    def box_off_edge(self) -> bool:
        """The box's centre has left the arena square (the paper's "off the edge of the world")."""
        x, y = self._box_xy
        size = self.scenario.arena.size
        return not (0.0 <= x <= size and 0.0 <= y <= size)

    @property
    def finished(self) -> bool:
        """The stop condition: box pushed off the edge (and/or moved far enough)."""
        stop = self.scenario.stop
        if stop.box_off_edge and self.box_off_edge:
            return True
        return stop.box_displacement is not None and self.box_displacement >= stop.box_displacement

    def forward_speed(self) -> np.ndarray:
        """Each robot's speed along its heading, diameters per tick (signed)."""
        return (self.velocities[:, 0] * np.cos(self.headings) + self.velocities[:, 1] * np.sin(self.headings)) * self.dt

    def snapshot(self) -> Snapshot:
        """This tick's state as copies, safe to keep while the world moves on."""
        return Snapshot(
            tick=self.tick,
            positions=self.positions.copy(),
            headings=self.headings.copy(),
            box_position=(float(self.box_position[0]), float(self.box_position[1])),
            box_angle=self.box_angle,
            box_size=self.scenario.box.size,
            arena_size=self.scenario.arena.size,
            light=self.scenario.box.light,
            finished=self.finished,
        )

    def state_hash(self) -> str:
        """SHA-256 of every body's position, angle and velocity (determinism tests)."""
        import hashlib

        h = hashlib.sha256()
        for arr in (self.positions, self.headings, self.velocities, self.spins, self.box_position):
            h.update(np.ascontiguousarray(arr, dtype=np.float64).tobytes())
        h.update(np.float64(self.box_angle).tobytes())
        return h.hexdigest()
