"""``logicbots bench``: measure this machine, section by section.

Why: whether a 10,000-robot sweep takes minutes or hours depends on the
machine; users run this to find out, and the numbers in the README come from
it.  Timing uses :data:`clock`, this process's CPU time: the machine is
often shared (two cores here), and CPU seconds leave out the time other jobs
hold the processor, so the figures move far less with the load.  Everything
measured is single-threaded, so on a quiet machine CPU and wall time agree.
The clock never influences a result.

Structure: a *section* is a function ``(quick: bool) -> dict`` registered in
:data:`SECTIONS`.  Its dict has

* ``"title"``: a heading;
* ``"rows"``: a list of flat dicts (same keys in each) printed as a table;
* ``"notes"``: a list of lines printed under the table;
* anything else: machine-readable extras, kept in ``--json`` output.

``quick=True`` must keep the section to a few seconds (the whole quick run
stays under a minute).  Sections report progress with :func:`progress`
(stderr), so ``--json`` output on stdout stays one clean object.
"""

from __future__ import annotations

import importlib
import itertools
import platform
import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np

from .ir import Netlist, NetlistBuilder, Op, OutputSpec
from .sim.compiled import WORD, Evaluator, n_words, pack
from .sim.interpreter import Interpreter

Section = Callable[[bool], dict]

#: The benchmark clock: CPU seconds of this process (see the module docstring).
clock = time.process_time

#: The netlist the evaluator section measures first (when the file exists).
REFERENCE_NETLIST = Path(__file__).resolve().parent.parent / "netlists" / "avoid_goal_find.net"
LANES = (1, 100, 10_000, 1_000_000)
#: Shortest timed batch, seconds, for --quick and for a full run.
QUICK_MIN_TIME = 0.05
FULL_MIN_TIME = 0.4


def progress(message: str) -> None:
    """One line of progress on stderr."""
    print(f"bench: {message}", file=sys.stderr, flush=True)


def rate(fn: Callable[[], object], work: float, min_time: float, repeats: int = 3) -> float:
    """``work`` units per call of ``fn``; best of ``repeats`` batches of >= ``min_time`` s."""
    calls = 1
    while True:  # grow the batch until it takes min_time
        t0 = clock()
        for _ in range(calls):
            fn()
        dt = clock() - t0
        if dt >= min_time:
            break
        calls = max(calls * 2, int(calls * min_time / max(dt, 1e-9) * 1.2))
    best = work * calls / dt
    for _ in range(repeats - 1):
        t0 = clock()
        for _ in range(calls):
            fn()
        best = max(best, work * calls / (clock() - t0))
    return best


def ticks_per_second(tick: Callable[[], object], min_time: float, max_ticks: int, batches: int = 5) -> float:
    """Calls of ``tick`` per second: the best of consecutive batches of one run.

    The run lasts ``min_time`` s or ``max_ticks`` calls, cut into ``batches``
    batches of about equal time; the fastest batch is the figure, because
    other load on the machine (here, a shared VM: it shows even in CPU time)
    only ever adds time — ``timeit``'s reasoning.  A batch cut short by
    ``max_ticks`` counts only if no full batch ran.  One untimed call first:
    the first tick digests sensor plans and allocates.
    """
    tick()
    batch_time = min_time / batches
    best = short = 0.0
    done, start = 0, clock()
    while done < max_ticks and clock() - start < min_time:
        ticks, t0 = 0, clock()
        while done + ticks < max_ticks:
            tick()
            ticks += 1
            if clock() - t0 >= batch_time:
                break
        elapsed = max(clock() - t0, 1e-9)
        if elapsed >= batch_time:
            best = max(best, ticks / elapsed)
        else:
            short = max(short, ticks / elapsed)
        done += ticks
    return best or short


def random_netlist(
    rng: np.random.Generator,
    n_inputs: int = 12,
    n_gates: int = 200,
    n_registers: int = 8,
    n_rand: int = 2,
    n_outputs: int = 8,
) -> Netlist:
    """A seeded random netlist shaped like robot logic: every op, depth, feedback.

    Gates read mostly from the 24 most recent nets (so the logic is deep, not
    a flat layer), registers feed back through the logic, outputs are the
    last gates.
    """
    b = NetlistBuilder(f"random{n_gates}", source="<bench>")
    for i in range(n_inputs):
        b.add_input(f"in{i}", f"s{i}", ">", 0.5)
    for i in range(n_rand):
        b.add(Op.RAND, (), 0.5, name=f"rnd{i}")
    regs = [b.add(Op.DFF, (0,), int(rng.integers(2)), name=f"reg{i}") for i in range(n_registers)]
    ops = (Op.AND, Op.OR, Op.XOR, Op.NAND, Op.NOR, Op.XNOR, Op.NOT, Op.BUF, Op.MUX)
    for _ in range(n_gates):
        n = len(b.cells)
        op = ops[int(rng.integers(len(ops)))]
        arity = 1 if op in (Op.NOT, Op.BUF) else 3 if op is Op.MUX else int(rng.integers(2, 5))
        args = [int(rng.integers(max(0, n - 24), n)) if rng.random() < 0.8 else int(rng.integers(n))
                for _ in range(arity)]
        b.add(op, args)
    total = len(b.cells)
    for reg in regs:
        b.set_arg(reg, 0, int(rng.integers(total - n_gates, total)))
    for k in range(n_outputs):
        b.outputs.append(OutputSpec(f"out{k}", total - 1 - k))
    return b.build()


def speedup_row(robots: int, fast: float, naive: float) -> dict:
    """One row of a fast-vs-naive whole-tick table (``fast``, ``naive``: ticks/s)."""
    return {
        "robots": robots,
        "ticks_per_s": round(fast, 1),
        "robot_ticks_per_s": round(fast * robots),
        "naive_robot_ticks_per_s": round(naive * robots),
        "speedup_vs_naive": round(fast / naive, 1),
    }


def _logics() -> list[tuple[str, Netlist]]:
    logics = []
    if REFERENCE_NETLIST.exists():
        from .lang import load_netlist

        logics.append((f"netlists/{REFERENCE_NETLIST.name}", load_netlist(str(REFERENCE_NETLIST))))
    logics.append(("random netlist, seed 0 (logicbots.bench.random_netlist)", random_netlist(np.random.default_rng(0))))
    return logics


def _pyrtl_rate(netlist: Netlist, min_time: float) -> float | None:
    """Gate evaluations/s of PyRTL's FastSimulation on our BLIF (None: not installed)."""
    try:
        import pyrtl
    except ImportError:
        return None
    from .export.blif import blif_names, write_blif

    pyrtl.reset_working_block()
    pyrtl.input_from_blif(write_blif(netlist))
    sim = pyrtl.FastSimulation()
    names = blif_names(netlist)
    n_pi = len(netlist.inputs) + len(netlist.rand_nets)
    rng = np.random.default_rng(1)
    vectors = itertools.cycle(
        [dict(zip(names.inputs[:n_pi], map(int, row))) for row in rng.integers(0, 2, (64, n_pi))])
    result = rate(lambda: sim.step(next(vectors)), len(netlist.order), min_time)
    pyrtl.reset_working_block()
    return result


def _interpreter_rate(netlist: Netlist, min_time: float) -> float:
    """Gate evaluations/s of the reference interpreter, cycling 64 seeded input vectors."""
    it = Interpreter(netlist)
    rng = np.random.default_rng(2)
    vectors = itertools.cycle([
        (rng.integers(0, 2, len(netlist.inputs)).tolist(), rng.integers(0, 2, len(netlist.rand_nets)).tolist())
        for _ in range(64)
    ])
    return rate(lambda: it.step(*next(vectors)), len(netlist.order), min_time)


def _compiled_rates(netlist: Netlist, lanes: int, min_time: float) -> tuple[float, float]:
    """(packed-word step, bool-array step incl. packing) gate evaluations/s."""
    ev = Evaluator(netlist, lanes)
    rng = np.random.default_rng(3)
    inputs = rng.random((len(netlist.inputs), lanes)) < 0.5
    rand = rng.random((len(netlist.rand_nets), lanes)) < 0.5
    in_w, rand_w = pack(inputs), pack(rand)
    work = len(netlist.order) * lanes
    packed = rate(lambda: ev.step_packed(in_w, rand_w), work, min_time)
    unpacked = rate(lambda: ev.step(inputs, rand), work, min_time)
    return packed, unpacked


def _numpy_rate(lanes: int, min_time: float) -> float:
    """Raw ``np.bitwise_and(a, b, out=c)`` lane-operations/s on ``lanes`` bits."""
    w = n_words(lanes)
    a = np.full(w, 0x5555_5555_5555_5555, dtype=WORD)
    b = np.full(w, 0x3333_3333_3333_3333, dtype=WORD)
    c = np.empty(w, dtype=WORD)
    return rate(lambda: np.bitwise_and(a, b, out=c), lanes, min_time)


def evaluator_section(quick: bool) -> dict:
    """Gate evaluations/s: compiled evaluator vs interpreter vs PyRTL vs raw numpy."""
    min_time = QUICK_MIN_TIME if quick else FULL_MIN_TIME
    rows, logic_info, notes = [], [], []
    targets: dict[str, dict] = {}
    for name, nl in _logics():
        gates = len(nl.order)
        progress(f"evaluator: {name} ({gates} gates): interpreter")
        interp = _interpreter_rate(nl, min_time)
        progress(f"evaluator: {name}: PyRTL FastSimulation")
        pyrtl_rate = _pyrtl_rate(nl, min_time)
        info = {
            "logic": name,
            "gates": gates,
            "registers": len(nl.dff_nets),
            "inputs": len(nl.inputs) + len(nl.rand_nets),
            "interpreter_gate_evals_per_s": interp,
            "pyrtl_gate_evals_per_s": pyrtl_rate if pyrtl_rate is not None else "not installed",
        }
        for lanes in LANES:
            progress(f"evaluator: {name}: compiled, {lanes:,} lanes")
            packed, unpacked = _compiled_rates(nl, lanes, min_time)
            rows.append({
                "logic": name.split(" (")[0],
                "gates": gates,
                "lanes": lanes,
                "compiled gate-evals/s": packed,
                "with bool I/O": unpacked,
                "x interpreter": packed / interp,
                "x PyRTL": packed / pyrtl_rate if pyrtl_rate else "not installed",
            })
        logic_info.append(info)
        notes.append(
            f"{name}: {gates} gates; interpreter {_fmt(interp)} gate-evals/s; PyRTL FastSimulation "
            + (f"{_fmt(pyrtl_rate)} gate-evals/s (one lane per step)" if pyrtl_rate else "not installed (pip install .[bench])")
        )
    progress("evaluator: numpy raw bitwise_and, 1,000,000 lanes")
    raw = _numpy_rate(1_000_000, min_time)
    big = rows[-1]  # the last logic (the larger random netlist) at 1,000,000 lanes
    at_10k = next(r for r in reversed(rows) if r["lanes"] == 10_000)
    slowdown = raw / big["compiled gate-evals/s"]
    targets["x interpreter at 10,000 lanes >= 100"] = _target(at_10k["x interpreter"], 100, ">=")
    if isinstance(at_10k["x PyRTL"], float):
        targets["x PyRTL at 10,000 lanes >= 20"] = _target(at_10k["x PyRTL"], 20, ">=")
    targets["numpy raw / compiled at 1,000,000 lanes <= 10"] = _target(slowdown, 10, "<=")
    notes.append(
        f"numpy bitwise_and(a, b, out=c) on 1,000,000 lanes (15,625 words): {_fmt(raw)} lane-ops/s; "
        f"compiled evaluator on '{big['logic']}' is {slowdown:.2f}x slower than that"
    )
    notes += [f"target {k}: {_fmt(v['value'])} -> {'met' if v['met'] else 'MISSED'}" for k, v in targets.items()]
    notes.append("gate-evals = gate cells x lanes per step; 'with bool I/O' includes packing inputs and unpacking outputs")
    return {
        "title": "Netlist evaluation (gate evaluations per second)",
        "rows": rows,
        "notes": notes,
        "logics": logic_info,
        "numpy_bitwise_and_lane_ops_per_s_1M": raw,
        "targets": targets,
    }


def _target(value: float, bound: float, sense: str) -> dict:
    """A README target as data: the measured value, its bound and whether it was met."""
    return {"value": value, "bound": bound, "met": value >= bound if sense == ">=" else value <= bound}


def _later(module: str, function: str) -> Section:
    """A section defined in a module that itself imports this one (no import cycle)."""

    def section(quick: bool) -> dict:
        return getattr(importlib.import_module(module), function)(quick)

    return section


#: Every section, in report order.  Other engineers append their sections here.
SECTIONS: list[tuple[str, Section]] = [
    ("evaluator", evaluator_section),
    ("world", _later("logicbots.world.bench", "world_bench")),
    ("simulation", _later("logicbots.simbench", "simulation_bench")),
    ("pal", _later("logicbots.pal.bench", "pal_bench")),
]


def run(quick: bool = False, only: list[str] | None = None) -> dict:
    """Run the sections (all, or those named in ``only``) and collect their dicts."""
    names = [n for n, _ in SECTIONS]
    for n in only or ():
        if n not in names:
            raise ValueError(f"unknown bench section '{n}' (have: {', '.join(names)})")
    result = {
        "quick": quick,
        "machine": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "platform": platform.platform(),
            "processor": platform.machine(),
            "clock": "CPU time of this process (time.process_time)",
        },
        "sections": {},
    }
    for name, section in SECTIONS:
        if only and name not in only:
            continue
        progress(f"section {name}")
        result["sections"][name] = section(quick)
    return result


def _fmt(value: object) -> str:
    """Ints with thousands separators, floats to 3 significant digits (``1.23e9``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
        return str(value)
    if isinstance(value, int):
        return f"{value:,}"
    return f"{float(value):.3g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


def format_report(result: dict) -> str:
    """The human table: machine line, then each section's table and notes."""
    m = result["machine"]
    out = [
        f"logicbots bench{' --quick' if result['quick'] else ''}: Python {m['python']}, "
        f"numpy {m['numpy']}, {m['platform']}",
        f"timed by the {m['clock']}; each figure is the fastest of several batches",
    ]
    for section in result["sections"].values():
        out += ["", section["title"], "=" * len(section["title"])]
        rows = section.get("rows", [])
        if rows:
            cols = list(rows[0])
            cells = [[_fmt(r[c]) for c in cols] for r in rows]
            widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
            out.append("  ".join(c.ljust(w) for c, w in zip(cols, widths)))
            out.append("  ".join("-" * w for w in widths))
            for row in cells:
                out.append("  ".join(v.rjust(w) if i else v.ljust(w) for i, (v, w) in enumerate(zip(row, widths))))
        out += section.get("notes", [])
    return "\n".join(out) + "\n"
