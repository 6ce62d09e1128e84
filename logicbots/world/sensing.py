"""All robots' sensors at once, with numpy and a uniform-grid spatial hash.

Every sensor is a cone with its apex at the robot's centre: axis at
``direction`` degrees from the heading (positive = left), ``fov`` degrees
wide, reaching ``range`` diameters beyond the robot's rim.  A distance sensor
reports the *nearest point of any object inside the cone* — exact geometry,
not a fan of rays.  For a convex object K the nearest point of K ∩ cone is
either K's nearest point overall (if that lies in the cone) or the first hit
of one of the cone's two edge rays (the distance is convex, so a constrained
minimum sits on the constraint's boundary).  That rule gives closed forms for
discs (robots), the rotated square box and the four wall half-planes, and it
is also how the pymunk reference (``reference.py``: ``point_query`` for
nearest points, ``segment_query_first`` for the edge rays) computes the same
numbers independently.

Readings (float64):

* ``infrared``, ``sonar`` — nearest robot, box or wall: ``1 - gap/range``
  (1 touching, 0 nothing within range); ``gap`` = centre distance − 0.5.
* ``robot`` — the same, robots only.
* ``acoustic`` — loudness: the sum of ``1 - gap/range`` over every other
  robot in the cone (sound is not occluded).
* ``light`` — the ambient field at the sensor (on the rim, along its axis)
  plus ``box.light * (1 - gap/range)`` when the lit box is in the cone within
  range and no other robot crosses the sight line to its nearest seen point.
* ``switch`` — 1.0 when a contact touches the robot inside the cone; a
  backward-facing switch (|direction| > 90°) is also 1.0 when the robot is
  pushed backward: forward speed below ``min(0, commanded) - threshold``
  (option ``threshold``, default 0.01 d/tick) — the progress micro-switch.
* ``motion`` — the robot's speed along its heading, diameters per tick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..errors import NetlistError
from ..ir import SensorSpec
from .scenario import Ambient as AmbientConfig
from .scenario import Scenario

RADIUS = 0.5
OBSTACLE_KINDS = frozenset({"infrared", "sonar"})
ROBOT_KINDS = frozenset({"infrared", "sonar", "robot", "acoustic"})
#: Default backward-speed threshold of the progress switch, diameters per tick.
BACK_THRESHOLD = 0.01
#: Number of plane waves in the ambient light field.
AMBIENT_WAVES = 8


@dataclass(frozen=True)
class ContactSet:
    """Contacts after the last step: robot index and world angle toward the contact."""

    robot: np.ndarray
    angle: np.ndarray

    @classmethod
    def empty(cls) -> "ContactSet":
        return cls(np.zeros(0, np.int64), np.zeros(0))


@dataclass(frozen=True)
class GroundTruth:
    """What sensors look at: plain arrays, no pymunk."""

    positions: np.ndarray
    headings: np.ndarray
    velocities: np.ndarray
    command: np.ndarray
    box_position: np.ndarray
    box_angle: float
    box_size: float
    box_light: float
    arena_size: float
    dt: float
    contacts: ContactSet


@dataclass(frozen=True)
class Ambient:
    """Uniform level plus a smooth random field: a sum of plane waves from the seed.

    With photocell thresholds set at the ambient level, the field's ups and
    downs switch the cells at random as a robot drives — the hardware robots'
    "find" behaviour (paper §5).
    """

    level: float
    variation: float
    waves: np.ndarray  # (K, 2) wave vectors, radians per diameter
    phases: np.ndarray  # (K,)

    @classmethod
    def from_rng(cls, cfg: AmbientConfig, arena_size: float, rng: np.random.Generator) -> "Ambient":
        angle = rng.uniform(0.0, 2 * math.pi, AMBIENT_WAVES)
        wavelength = cfg.scale * rng.uniform(0.75, 1.5, AMBIENT_WAVES)
        phases = rng.uniform(0.0, 2 * math.pi, AMBIENT_WAVES)
        k = 2 * math.pi / wavelength
        waves = np.stack([k * np.cos(angle), k * np.sin(angle)], axis=1)
        return cls(cfg.level, cfg.variation, waves, phases)

    def at(self, xy: np.ndarray) -> np.ndarray:
        """Ambient light at points ``xy`` (..., 2); unit-variance field times ``variation``."""
        xy = np.asarray(xy, dtype=np.float64)
        if self.variation == 0:
            return np.full(xy.shape[:-1], self.level)
        field = np.cos(xy @ self.waves.T + self.phases).sum(axis=-1)
        return self.level + self.variation * math.sqrt(2.0 / len(self.phases)) * field


def resolve_specs(specs: Sequence[SensorSpec], scenario: Scenario) -> tuple[SensorSpec, ...]:
    """Apply the scenario's per-name sensor overrides (range, fov, direction, noise)."""
    out = []
    for spec in specs:
        if spec.kind not in ("infrared", "light", "sonar", "acoustic", "switch", "robot", "motion"):
            raise NetlistError(f"sensor '{spec.name}': the world has no '{spec.kind}' sensor", spec.loc)
        o = scenario.sensor_override(spec.name)
        if o is not None:
            options = dict(spec.options)
            if o.noise is not None:
                options["noise"] = o.noise
            spec = replace(
                spec,
                range=spec.range if o.range is None else o.range,
                fov=spec.fov if o.fov is None else o.fov,
                direction=spec.direction if o.direction is None else o.direction,
                options=tuple(options.items()),
            )
        out.append(spec)
    return tuple(out)


# ---------------------------------------------------------------- geometry


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles to [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def in_cone(bearing: np.ndarray, axis: np.ndarray, half: float) -> np.ndarray:
    return np.abs(wrap(bearing - axis)) <= half


def disc_in_cone(dist: np.ndarray, bearing: np.ndarray, axis: np.ndarray, half: float, r: float = RADIUS) -> np.ndarray:
    """Distance from the apex to the nearest point of a disc inside the cone (inf if none).

    The disc's centre is ``dist`` away at world angle ``bearing``.  If the
    centre direction is in the cone the answer is ``dist - r``; otherwise the
    nearer edge ray (``beta`` off the centre direction) may cut the disc.
    """
    if half >= math.pi:
        return dist - r
    off = np.abs(wrap(bearing - axis))
    beta = off - half
    sb = dist * np.sin(beta)
    cut = (beta > 0) & (beta < math.pi / 2) & (np.abs(sb) <= r)
    along = dist * np.cos(beta) - np.sqrt(np.maximum(r * r - sb * sb, 0.0))
    return np.where(beta <= 0, dist - r, np.where(cut, along, np.inf))


def ray_box(o: np.ndarray, u: np.ndarray, half: float) -> np.ndarray:
    """First hit of rays (origin ``o``, unit ``u``, box frame) on the square [-half, half]²."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - o) / u
        t2 = (half - o) / u
    near = np.nanmax(np.minimum(t1, t2), axis=-1)
    far = np.nanmin(np.maximum(t1, t2), axis=-1)
    hit = (near <= far) & (far >= 0)
    return np.where(hit, np.maximum(near, 0.0), np.inf)


def box_in_cone(
    p: np.ndarray, axis: np.ndarray, half: float, centre: np.ndarray, angle: float, size: float
) -> tuple[np.ndarray, np.ndarray]:
    """Distance from apexes ``p`` (M, 2) to the box's nearest point inside each cone, and that point."""
    ca, sa = math.cos(angle), math.sin(angle)
    d = p - centre
    o = np.stack([ca * d[:, 0] + sa * d[:, 1], -sa * d[:, 0] + ca * d[:, 1]], axis=1)
    h = size / 2
    nearest = np.clip(o, -h, h)
    v = nearest - o
    dist = np.hypot(v[:, 0], v[:, 1])
    bearing = np.arctan2(v[:, 1], v[:, 0]) + angle
    seen = (dist == 0) | (in_cone(bearing, axis, half) if half < math.pi else True)
    t = np.where(seen, dist, np.inf)
    point = p + np.stack([ca * v[:, 0] - sa * v[:, 1], sa * v[:, 0] + ca * v[:, 1]], axis=1)
    if half < math.pi:
        for edge in (axis - half, axis + half):
            local = edge - angle
            u = np.stack([np.cos(local), np.sin(local)], axis=1)
            te = ray_box(o, u, h)
            closer = (~seen) & (te < t)
            t = np.where(closer, te, t)
            hitp = p + te[:, None] * np.stack([np.cos(edge), np.sin(edge)], axis=1)
            point = np.where(closer[:, None], hitp, point)
    return t, point


#: The walls' inner faces: outward normal angle and a function of (x, y, size) → distance.
WALL_NORMALS = (math.pi, 0.0, -math.pi / 2, math.pi / 2)


def walls_in_cone(p: np.ndarray, axis: np.ndarray, half: float, size: float) -> np.ndarray:
    """Distance from apexes ``p`` to the nearest wall point inside each cone."""
    dists = (p[:, 0], size - p[:, 0], p[:, 1], size - p[:, 1])
    best = np.full(len(p), np.inf)
    for normal, d in zip(WALL_NORMALS, dists):
        if half >= math.pi:
            best = np.minimum(best, d)
            continue
        t = np.where(in_cone(np.full_like(axis, normal), axis, half), d, np.inf)
        for edge in (axis - half, axis + half):
            c = np.cos(edge - normal)
            with np.errstate(divide="ignore"):
                t = np.minimum(t, np.where(c > 1e-12, d / c, np.inf))
        best = np.minimum(best, t)
    return best


def proximity(t: np.ndarray, rng: float) -> np.ndarray:
    """``1 - gap/range`` for gap = t - radius within range, else 0."""
    gap = np.maximum(t - RADIUS, 0.0)
    return np.where(gap <= rng, 1.0 - gap / rng, 0.0)


class Grid:
    """Uniform-grid spatial hash over robot centres: pair candidates in O(N)."""

    _OFF = 1 << 20

    def __init__(self, positions: np.ndarray, cell: float) -> None:
        self.cell = cell
        self.positions = positions
        ij = np.floor(positions / cell).astype(np.int64)
        keys = self._key(ij)
        self.order = np.argsort(keys, kind="stable")
        self.keys = keys[self.order]

    def _key(self, ij: np.ndarray) -> np.ndarray:
        return (ij[:, 0] + self._OFF) * (2 * self._OFF) + (ij[:, 1] + self._OFF)

    def near(self, points: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Pairs (query index, robot index) with centre distance <= radius."""
        reach = int(math.ceil(radius / self.cell))
        qij = np.floor(points / self.cell).astype(np.int64)
        los, cnts = [], []
        for dx in range(-reach, reach + 1):
            for dy in range(-reach, reach + 1):
                k = self._key(qij + (dx, dy))
                lo = np.searchsorted(self.keys, k, "left")
                los.append(lo)
                cnts.append(np.searchsorted(self.keys, k, "right") - lo)
        lo = np.concatenate(los)
        cnt = np.concatenate(cnts)
        q = np.tile(np.arange(len(points)), len(los))
        total = int(cnt.sum())
        qi = np.repeat(q, cnt)
        slot = np.repeat(lo - (np.cumsum(cnt) - cnt), cnt) + np.arange(total)
        j = self.order[slot]
        d = self.positions[j] - points[qi]
        keep = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] <= radius * radius
        return qi[keep], j[keep]


# ---------------------------------------------------------------- sensing


def cone_of(spec: SensorSpec) -> tuple[float, float]:
    """(axis offset from the heading, half-width), radians."""
    return math.radians(spec.direction), math.radians(min(spec.fov, 360.0)) / 2


def sense_fast(specs: Sequence[SensorSpec], truth: GroundTruth, ambient: Ambient, idx: np.ndarray) -> np.ndarray:
    """Readings (len(specs), len(idx)) for robots ``idx``; see the module docstring."""
    n_q = len(idx)
    out = np.zeros((len(specs), n_q))
    if n_q == 0:
        return out
    p = truth.positions[idx]
    heading = truth.headings[idx]
    n_all = len(truth.positions)

    pairs = None
    robot_specs = [k for k, s in enumerate(specs) if s.kind in ROBOT_KINDS]
    grid = None
    if n_all > 1 and (robot_specs or any(s.kind == "light" for s in specs)):
        reach = max([specs[k].range for k in robot_specs] + [1.0]) + 2 * RADIUS
        grid = Grid(truth.positions, max(reach, 2.0))
        if robot_specs:
            qi, j = grid.near(p, reach)
            mine = j != idx[qi]
            qi, j = qi[mine], j[mine]
            d = truth.positions[j] - p[qi]
            pairs = (qi, np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0]))

    for k, spec in enumerate(specs):
        off, half = cone_of(spec)
        axis = heading + off
        kind = spec.kind
        if kind in ROBOT_KINDS:
            t = np.full(n_q, np.inf)
            if pairs is not None:
                qi, dist, bearing = pairs
                tp = disc_in_cone(dist, bearing, axis[qi], half)
                if kind == "acoustic":
                    out[k] = np.bincount(qi, weights=proximity(tp, spec.range), minlength=n_q)
                    continue
                np.minimum.at(t, qi, tp)
            if kind in OBSTACLE_KINDS:
                tb, _ = box_in_cone(p, axis, half, truth.box_position, truth.box_angle, truth.box_size)
                t = np.minimum(t, np.minimum(tb, walls_in_cone(p, axis, half, truth.arena_size)))
            out[k] = proximity(t, spec.range)
        elif kind == "light":
            out[k] = _light(spec, p, axis, half, idx, truth, ambient, grid)
        elif kind == "switch":
            out[k] = _switch(spec, idx, heading, off, half, truth)
        elif kind == "motion":
            v = truth.velocities[idx]
            out[k] = (v[:, 0] * np.cos(heading) + v[:, 1] * np.sin(heading)) * truth.dt
    return out


def _light(
    spec: SensorSpec,
    p: np.ndarray,
    axis: np.ndarray,
    half: float,
    idx: np.ndarray,
    truth: GroundTruth,
    ambient: Ambient,
    grid: Grid | None,
) -> np.ndarray:
    mount = p + RADIUS * np.stack([np.cos(axis), np.sin(axis)], axis=1)
    value = ambient.at(mount)
    t, point = box_in_cone(p, axis, half, truth.box_position, truth.box_angle, truth.box_size)
    lit = np.flatnonzero(t - RADIUS <= spec.range)
    if len(lit) == 0:
        return value
    a, b = p[lit], point[lit]
    if grid is not None:
        seg = b - a
        length2 = np.maximum((seg * seg).sum(axis=1), 1e-300)
        mid = (a + b) / 2
        reach = float(np.sqrt(length2.max())) / 2 + RADIUS
        qi, j = grid.near(mid, reach)
        other = j != idx[lit[qi]]
        qi, j = qi[other], j[other]
        c = truth.positions[j] - a[qi]
        s = np.clip((c * seg[qi]).sum(axis=1) / length2[qi], 0.0, 1.0)
        miss = c - s[:, None] * seg[qi]
        blocks = (miss * miss).sum(axis=1) < RADIUS * RADIUS
        shaded = np.bincount(qi[blocks], minlength=len(lit)) > 0
        lit = lit[~shaded]
    value[lit] += truth.box_light * proximity(t[lit], spec.range)
    return value


def _switch(
    spec: SensorSpec, idx: np.ndarray, heading: np.ndarray, off: float, half: float, truth: GroundTruth
) -> np.ndarray:
    n_all = len(truth.positions)
    where = np.full(n_all, -1, dtype=np.int64)
    where[idx] = np.arange(len(idx))
    c = truth.contacts
    slot = where[c.robot] if len(c.robot) else np.zeros(0, np.int64)
    mine = slot >= 0
    slot, angle = slot[mine], c.angle[mine]
    hit = in_cone(angle, heading[slot] + off, half) if half < math.pi else np.ones(len(slot), bool)
    out = (np.bincount(slot[hit], minlength=len(idx)) > 0).astype(np.float64)
    if math.cos(math.radians(spec.direction)) < 0:
        v = truth.velocities[idx]
        forward = (v[:, 0] * np.cos(heading) + v[:, 1] * np.sin(heading)) * truth.dt
        threshold = float(dict(spec.options).get("threshold", BACK_THRESHOLD))
        pushed = forward < np.minimum(0.0, truth.command[idx]) - threshold
        out = np.maximum(out, pushed.astype(np.float64))
    return out
