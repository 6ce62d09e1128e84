"""The compiled evaluator: one netlist, N robots (lanes) at once, bit-packed.

Why: the tick loop steps every robot of a swarm (and sweeps step thousands)
through the same netlist each tick.  Packing 64 robots into each ``uint64``
word and issuing one numpy bitwise operation per cell over all words makes a
gate cost the same for 1 robot as for 64, and close to numpy's raw bitwise
throughput for a million.

How: :func:`compile_netlist` generates Python source — one numpy call per
cell, in the netlist's levelised order, each writing into a preallocated row
(``out=``), n-ary gates as a chain of in-place calls, in functions of at
most :data:`CELLS_PER_PART` cells — and compiles it once, when first bound
to more than 64 lanes (the approach of PyRTL's FastSimulation).  :class:`Evaluator` binds that code
to a buffer for a given number of lanes and keeps the register state.  Up to
64 lanes (one word) a second generated function runs the same logic on Python
ints, one operator per cell, because numpy's ~0.5 µs per call would dominate;
``step`` then packs the lanes with one matrix product and keeps the values as
ints until the outputs and probes are unpacked.

Buffer layout: one ``(rows, W)`` array of little-endian uint64, ``W =
ceil(N / 64)``; lane ``j`` is bit ``j % 64`` of word ``j // 64``.  Rows are
ordered inputs (``netlist.inputs`` order), random bits (``netlist.rand_nets``
order), registers (``netlist.dff_nets`` order), constants, then gates, so the
tick's inputs are written with one slice assignment.  Bits of padding lanes
(``N <= j < 64 W``) are unspecified: unpacking drops them.

API (bool arrays are ``(signals, N)``)::

    ev = Evaluator(netlist, lanes=N, probes=(net, ...))
    ev.reset()                              # registers to their init values
    out = ev.step(inputs, rand)             # -> StepResult(outputs, probes)
    ev.state                                # (n_dff, N) present state (settable)
    ev.step_packed(in_words, rand_words)    # same on packed words -> out words
    ev.combinational(in_w, rand_w, state_w, nets)   # no latch: for truth tables

    bits = draw_random_bits(netlist, rng, N)   # the one place RAND bits are drawn
    words = pack(bits); bits = unpack(words, N)

``step`` evaluates the combinational logic from this tick's inputs, random
bits and the present register state, returns the outputs and probes of this
tick, then latches every register at once (a register whose next state is
another register reads that register's *old* value: a shift register shifts).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..ir import Netlist, Op

#: The dtype of packed words: lane j is bit j % 64 of word j // 64.
WORD = np.dtype("<u8")
ALL_ONES = np.uint64(0xFFFF_FFFF_FFFF_FFFF)


def n_words(lanes: int) -> int:
    """Words needed to hold ``lanes`` bits (at least one)."""
    return max(1, -(-lanes // 64))


def pack(bits: np.ndarray, words: int | None = None) -> np.ndarray:
    """Bool ``(k, N)`` → packed ``(k, W)`` uint64, padding lanes zero."""
    bits = np.asarray(bits, dtype=bool)
    k, lanes = bits.shape
    w = n_words(lanes) if words is None else words
    packed = np.packbits(bits, axis=1, bitorder="little")
    if packed.shape[1] == 8 * w:
        return np.ascontiguousarray(packed).view(WORD)
    out = np.zeros((k, 8 * w), dtype=np.uint8)
    out[:, : packed.shape[1]] = packed
    return out.view(WORD)


def unpack(words: np.ndarray, lanes: int) -> np.ndarray:
    """Packed ``(k, W)`` uint64 → bool ``(k, lanes)``."""
    words = np.ascontiguousarray(words, dtype=WORD)
    as_bytes = words.view(np.uint8).reshape(words.shape[0], 8 * words.shape[1])
    return np.unpackbits(as_bytes, axis=1, count=lanes, bitorder="little").view(bool)


def draw_random_bits(netlist: Netlist, rng: np.random.Generator, lanes: int) -> np.ndarray:
    """This tick's RAND bits: bool ``(n_rand, lanes)`` in ``netlist.rand_nets`` order.

    Bit ``(r, j)`` is 1 with the probability of RAND cell ``r``.  The tick
    loop calls this once per tick with the run's one Generator and hands the
    same array to whichever evaluator it uses.
    """
    p = _rand_probabilities(netlist)
    if not len(p):
        return np.zeros((0, lanes), dtype=bool)  # drawing nothing would not move the Generator either
    return rng.random((len(p), lanes)) < p


def draw_random_bits_runs(
    netlist: Netlist, runs: Sequence[tuple[np.random.Generator | None, int]]
) -> np.ndarray:
    """:func:`draw_random_bits` for consecutive runs of lanes, each from its own generator, as one array.

    ``runs``: ``(generator, lanes)`` each; a run whose generator is None is
    idle (its bits are 0 and nothing is drawn).  Each generator fills its
    run's block of one buffer with the same doubles, in the same order, as
    ``rng.random((n_rand, lanes))`` alone would, and one gather and one
    comparison make every run's bits: the same bits as drawing run by run,
    at one numpy call per run instead of four.
    """
    p = _rand_probabilities(netlist)
    counts = tuple(n for _, n in runs)
    if not len(p):
        return np.zeros((0, sum(counts)), dtype=bool)
    flat = np.empty(len(p) * sum(counts))
    at = 0
    for rng, n in runs:
        block = flat[at:at + len(p) * n]
        if rng is None:
            block.fill(1.0)  # never below a probability (<= 1): an idle run's bits are 0
        else:
            rng.random(out=block)
        at += len(p) * n
    return flat[_run_gather(len(p), counts)] < p


_GATHER: dict[tuple[int, tuple[int, ...]], np.ndarray] = {}


def _run_gather(n_rand: int, counts: tuple[int, ...]) -> np.ndarray:
    """Indices ``(n_rand, sum(counts))`` into run-major blocks of C-ordered ``(n_rand, count)`` draws (cached)."""
    key = (n_rand, counts)
    hit = _GATHER.get(key)
    if hit is None:
        if len(_GATHER) >= 64:
            _GATHER.clear()
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)
        lane_run = np.repeat(np.arange(len(counts)), counts)
        within = np.arange(sum(counts)) - starts[lane_run]
        width = np.asarray(counts, dtype=np.intp)[lane_run]
        hit = _GATHER[key] = n_rand * starts[lane_run] + np.arange(n_rand)[:, None] * width + within
    return hit


_RAND_P: dict[int, tuple[Netlist, np.ndarray]] = {}


def _rand_probabilities(netlist: Netlist) -> np.ndarray:
    """``(n_rand, 1)`` probabilities of the RAND cells, cached by identity (``rand_nets`` scans every cell)."""
    hit = _RAND_P.get(id(netlist))
    if hit is None or hit[0] is not netlist:
        if len(_RAND_P) >= 64:
            _RAND_P.clear()
        p = np.array([float(netlist.cells[n].param) for n in netlist.rand_nets], dtype=float).reshape(-1, 1)
        hit = _RAND_P[id(netlist)] = (netlist, p)
    return hit[1]


@dataclass(frozen=True)
class Program:
    """Generated, compiled code for one netlist, bindable to any lane count."""

    netlist: Netlist
    row_of: tuple[int, ...]  # net id -> buffer row
    n_sources: int  # rows 0..n_sources-1: inputs, random bits, registers
    parts: tuple[str, ...]  # the generated numpy code, one source per function (see compile_netlist)
    int_body: str  # ``def kernel(src):`` and the one-word logic on Python ints, up to its return
    _kernels: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def source(self) -> str:
        """The generated numpy code whole (for reading and debugging); the last function is ``bind(rows)``."""
        return "".join(self.parts)

    def bind_code(self) -> tuple:
        """The numpy code compiled, one code object per part; compiled on first use.

        A run of up to 64 robots never needs it (the one-word kernel runs
        instead), so its set-up does not pay for it.
        """
        code = self._kernels.get("bind")
        if code is None:
            name = f"<compiled netlist {self.netlist.name}>"
            code = self._kernels["bind"] = tuple(compile(part, name, "exec") for part in self.parts)
        return code

    def int_kernel(self, rows: Sequence[int]) -> Callable[[list[int]], tuple[int, ...]]:
        """The one-word logic as a function returning just the buffer ``rows`` wanted, in order.

        The buffer-filling ``comb`` wants every row; a tick needs only
        outputs, probes and next states, and returning just those spares
        building and indexing the full list.  Compiled once per row list.
        """
        key = tuple(rows)
        kernel = self._kernels.get(key)
        if kernel is None:
            ret = "".join(f"r{k}, " for k in key)
            namespace = {"M": (1 << 64) - 1}
            source = f"{self.int_body}    return ({ret})\n"
            exec(compile(source, f"<compiled netlist {self.netlist.name}, one word>", "exec"), namespace)
            kernel = self._kernels[key] = namespace["kernel"]
        return kernel

    @property
    def n_rows(self) -> int:
        return len(self.row_of)


# Python's bitwise ufuncs, by the op that chains them.
_CHAIN = {Op.AND: "AND", Op.NAND: "AND", Op.OR: "OR", Op.NOR: "OR", Op.XOR: "XOR", Op.XNOR: "XOR"}
_NEGATED = {Op.NAND, Op.NOR, Op.XNOR}
#: Operands per line of the one-word kernel (see compile_netlist).
INT_CHUNK = 64
#: Cells per generated function of the numpy code (see compile_netlist).
CELLS_PER_PART = 500

_INT_OP = {Op.AND: " & ", Op.NAND: " & ", Op.OR: " | ", Op.NOR: " | ", Op.XOR: " ^ ", Op.XNOR: " ^ "}


def compile_netlist(netlist: Netlist) -> Program:
    """Generate and compile the per-cell numpy code for ``netlist``."""
    first = [*netlist.input_nets, *netlist.rand_nets, *netlist.dff_nets, *netlist.nets_of(Op.CONST)]
    seen = set(first)
    rest = [i for i in range(netlist.n_nets) if i not in seen]
    layout = first + rest
    row_of = [0] * netlist.n_nets
    for row, net in enumerate(layout):
        row_of[net] = row

    def r(net: int) -> str:
        return f"r{row_of[net]}"

    parts: list[tuple[set[int], list[str]]] = []  # (rows used, numpy calls on rows of W words) per part
    ints: list[str] = []  # the same logic on one 64-bit word as a Python int
    for position, net in enumerate(netlist.order):
        if position % CELLS_PER_PART == 0:
            parts.append((set(), []))
        used, body = parts[-1]
        cell = netlist.cells[net]
        used.update(row_of[x] for x in (net, *cell.args))
        o, a = r(net), [r(x) for x in cell.args]
        if cell.op is Op.BUF:
            body.append(f"COPY({o}, {a[0]})")
            ints.append(f"{o} = {a[0]}")
        elif cell.op is Op.NOT:
            body.append(f"INV({a[0]}, out={o})")
            ints.append(f"{o} = {a[0]} ^ M")
        elif cell.op is Op.MUX:  # s ? a : b  ==  b ^ ((a ^ b) & s)
            s, x, y = a
            body += [f"XOR({x}, {y}, out={o})", f"AND({o}, {s}, out={o})", f"XOR({o}, {y}, out={o})"]
            ints.append(f"{o} = {y} ^ (({x} ^ {y}) & {s})")
        else:  # n-ary and/or/xor and their complements (levelise orders gates only)
            fn = _CHAIN[cell.op]
            body.append(f"{fn}({a[0]}, {a[1]}, out={o})")
            body += [f"{fn}({o}, {x}, out={o})" for x in a[2:]]
            # A long operator chain parses into a deeply nested tree that
            # overflows compile(); chunks of INT_CHUNK operands stay shallow.
            op = _INT_OP[cell.op]
            ints.append(f"{o} = {op.join(a[:INT_CHUNK])}")
            ints += [f"{o} = {o}{op}{op.join(a[k:k + INT_CHUNK])}" for k in range(INT_CHUNK, len(a), INT_CHUNK)]
            if cell.op in _NEGATED:
                body.append(f"INV({o}, out={o})")
                ints.append(f"{o} = {o} ^ M")
    if len(parts) <= 1:  # one function, bind itself: the code small netlists always had
        sources = [_numpy_part("bind", *(parts[0] if parts else (set(), [])))]
    else:  # bind calls the parts in order
        sources = [_numpy_part(f"part{k}", used, body) for k, (used, body) in enumerate(parts)]
        calls = ", ".join(f"part{k}(rows)" for k in range(len(parts)))
        sources.append(
            f"def bind(rows):\n    parts = ({calls},)\n"
            "    def comb():\n        for part in parts:\n            part()\n    return comb\n"
        )

    n_sources = len(netlist.input_nets) + len(netlist.rand_nets) + len(netlist.dff_nets)
    k_lines = ["def kernel(src):"]
    if n_sources:
        k_lines.append("    " + ", ".join(f"r{k}" for k in range(n_sources)) + ", = src")
    for net in netlist.nets_of(Op.CONST):
        k_lines.append(f"    {r(net)} = {'M' if netlist.cells[net].param else 0}")
    k_lines += [f"    {line}" for line in ints]
    int_body = "\n".join(k_lines) + "\n"
    return Program(netlist, tuple(row_of), n_sources, tuple(sources), int_body)


def _numpy_part(name: str, used: set[int], body: list[str]) -> str:
    """One function ``name(rows)`` of the numpy code: binds the rows it uses, returns ``comb()`` running ``body``.

    Why parts: Python's compiler slows down with the square of the number of
    free variables one closure reads (a 66,000-gate netlist took minutes as a
    single function); parts of :data:`CELLS_PER_PART` cells keep compiling
    linear in the netlist, and run the same calls in the same order.
    """
    lines = [f"def {name}(rows):"]
    lines += [f"    r{k} = rows[{k}]" for k in sorted(used)]
    lines.append("    def comb():")
    lines += [f"        {line}" for line in body] or ["        pass"]
    lines.append("    return comb")
    return "\n".join(lines) + "\n"


_NAMESPACE = {
    "AND": np.bitwise_and,
    "OR": np.bitwise_or,
    "XOR": np.bitwise_xor,
    "INV": np.invert,
    "COPY": np.copyto,
}


@dataclass(frozen=True)
class StepResult:
    """One tick's outputs (``netlist.outputs`` order) and probes, bool ``(k, N)``."""

    outputs: np.ndarray
    probes: np.ndarray


class Evaluator:
    """A compiled netlist bound to ``lanes`` robots, with their register state."""

    def __init__(
        self,
        netlist: Netlist | Program,
        lanes: int,
        probes: Sequence[int] = (),
    ) -> None:
        self.program = netlist if isinstance(netlist, Program) else compile_netlist(netlist)
        self.netlist = nl = self.program.netlist
        if lanes < 1:
            raise ValueError("lanes must be at least 1")
        self.lanes = lanes
        self.words = n_words(lanes)
        self.buffer = np.zeros((self.program.n_rows, self.words), dtype=WORD)
        self.n_inputs = len(nl.inputs)
        self.n_rand = len(nl.rand_nets)
        self.n_dff = len(nl.dff_nets)
        base = self.n_inputs + self.n_rand
        self._dff_rows = slice(base, base + self.n_dff)
        row = self.program.row_of
        self._next_rows = np.array([row[nl.cells[n].args[0]] for n in nl.dff_nets], dtype=np.intp)
        self._output_rows = np.array([row[n] for n in nl.output_nets], dtype=np.intp)
        self._probe_rows = np.array([row[n] for n in probes], dtype=np.intp)
        # Outputs then probes: one gather and one unpack per tick.
        self._result_rows = np.concatenate([self._output_rows, self._probe_rows])
        # Lane j's weight 2**j: up to 64 lanes, packing is one matrix product.
        self._lane_weights = np.uint64(1) << np.arange(min(lanes, 64), dtype=WORD)
        self._init = np.array(
            [ALL_ONES if nl.cells[n].param else 0 for n in nl.dff_nets], dtype=WORD
        )
        self._comb = self._bind_one_word() if self.words == 1 else self._bind_rows()
        for n in nl.nets_of(Op.CONST):
            self.buffer[row[n]] = ALL_ONES if nl.cells[n].param else 0
        self.reset()

    def _bind_rows(self):
        namespace = dict(_NAMESPACE)
        for code in self.program.bind_code():
            exec(code, namespace)
        return namespace["bind"](list(self.buffer))

    def _bind_one_word(self):
        """Up to 64 lanes: the logic on Python ints, clear of numpy's per-call overhead."""
        self._step_kernel = self.program.int_kernel([*self._result_rows.tolist(), *self._next_rows.tolist()])
        column = self.buffer[:, 0]
        n_sources = self.program.n_sources
        kernel = None  # every row's value: compiled on first use (a tick needs only the step kernel's rows)

        def comb() -> None:
            nonlocal kernel
            if kernel is None:
                kernel = self.program.int_kernel(range(self.program.n_rows))
            column[:] = kernel(column[:n_sources].tolist())

        return comb

    def reset(self) -> None:
        """Put every lane's registers back to their initial values."""
        self.buffer[self._dff_rows] = self._init[:, None]

    @property
    def state(self) -> np.ndarray:
        """Present register state, bool ``(n_dff, lanes)`` in ``dff_nets`` order."""
        return unpack(self.buffer[self._dff_rows], self.lanes)

    @state.setter
    def state(self, bits: np.ndarray) -> None:
        self.buffer[self._dff_rows] = pack(self._shaped(bits, self.n_dff, "state"), self.words)

    def step(self, inputs: np.ndarray, rand: np.ndarray | None = None) -> StepResult:
        """One tick for every lane: bool arrays in, bool arrays out."""
        inputs = self._shaped(inputs, self.n_inputs, "inputs")
        rand = self._shaped(rand, self.n_rand, "rand")
        if self.words == 1:
            return self._step_one_word(inputs, rand)
        buf = self.buffer
        if self.n_inputs:
            buf[: self.n_inputs] = pack(inputs, self.words)
        if self.n_rand:
            buf[self.n_inputs : self.n_inputs + self.n_rand] = pack(rand, self.words)
        self._comb()
        # The gathered rows are a fresh C-contiguous (k, W) array: its bytes are the lanes, little-endian.
        words = buf[self._result_rows]
        bits = np.unpackbits(words.view(np.uint8), axis=1, count=self.lanes, bitorder="little").view(bool)
        n_out = len(self._output_rows)
        result = StepResult(bits[:n_out], bits[n_out:])
        self._latch()
        return result

    def _step_one_word(self, inputs: np.ndarray, rand: np.ndarray) -> StepResult:
        """``step`` for up to 64 lanes, on Python ints from packing to unpacking.

        The step kernel returns only the outputs, probes and next states:
        the outputs and probes become the result arrays and only the
        registers are written to the buffer (so between ticks the buffer holds
        the register state, which is all that ``state``, ``step_packed`` and
        ``combinational`` read of it).
        """
        weights = self._lane_weights
        sources = (inputs @ weights).tolist() if self.n_inputs else []
        if self.n_rand:
            sources += (rand @ weights).tolist()
        if self.n_dff:
            sources += self.buffer[self._dff_rows, 0].tolist()
        values = self._step_kernel(sources)  # result rows, then next states
        n_res = len(self._result_rows)
        words = np.array(values[:n_res], dtype=WORD)
        bits = np.unpackbits(words.view(np.uint8).reshape(-1, 8), axis=1, count=self.lanes, bitorder="little")
        bits = bits.view(bool)
        if self.n_dff:
            self.buffer[self._dff_rows, 0] = values[n_res:]
        n_out = len(self._output_rows)
        return StepResult(bits[:n_out], bits[n_out:])

    def step_packed(self, inputs: np.ndarray, rand: np.ndarray | None = None) -> np.ndarray:
        """One tick on packed words ``(n_inputs, W)``, ``(n_rand, W)``; returns output words."""
        buf = self.buffer
        if self.n_inputs:
            buf[: self.n_inputs] = inputs
        if self.n_rand:
            buf[self.n_inputs : self.n_inputs + self.n_rand] = rand
        self._comb()
        out = buf[self._output_rows]
        self._latch()
        return out

    def combinational(
        self,
        inputs: np.ndarray,
        rand: np.ndarray,
        state: np.ndarray,
        nets: Sequence[int],
    ) -> np.ndarray:
        """Evaluate the logic from packed sources; return packed words of ``nets``.

        Overwrites the register state with ``state`` and does not latch: the
        truth table uses this to see next states as plain values.
        """
        buf = self.buffer
        buf[: self.n_inputs] = inputs
        buf[self.n_inputs : self.n_inputs + self.n_rand] = rand
        buf[self._dff_rows] = state
        self._comb()
        return buf[np.array([self.program.row_of[n] for n in nets], dtype=np.intp)]

    def _latch(self) -> None:
        if self.n_dff:
            # Fancy indexing gathers every next state before any register is written.
            self.buffer[self._dff_rows] = self.buffer[self._next_rows]

    def _shaped(self, bits: np.ndarray | None, rows: int, what: str) -> np.ndarray:
        if bits is None:
            bits = np.zeros((rows, self.lanes), dtype=bool)
        bits = np.asarray(bits, dtype=bool)
        if bits.shape != (rows, self.lanes):
            raise ValueError(f"{what}: expected shape {(rows, self.lanes)}, got {bits.shape}")
        return bits
