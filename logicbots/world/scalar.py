"""The fast sensors for a handful of robots, in plain Python floats.

Why a second fast path: a numpy call costs about a microsecond whatever the
size of its arrays, and vectorised sensing of six sensor kinds takes a few
hundred calls — which, for the paper's 5 robots, is most of a tick.  Here
the same definitions as ``sensing.py`` (the same dot-product cone tests,
the same closed forms, the same order of float operations where it matters)
run robot by robot with early rejection of anything out of reach, which is
several times quicker below :data:`SCALAR_BELOW` robots.  The tests hold it
against the pymunk reference like the numpy path, and against the numpy path
on random scenes.

Speed without changing a bit: everything that depends only on the sensor
list is digested once per :class:`~logicbots.world.sensing.Plan`
(:class:`_Digest`), and sensors sharing a cone share its box geometry and
ambient sample.  The early-outs only skip work whose result would be thrown
away — a box whose bounding circle misses a cone, the edge ray on the far
side of the box's nearest point, a box farther than what an obstacle sensor
already sees, a wall face or a shading robot out of reach — each with
:data:`BOUND_SLACK` to spare, so every reading that is computed goes through
the same float operations as the plain loop.
"""

from __future__ import annotations

import math

import numpy as np

from .sensing import RADIUS, Ambient, GroundTruth, Plan

#: Up to this many robots in the world, sense with this module.
SCALAR_BELOW = 16

INF = math.inf
R2 = RADIUS * RADIUS
#: Relative slack on every geometric skip: a skip must never drop a result
#: that the unskipped arithmetic (rounding ~1e-15) would have found.
BOUND_SLACK = 1e-9
#: Lattices up to this many points are read through nested Python lists
#: (quicker than ``ndarray.item``); larger ones are not copied.
LATTICE_LIST_MAX = 1 << 18


def _ray_box(ox: float, oy: float, ux: float, uy: float, h: float) -> float:
    """First hit of a ray (box frame) on the square [-h, h]², slab method; inf if none."""
    if ux != 0.0:
        a, b = (-h - ox) / ux, (h - ox) / ux
        lo, hi = (a, b) if a < b else (b, a)
    elif -h <= ox <= h:
        lo, hi = -INF, INF
    else:
        return INF
    if uy != 0.0:
        a, b = (-h - oy) / uy, (h - oy) / uy
        lo2, hi2 = (a, b) if a < b else (b, a)
    elif -h <= oy <= h:
        lo2, hi2 = -INF, INF
    else:
        return INF
    near = lo if lo > lo2 else lo2
    far = hi if hi < hi2 else hi2
    if near <= far and far >= 0:
        return near if near > 0.0 else 0.0
    return INF


def _prox(t: float, rng: float) -> float:
    gap = t - RADIUS
    if gap < 0.0:
        gap = 0.0
    return 1.0 - gap / rng if gap <= rng else 0.0


class _Digest:
    """A plan's arrays as Python lists and per-sensor constants, made once per plan.

    The plan is reused every tick, so none of this is worth recomputing per
    call; building it costs a few hundred microseconds once.  Each per-sensor
    tuple carries ``u``, the sensor's axis among the plan's distinct offsets:
    sensors on one axis share its cos and sin, computed once per robot.
    """

    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        specs = plan.specs
        self.n_s = len(specs)
        kinds = [s.kind for s in specs]
        off = plan.off.tolist()
        ch = plan.cos_half[:, 0].tolist()
        ce = plan.cos_edge[:, 0].tolist()
        sh = plan.sin_half[:, 0].tolist()
        rng = plan.range.tolist()
        # Distinct offsets, told apart by sign too: heading + 0.0 and heading
        # + (-0.0) differ at heading -0.0, and sin keeps the zero's sign.
        axes: dict[tuple[float, float], int] = {}

        def axis(k: int) -> int:
            return axes.setdefault((off[k], math.copysign(1.0, off[k])), len(axes))

        robot_rows = plan.robot_rows.tolist()
        # (row, axis, (range + 2 radii)², acoustic?, cos/sin half, range) of every robot-seeing sensor.
        self.robot_sensors = [
            (k, axis(k), (rng[k] + 2 * RADIUS) * (rng[k] + 2 * RADIUS), kinds[k] == "acoustic", ch[k], sh[k], rng[k])
            for k in robot_rows
        ]
        self.nearest = [(k, rng[k]) for k in robot_rows if kinds[k] != "acoustic"]
        reach = max((rng[k] for k in robot_rows), default=0.0) + 2 * RADIUS
        self.reach2 = reach * reach
        obstacle_rows = plan.obstacle_rows.tolist()
        obstacle = set(obstacle_rows)
        box_rows = plan.box_rows.tolist()
        self.box_range = max((rng[k] for k in box_rows), default=0.0)
        # Box sensors with the same cone (a photocell and a short-range "near"
        # cell on one axis) see the same nearest box point: one computation
        # per distinct cone, then each row applies its own range.
        cones: dict[tuple[float, float, float, float], list[int]] = {}
        for k in box_rows:
            cones.setdefault((off[k], ch[k], ce[k], sh[k]), []).append(k)
        self.box_cones = [
            (
                axis(rows[0]),
                max(rng[k] for k in rows),
                all(k in obstacle for k in rows),
                ch[rows[0]],
                ce[rows[0]],
                sh[rows[0]],
                [(k, rng[k], k in obstacle) for k in rows],
                [k for k in rows if k in obstacle],
            )
            for rows in cones.values()
        ]
        self.wall_reach = max((rng[k] for k in obstacle_rows), default=0.0) + RADIUS
        # (row, axis, farthest wall distance that can still read > 0 with slack
        # for rounding, range, cos half, cos/sin of the true half-width).
        self.wall_sensors = [
            (k, axis(k), (rng[k] + RADIUS) * (1.0 + BOUND_SLACK), rng[k], ch[k], ce[k], sh[k]) for k in obstacle_rows
        ]
        # Light sensors on the same axis sample the ambient field at the same
        # point: one lookup per distinct offset, shared by its rows.
        groups: dict[float, list[int]] = {}
        for k in plan.light_rows.tolist():
            groups.setdefault(off[k], []).append(k)
        self.light_groups = [(axis(rows[0]), rows) for rows in groups.values()]
        self.light_rows = [k for rows in groups.values() for k in rows]
        # A switch's axis is only needed while the robot touches something:
        # (row, offset, back?, threshold, cos half), its cos and sin taken then.
        self.switches = [
            (k, off[k], bool(back), float(threshold), ch[k])
            for k, back, threshold in zip(plan.switch_rows.tolist(), plan.switch_back, plan.switch_threshold)
        ]
        self.motion_rows = plan.motion_rows.tolist()
        self.needs_forward = bool(self.motion_rows) or any(back for _, _, back, _, _ in self.switches)
        self.offsets = [o for o, _ in axes]


_DIGESTS: dict[int, _Digest] = {}
_LATTICES: dict[int, tuple[np.ndarray, list]] = {}


def _digest(plan: Plan) -> _Digest:
    """The plan's :class:`_Digest`, cached by identity (the world caches plans the same way)."""
    hit = _DIGESTS.get(id(plan))
    if hit is None or hit.plan is not plan:
        if len(_DIGESTS) >= 64:
            _DIGESTS.clear()
        hit = _DIGESTS[id(plan)] = _Digest(plan)
    return hit


def _lattice_rows(lattice: np.ndarray) -> list | None:
    """The ambient lattice as nested lists (cached by identity), or None if too large to copy."""
    if lattice.size > LATTICE_LIST_MAX:
        return None
    hit = _LATTICES.get(id(lattice))
    if hit is None or hit[0] is not lattice:
        if len(_LATTICES) >= 16:
            _LATTICES.clear()
        hit = _LATTICES[id(lattice)] = (lattice, lattice.tolist())
    return hit[1]


def sense_scalar(plan: Plan, truth: GroundTruth, ambient: Ambient, idx: np.ndarray) -> np.ndarray:
    """Readings (len(specs), len(idx)), equal to ``sensing.sense_fast`` to rounding."""
    d = _digest(plan)
    n_s = d.n_s
    if len(idx) == 0 or n_s == 0:
        return np.zeros((n_s, len(idx)))
    il = idx.tolist()
    xs, ys = truth.positions.T.tolist()
    hs = truth.headings.tolist()
    heads = [hs[i] for i in il]
    # cos and sin of every queried robot's distinct sensor axes, robot by robot.
    offsets = d.offsets
    m = len(offsets)
    angles = [h + o for h in heads for o in offsets]
    cos_all = list(map(math.cos, angles))
    sin_all = list(map(math.sin, angles))
    n_all = len(xs)
    robot_sensors, nearest, reach2 = d.robot_sensors, d.nearest, d.reach2
    box_cones, wall_sensors, wall_reach = d.box_cones, d.wall_sensors, d.wall_reach
    light_groups, light_rows = d.light_groups, d.light_rows
    switches, motion_rows, needs_forward = d.switches, d.motion_rows, d.needs_forward
    see_robots = bool(robot_sensors) and n_all > 1
    # Other robots' offsets are needed by robot cones and by the lit box's sight lines.
    need_rel = see_robots or (bool(light_rows) and n_all > 1)
    points = list(zip(xs, ys)) if need_rel else []
    rel: list[tuple[float, float, float]] = []
    box_far = truth.box_size * math.sqrt(0.5) + d.box_range + RADIUS
    box_far2 = box_far * box_far if box_cones else -1.0
    bcx, bcy = truth.box_position.tolist()
    bang = truth.box_angle
    ca, sa = math.cos(bang), math.sin(bang)
    half_box = truth.box_size / 2
    bound = half_box * math.sqrt(2.0) * (1.0 + BOUND_SLACK) + BOUND_SLACK  # the box's bounding circle
    bound2 = bound * bound
    size = truth.arena_size
    slack = BOUND_SLACK * (1.0 + size)  # far above the rounding of lengths on this scale
    flat_ambient = ambient.variation == 0
    lat = ambient.lattice
    lat_rows = None if flat_ambient else _lattice_rows(lat)
    top = lat.shape[0] - 1.000001
    level, variation, spacing = ambient.level, ambient.variation, ambient.spacing
    box_light = truth.box_light
    touches: dict[int, list[tuple[float, float]]] = {}
    if switches:
        c = truth.contacts
        for r, nx, ny in zip(c.robot.tolist(), c.nx.tolist(), c.ny.tolist()):
            if r in touches:
                touches[r].append((nx, ny))
            else:
                touches[r] = [(nx, ny)]
    if needs_forward:
        vxs, vys = truth.velocities.T.tolist()
        cos_h = list(map(math.cos, heads))
        sin_h = list(map(math.sin, heads))
        cmd = truth.command.tolist()
        dt = truth.dt

    cols = []
    base = 0
    for j, i in enumerate(il):
        col = [0.0] * n_s
        px, py = xs[i], ys[i]
        ax = cos_all[base : base + m]
        ay = sin_all[base : base + m]
        base += m
        t = [INF] * n_s
        if need_rel:
            # Every other robot's centre from this one, and its squared distance.
            rel = [(rx := x - px, ry := y - py, rx * rx + ry * ry) for x, y in points]
            del rel[i]

        if see_robots:
            for dx, dy, d2 in rel:
                if d2 > reach2:
                    continue
                dist = math.hypot(dx, dy)
                for k, u, lim2, loud, c_h, s_h, rng_k in robot_sensors:
                    if d2 > lim2:
                        continue
                    a_x, a_y = ax[u], ay[u]
                    along_axis = dx * a_x + dy * a_y
                    across = abs(dx * a_y - dy * a_x)
                    if along_axis >= dist * c_h:
                        tk = dist - RADIUS
                    else:
                        cos_b = along_axis * c_h + across * s_h
                        sin_b = across * c_h - along_axis * s_h
                        if cos_b > 0 and sin_b <= RADIUS:
                            rest = R2 - sin_b * sin_b
                            tk = cos_b - math.sqrt(rest if rest > 0.0 else 0.0)
                        else:
                            continue
                    if loud:
                        col[k] += _prox(tk, rng_k)
                    elif tk < t[k]:
                        t[k] = tk

        if wall_sensors:
            # The nearest wall's distance (min(), without the call: ties are equal values).
            edge = px if px < size - px else size - px
            if py < edge:
                edge = py
            if size - py < edge:
                edge = size - py
            if edge <= wall_reach:
                faces = ((px, -1.0, 0.0), (size - px, 1.0, 0.0), (py, 0.0, -1.0), (size - py, 0.0, 1.0))
                for k, u, lim, rng_k, c_h, c_e, s_h in wall_sensors:
                    if edge - RADIUS > rng_k:
                        continue
                    a_x, a_y = ax[u], ay[u]
                    best = t[k]
                    edges_k = ((a_x * c_e + a_y * s_h, a_y * c_e - a_x * s_h), (a_x * c_e - a_y * s_h, a_y * c_e + a_x * s_h))
                    for dw, nx, ny in faces:
                        if dw > lim:
                            continue  # seen at >= dw (edge rays: dw / cos), beyond range: reads 0 either way
                        if nx * a_x + ny * a_y >= c_h and dw < best:
                            best = dw
                        for ex, ey in edges_k:
                            c = nx * ex + ny * ey
                            if c > 1e-12 and dw / c < best:
                                best = dw / c
                    t[k] = best

        lit = []  # (rows, tb, qx, qy): light rows that see the lit box, by cone
        dcx, dcy = px - bcx, py - bcy
        dc2 = dcx * dcx + dcy * dcy
        if dc2 <= box_far2:
            ox, oy = ca * dcx + sa * dcy, ca * dcy - sa * dcx
            cx = -half_box if ox < -half_box else (half_box if ox > half_box else ox)
            cy = -half_box if oy < -half_box else (half_box if oy > half_box else oy)
            vx, vy = cx - ox, cy - oy
            dist = math.hypot(vx, vy)
            wx, wy = ca * vx - sa * vy, sa * vx + ca * vy
            for u, reach_k, obstacle_only, c_h, c_e, s_h, rows, obstacles in box_cones:
                if dist - RADIUS > reach_k:
                    continue  # every point of the box is out of these sensors' range
                if obstacle_only:
                    # Nothing of the box is nearer than ``dist`` (an edge-ray
                    # hit only up to rounding, hence the slack): a sensor that
                    # already sees a robot or wall that close cannot change.
                    for r in obstacles:
                        if t[r] > dist - slack:
                            break
                    else:
                        continue
                a_x, a_y = ax[u], ay[u]
                if dist == 0 or wx * a_x + wy * a_y >= dist * c_h:
                    tb, qx, qy = dist, px + wx, py + wy  # no edge ray can come closer
                else:
                    if c_e > 0.0 and dc2 > bound2:
                        # A cone narrower than a half-plane that misses the
                        # box's bounding circle: neither edge ray can hit.
                        # (The circle's centre, seen from the apex, is -dc.)
                        along = -(dcx * a_x + dcy * a_y)
                        across = abs(dcy * a_x - dcx * a_y)
                        if along * c_e + across * s_h < 0.0 or across * c_e - along * s_h > bound:
                            continue
                    tb, qx, qy = INF, px + wx, py + wy
                    # The two edge rays: the axis turned by -half and by +half.
                    # The nearest point in the cone lies on an edge whose line
                    # has the box's overall nearest point w strictly outside
                    # (from the minimum on the edge, moving toward w lowers the
                    # distance along K, so it must leave the cone there), so an
                    # edge with w clearly inside its line is never nearer.
                    inside = -BOUND_SLACK * (1.0 + dist)
                    ex, ey = a_x * c_e + a_y * s_h, a_y * c_e - a_x * s_h
                    if wx * ey - wy * ex >= inside:
                        te = _ray_box(ox, oy, ca * ex + sa * ey, ca * ey - sa * ex, half_box)
                        if te < tb:
                            tb, qx, qy = te, px + te * ex, py + te * ey
                    ex, ey = a_x * c_e - a_y * s_h, a_y * c_e + a_x * s_h
                    if wy * ex - wx * ey >= inside:
                        te = _ray_box(ox, oy, ca * ex + sa * ey, ca * ey - sa * ex, half_box)
                        if te < tb:
                            tb, qx, qy = te, px + te * ex, py + te * ey
                seen = None
                for r, rng_r, is_obstacle in rows:
                    if dist - RADIUS > rng_r:
                        continue
                    if is_obstacle:
                        if tb < t[r]:
                            t[r] = tb
                    elif tb - RADIUS <= rng_r:
                        if seen is None:
                            seen = []
                            lit.append((seen, tb, qx, qy))
                        seen.append((r, rng_r))

        for k, rng_k in nearest:
            tk = t[k]
            if tk != INF:  # nothing seen reads 0.0, as the list starts
                col[k] = _prox(tk, rng_k)

        if flat_ambient:
            for r in light_rows:
                col[r] = level
        else:
            for u, rows in light_groups:
                x = px + RADIUS * ax[u]
                y = py + RADIUS * ay[u]
                gx, gy = x / spacing, y / spacing
                gx = 0.0 if gx < 0.0 else (top if gx > top else gx)  # min(max(., 0), top), without the calls
                gy = 0.0 if gy < 0.0 else (top if gy > top else gy)
                ix, iy = int(gx), int(gy)
                fx, fy = gx - ix, gy - iy
                fx0 = 1 - fx
                if lat_rows is not None:
                    row0, row1 = lat_rows[ix], lat_rows[ix + 1]
                    low = row0[iy] * fx0 + row1[iy] * fx
                    high = row0[iy + 1] * fx0 + row1[iy + 1] * fx
                else:
                    low = lat.item(ix, iy) * fx0 + lat.item(ix + 1, iy) * fx
                    high = lat.item(ix, iy + 1) * fx0 + lat.item(ix + 1, iy + 1) * fx
                value = level + variation * (low * (1 - fy) + high * fy)
                for r in rows:
                    col[r] = value
        for seen, tb, qx, qy in lit:
            # One sight line per cone: rows sharing it share its shade.
            sx, sy = qx - px, qy - py
            length2 = max(sx * sx + sy * sy, 1e-300)
            # A robot farther than the sight line's length + a radius cannot touch it.
            near = (math.sqrt(length2) + RADIUS) * (1.0 + BOUND_SLACK) + BOUND_SLACK
            near2 = near * near
            for cx, cy, c2 in rel:
                if c2 > near2:
                    continue
                s = (cx * sx + cy * sy) / length2
                s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
                mx, my = cx - s * sx, cy - s * sy
                if mx * mx + my * my < R2:
                    break  # shaded
            else:
                for r, rng_r in seen:
                    col[r] += box_light * _prox(tb, rng_r)

        if needs_forward:
            forward = (vxs[i] * cos_h[j] + vys[i] * sin_h[j]) * dt
            for k in motion_rows:
                col[k] = forward
        if switches:
            touching = touches.get(i, ())
            for k, o, back, threshold, c_h in switches:
                hit = False
                if back:
                    c = cmd[i]
                    hit = forward < (c if c < 0.0 else 0.0) - threshold  # min(0.0, c), without the call
                if not hit and touching:
                    a_x, a_y = math.cos(hs[i] + o), math.sin(hs[i] + o)
                    for nx, ny in touching:
                        if nx * a_x + ny * a_y >= c_h:
                            hit = True
                            break
                col[k] = 1.0 if hit else 0.0
        cols.append(col)
    return np.array(cols, dtype=np.float64).T.copy()
