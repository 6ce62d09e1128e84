"""The fast sensors for a handful of robots, in plain Python floats.

Why a second fast path: a numpy call costs about a microsecond whatever the
size of its arrays, and vectorised sensing of six sensor kinds takes a few
hundred calls — which, for the paper's 5 robots, is most of a tick.  Here
the same definitions as ``sensing.py`` (the same dot-product cone tests,
the same closed forms, the same order of float operations where it matters)
run robot by robot with early rejection of anything out of reach, which is
several times quicker below :data:`SCALAR_BELOW` robots.  The tests hold it
against the pymunk reference like the numpy path.
"""

from __future__ import annotations

import math

import numpy as np

from .sensing import RADIUS, Ambient, GroundTruth, Plan

#: Up to this many robots in the world, sense with this module.
SCALAR_BELOW = 16

INF = math.inf
R2 = RADIUS * RADIUS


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


_LISTS: dict[int, tuple] = {}


def _lists(plan: Plan) -> tuple:
    """The plan's arrays as Python lists, made once per plan (it is reused every tick)."""
    hit = _LISTS.get(id(plan))
    if hit is None or hit[0] is not plan:
        if len(_LISTS) >= 64:
            _LISTS.clear()
        lists = (
            [s.kind for s in plan.specs],
            plan.off.tolist(),
            plan.cos_half[:, 0].tolist(),
            plan.cos_edge[:, 0].tolist(),
            plan.sin_half[:, 0].tolist(),
            plan.range.tolist(),
            plan.robot_rows.tolist(),
            set(plan.obstacle_rows.tolist()),
            plan.box_rows.tolist(),
            plan.light_rows.tolist(),
        )
        hit = _LISTS[id(plan)] = (plan, lists)
    return hit[1]


def sense_scalar(plan: Plan, truth: GroundTruth, ambient: Ambient, idx: np.ndarray) -> np.ndarray:
    """Readings (len(specs), len(idx)), equal to ``sensing.sense_fast`` to rounding."""
    specs = plan.specs
    n_s = len(specs)
    out = np.zeros((n_s, len(idx)))
    if len(idx) == 0:
        return out
    xs = truth.positions[:, 0].tolist()
    ys = truth.positions[:, 1].tolist()
    hs = truth.headings.tolist()
    n_all = len(xs)
    kinds, off, ch, ce, sh, rng, robot_rows, obstacle, box_rows, light_rows = _lists(plan)
    reach = max((rng[k] for k in robot_rows), default=0.0) + 2 * RADIUS
    box_far = truth.box_size * math.sqrt(0.5) + max((rng[k] for k in box_rows), default=0.0) + RADIUS
    wall_reach = max((rng[k] for k in obstacle), default=0.0) + RADIUS
    bcx, bcy = float(truth.box_position[0]), float(truth.box_position[1])
    bang = truth.box_angle
    ca, sa = math.cos(bang), math.sin(bang)
    half_box = truth.box_size / 2
    size = truth.arena_size
    lat = ambient.lattice
    top = lat.shape[0] - 1.000001
    contacts = [[] for _ in range(n_all)]
    for r, nx, ny in zip(truth.contacts.robot.tolist(), truth.contacts.nx.tolist(), truth.contacts.ny.tolist()):
        contacts[r].append((nx, ny))

    for m, i in enumerate(idx.tolist()):
        px, py, heading = xs[i], ys[i], hs[i]
        axes = [heading + o for o in off]
        ax = [math.cos(a) for a in axes]
        ay = [math.sin(a) for a in axes]
        t = [INF] * n_s

        if robot_rows and n_all > 1:
            for j in range(n_all):
                if j == i:
                    continue
                dx, dy = xs[j] - px, ys[j] - py
                d2 = dx * dx + dy * dy
                if d2 > reach * reach:
                    continue
                dist = math.hypot(dx, dy)
                for k in robot_rows:
                    lim = rng[k] + 2 * RADIUS
                    if d2 > lim * lim:
                        continue
                    along_axis = dx * ax[k] + dy * ay[k]
                    across = abs(dx * ay[k] - dy * ax[k])
                    if along_axis >= dist * ch[k]:
                        tk = dist - RADIUS
                    else:
                        cos_b = along_axis * ch[k] + across * sh[k]
                        sin_b = across * ch[k] - along_axis * sh[k]
                        if cos_b > 0 and sin_b <= RADIUS:
                            rest = R2 - sin_b * sin_b
                            tk = cos_b - math.sqrt(rest if rest > 0.0 else 0.0)
                        else:
                            continue
                    if kinds[k] == "acoustic":
                        out[k, m] += _prox(tk, rng[k])
                    elif tk < t[k]:
                        t[k] = tk

        lit: list[tuple[int, float, float, float]] = []
        dcx, dcy = px - bcx, py - bcy
        if box_rows and dcx * dcx + dcy * dcy <= box_far * box_far:
            ox, oy = ca * dcx + sa * dcy, ca * dcy - sa * dcx
            vx = min(max(ox, -half_box), half_box) - ox
            vy = min(max(oy, -half_box), half_box) - oy
            dist = math.hypot(vx, vy)
            wx, wy = ca * vx - sa * vy, sa * vx + ca * vy
            for k in box_rows:
                if dist - RADIUS > rng[k]:
                    continue  # every point of the box is out of this sensor's range
                if dist == 0 or wx * ax[k] + wy * ay[k] >= dist * ch[k]:
                    tb, qx, qy = dist, px + wx, py + wy  # no edge ray can come closer
                else:
                    tb, qx, qy = INF, px + wx, py + wy
                    for sgn in (1.0, -1.0):
                        ex = ax[k] * ce[k] + sgn * ay[k] * sh[k]
                        ey = ay[k] * ce[k] - sgn * ax[k] * sh[k]
                        te = _ray_box(ox, oy, ca * ex + sa * ey, ca * ey - sa * ex, half_box)
                        if te < tb:
                            tb, qx, qy = te, px + te * ex, py + te * ey
                if k in obstacle:
                    if tb < t[k]:
                        t[k] = tb
                elif tb - RADIUS <= rng[k]:
                    lit.append((k, tb, qx, qy))

        edge = min(px, size - px, py, size - py)
        if obstacle and edge <= wall_reach:
            faces = ((px, -1.0, 0.0), (size - px, 1.0, 0.0), (py, 0.0, -1.0), (size - py, 0.0, 1.0))
            for k in obstacle:
                if edge - RADIUS > rng[k]:
                    continue
                best = t[k]
                edges_k = (
                    (ax[k] * ce[k] + ay[k] * sh[k], ay[k] * ce[k] - ax[k] * sh[k]),
                    (ax[k] * ce[k] - ay[k] * sh[k], ay[k] * ce[k] + ax[k] * sh[k]),
                )
                for d, nx, ny in faces:
                    if nx * ax[k] + ny * ay[k] >= ch[k] and d < best:
                        best = d
                    for ex, ey in edges_k:
                        c = nx * ex + ny * ey
                        if c > 1e-12 and d / c < best:
                            best = d / c
                t[k] = best

        for k in robot_rows:
            if kinds[k] != "acoustic":
                out[k, m] = _prox(t[k], rng[k])

        for k in light_rows:
            x = px + RADIUS * ax[k]
            y = py + RADIUS * ay[k]
            if ambient.variation == 0:
                value = ambient.level
            else:
                gx = min(max(x / ambient.spacing, 0.0), top)
                gy = min(max(y / ambient.spacing, 0.0), top)
                ix, iy = int(gx), int(gy)
                fx, fy = gx - ix, gy - iy
                low = lat.item(ix, iy) * (1 - fx) + lat.item(ix + 1, iy) * fx
                high = lat.item(ix, iy + 1) * (1 - fx) + lat.item(ix + 1, iy + 1) * fx
                value = ambient.level + ambient.variation * (low * (1 - fy) + high * fy)
            out[k, m] = value
        for k, tb, qx, qy in lit:
            sx, sy = qx - px, qy - py
            length2 = max(sx * sx + sy * sy, 1e-300)
            shaded = False
            for j in range(n_all):
                if j == i:
                    continue
                cx, cy = xs[j] - px, ys[j] - py
                s = (cx * sx + cy * sy) / length2
                s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
                mx, my = cx - s * sx, cy - s * sy
                if mx * mx + my * my < R2:
                    shaded = True
                    break
            if not shaded:
                out[k, m] += truth.box_light * _prox(tb, rng[k])

    if len(plan.switch_rows) or len(plan.motion_rows):
        _switch_motion(plan, out, idx, truth, contacts)
    return out


def _switch_motion(plan: Plan, out: np.ndarray, idx: np.ndarray, truth: GroundTruth, contacts: list) -> None:
    vx = truth.velocities[:, 0].tolist()
    vy = truth.velocities[:, 1].tolist()
    hs = truth.headings.tolist()
    cmd = truth.command.tolist()
    off = plan.off.tolist()
    ch = plan.cos_half[:, 0].tolist()
    for m, i in enumerate(idx.tolist()):
        h = hs[i]
        forward = (vx[i] * math.cos(h) + vy[i] * math.sin(h)) * truth.dt
        for n, k in enumerate(plan.switch_rows.tolist()):
            ax, ay = math.cos(h + off[k]), math.sin(h + off[k])
            hit = any(nx * ax + ny * ay >= ch[k] for nx, ny in contacts[i])
            if plan.switch_back[n] and forward < min(0.0, cmd[i]) - plan.switch_threshold[n]:
                hit = True
            out[k, m] = 1.0 if hit else 0.0
        for k in plan.motion_rows.tolist():
            out[k, m] = forward
