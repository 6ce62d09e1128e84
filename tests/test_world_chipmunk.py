"""logicbots.world.chipmunk: pymunk's per-tick calls without their wrappers give pymunk's bits; contacts of many arenas."""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pb
from hypothesis import given, settings, strategies as st

from logicbots.world.batch import _ranges
from logicbots.world.chipmunk import Channel, step_space
from logicbots.world.contacts import BodyCodes, new_pairs, touching
from logicbots.world.world import _ARB, _STATE, _VEL


def _space(seed: int) -> pymunk.Space:
    """A few circles pushed into each other, so there are arbiters and contacts."""
    rng = np.random.default_rng(seed)
    space = pymunk.Space()
    space.sleep_time_threshold = float("inf")
    for _ in range(8):
        body = pymunk.Body(1.0, 1.0)
        body.position = tuple(rng.uniform(0, 3, 2))
        body.velocity = tuple(rng.uniform(-1, 1, 2))
        space.add(body, pymunk.Circle(body, 0.6))
    return space


def _state(space: pymunk.Space) -> bytes:
    buf = pb.Buffer()
    pb.get_space_bodies(space, _STATE, buf)
    return bytes(buf.float_buf())


def _arbiter_rows(space: pymunk.Space, raw: bytes, normals: np.ndarray) -> list[tuple]:
    """Sorted (body a, body b, contact count, normal) per arbiter, bodies by their place in the space (ids differ)."""
    place = {b.id: k for k, b in enumerate(space.bodies)}
    ints = np.frombuffer(raw, dtype=np.uintp).reshape(-1, 3).tolist()
    return sorted((place[a], place[b], n, x, y) for (a, b, n), (x, y) in zip(ints, normals.reshape(-1, 2).tolist()))


def test_step_space_and_channels_give_pymunks_bits():
    ours, theirs = _space(1), _space(1)
    vel = np.zeros((8, 3))
    ch_vel = Channel(_VEL)
    ch_vel.use_floats(vel)
    buf_vel = pb.Buffer()
    buf_vel.set_float_buf(vel)
    state, arbiters = Channel(_STATE), Channel(_ARB)
    for tick in range(40):
        vel[:] = np.random.default_rng(tick).uniform(-2, 2, (8, 3))
        ch_vel.set_bodies(ours)
        pb.set_space_bodies(theirs, _VEL, buf_vel)
        step_space(ours, 0.05)
        theirs.step(0.05)
        state.clear()
        state.get_bodies(ours)
        assert bytes(state.float_bytes()) == _state(theirs), tick
        arbiters.clear()
        arbiters.get_arbiters(ours)
        buf = pb.Buffer()
        pb.get_space_arbiters(theirs, _ARB, buf)
        # The cached-arbiter walk follows a hash of shape addresses, so two spaces list theirs in other orders.
        ours_rows = _arbiter_rows(ours, arbiters.int_bytes(), arbiters.float_array())
        assert ours_rows == _arbiter_rows(theirs, buf.int_buf(), np.frombuffer(buf.float_buf())), tick
    assert len(arbiters.int_bytes()) > 0  # the circles did touch


def test_channel_reads_append_so_spaces_share_one_buffer():
    a, b = _space(2), _space(3)
    ch = Channel(_STATE)
    ch.get_bodies(a)
    ch.get_bodies(b)
    assert bytes(ch.float_bytes()) == _state(a) + _state(b)
    ch.clear()
    assert len(ch.float_array()) == 0


def test_step_space_falls_back_to_space_step_when_the_wrapper_has_work():
    space = _space(4)
    called = []
    space.add_post_step_callback(lambda s, key: called.append(s), "key")
    step_space(space, 0.05)  # a queued post-step callback: Space.step runs it
    assert called == [space]
    body = pymunk.Body(1.0, 1.0)
    space.add(body, pymunk.Circle(body, 0.5))  # a new body awaits the mass check
    assert space._bodies_to_check
    step_space(space, 0.05)
    assert not space._bodies_to_check


def test_contacts_of_many_arenas_equal_each_alone():
    # Two arenas' arbiter rows in one buffer give each arena's rows and pair keys as read alone.
    spaces = [_space(5), _space(6)]
    ids = []
    for s in spaces:
        bodies = list(s.bodies)
        ids.append((np.array([b.id for b in bodies], dtype=np.uint64), len(bodies) - 1))  # body 0 plays the box
    many = Channel(_ARB)
    ends = []
    alone = []
    for k, s in enumerate(spaces):
        s.step(0.05)
        many.get_arbiters(s)
        ends.append(many.ints.num // 3)
        ch = Channel(_ARB)
        ch.get_arbiters(s)
        ints = np.frombuffer(ch.int_bytes(), dtype=np.uintp).reshape(-1, 3)
        alone.append(touching(BodyCodes([ids[k]]), ints, ch.float_array().reshape(-1, 2), np.zeros(len(ints), np.int64)))
    ints = np.frombuffer(many.int_bytes(), dtype=np.uintp).reshape(-1, 3)
    arena = np.repeat([0, 1], np.diff([0] + ends))
    codes = BodyCodes(ids)
    robot, nx, ny, row_arena, keys = touching(codes, ints, many.float_array().reshape(-1, 2), arena)
    for k, (r, x, y, _, kk) in enumerate(alone):
        mine = row_arena == k
        assert np.array_equal(robot[mine], r) and np.array_equal(nx[mine], x) and np.array_equal(ny[mine], y)
        own = keys[(keys >= k * codes.span) & (keys < (k + 1) * codes.span)] - k * codes.span
        assert np.array_equal(own, kk)
    assert len(robot) > 0
    assert np.array_equal(new_pairs(keys, keys[:1]), keys[1:])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 1000), st.integers(0, 6)), max_size=8))
def test_ranges_is_concatenated_aranges(spans):
    starts = np.array([s for s, _ in spans], dtype=np.int64)
    lengths = np.array([n for _, n in spans], dtype=np.int64)
    want = np.concatenate([np.arange(s, s + n) for s, n in spans] + [np.zeros(0, np.int64)])
    got = _ranges(starts, lengths)
    assert got.dtype == np.int64 and np.array_equal(got, want)
