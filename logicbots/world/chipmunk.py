"""pymunk's per-tick calls (``Space.step``, ``pymunk.batch``) without their per-call Python work.

Why: a small arena's tick is mostly call overhead, and a batch of arenas
(:mod:`.batch`) pays it once per arena per tick.  pymunk 7.4.0's
``batch.get_space_bodies`` / ``set_space_bodies`` / ``get_space_arbiters``
each build a ``pmBatchedData`` struct and look the iterator up before the
one C call that does the work; ``Space.step`` checks new bodies' masses,
locks the space and runs queued additions, removals and post-step callbacks
around ``cpSpaceStep``.  Measured for a 10-body space: a state read
5.3 us through the wrapper, 2.8 us here; a step 2.1 us, 1.0 us here.

Exactly the same C calls with the same arguments, so the same bits:

* :class:`Channel` makes the struct once and calls the same iterator
  (``pmSpaceBody{Get,Set}IteratorFuncBatched``, ``pmSpaceArbiterIteratorFuncBatched``)
  with the same array bookkeeping as pymunk's wrappers (a set starts reading at
  ``num`` and puts ``num`` back; a get appends).  It reads pymunk's private
  ``Buffer._float_arr`` / ``_int_arr``, which is why the package pins one pymunk.
* :func:`step_space` calls ``cpSpaceStep`` directly only when the wrapper
  would do nothing else: no collision handlers (so no Python runs inside the
  step, and nobody can see the lock), no bodies awaiting the mass check, no
  queued additions, removals, removed shapes or post-step callbacks, not a
  threaded space.  Otherwise it calls ``Space.step``.
"""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pb
from pymunk._chipmunk_cffi import ffi, lib

_GET_BODIES = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
_SET_BODIES = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
_GET_ARBITERS = ffi.addressof(lib, "pmSpaceArbiterIteratorFuncBatched")
_FLOAT = ffi.sizeof("cpFloat")
_INT = ffi.sizeof("uintptr_t")


class Channel:
    """A ``pymunk.batch.Buffer`` with its ``pmBatchedData`` made once, for one set of fields.

    Reads append (call :meth:`clear` first to start over), so several spaces
    can be read into one channel one after another, rows in call order.
    """

    def __init__(self, fields: "pb.BodyFields | pb.ArbiterFields") -> None:
        self.buffer = pb.Buffer()  # owns the C arrays
        self.floats = self.buffer._float_arr
        self.ints = self.buffer._int_arr
        self.data = ffi.new("pmBatchedData *")
        self.data.fields = fields.value
        self.data.floatArray = self.floats
        self.data.intArray = self.ints

    def clear(self) -> None:
        """Empty both arrays (``Buffer.clear``)."""
        self.floats.num = 0
        self.ints.num = 0

    def use_floats(self, array: np.ndarray) -> None:
        """Make ``array`` (C-contiguous float64, never resized) the float storage: for :meth:`set_bodies` only."""
        self.buffer.set_float_buf(array)

    def get_bodies(self, space: pymunk.Space) -> None:
        """``pb.get_space_bodies(space, fields, buffer)``: append every body's fields."""
        lib.cpSpaceEachBody(space._space, _GET_BODIES, self.data)

    def set_bodies(self, space: pymunk.Space, start: int = 0) -> None:
        """``pb.set_space_bodies``, reading from float ``start`` (0: the whole buffer is this space's)."""
        floats = self.floats
        num = floats.num
        floats.num = start
        lib.cpSpaceEachBody(space._space, _SET_BODIES, self.data)
        floats.num = num

    def get_arbiters(self, space: pymunk.Space) -> None:
        """``pb.get_space_arbiters(space, fields, buffer)``: append every cached arbiter's fields."""
        lib.cpSpaceEachCachedArbiter(space._space, _GET_ARBITERS, self.data)

    def float_array(self) -> np.ndarray:
        """The floats read so far, a float64 view valid until the next read (copy to keep)."""
        return np.frombuffer(ffi.buffer(self.floats.arr, _FLOAT * self.floats.num), dtype=np.float64)

    def int_bytes(self) -> "ffi.buffer":
        """The integers read so far, as raw bytes (``Buffer.int_buf``)."""
        return ffi.buffer(self.ints.arr, _INT * self.ints.num)

    def float_bytes(self) -> "ffi.buffer":
        """The floats read so far, as raw bytes (``Buffer.float_buf``)."""
        return ffi.buffer(self.floats.arr, _FLOAT * self.floats.num)


def step_space(space: pymunk.Space, dt: float) -> None:
    """``space.step(dt)``, calling Chipmunk directly when pymunk's wrapper would do nothing around it."""
    if (
        space._handlers
        or space._bodies_to_check
        or space._post_step_callbacks
        or space._add_later
        or space._remove_later
        or space._removed_shapes
        or space.threaded
    ):
        space.step(dt)
    else:
        lib.cpSpaceStep(space._space, dt)


__all__ = ["Channel", "step_space"]
