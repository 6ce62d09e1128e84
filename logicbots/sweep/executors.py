"""Where a sweep's trials run: in this process, a local process pool, or a Dask cluster.

Every executor takes :class:`~logicbots.sweep.grid.Job` s and yields
``(job, outcome)`` as each trial finishes (in any order), ``outcome`` being
:func:`run_job`'s dict.  A trial is a pure function of its job, so the rows
are the same whichever executor ran them; only ``wall_time`` differs.

* :class:`Serial` — one trial after another here (``--workers 1``).
* :class:`Pool` — a local process pool (``--workers N``), whose workers end
  with the sweep however it ends (:func:`worker_pool`).
* :class:`Batched` — the trials as arenas of batches (:mod:`logicbots.batched`),
  in this process or a share of them in each of ``workers`` processes, each
  trial sent back as it finishes (the default of ``logicbots sweep``).
* :class:`Dask` — an existing ``dask.distributed`` scheduler (``--cluster
  ADDRESS``), connected before the results file is made.  A trial whose worker dies is rerun on another by the scheduler
  (up to its ``allowed-failures``); a trial that raises is retried
  :data:`RETRIES` times, then its error ends the sweep.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import TYPE_CHECKING, Callable, Iterator, Protocol, Sequence

from ..errors import LogicbotsError
from ..signals import held, release
from .grid import Job
from .trial import run_trial

if TYPE_CHECKING:  # an optional dependency (the dask extra), imported when --cluster is used
    from distributed import Client

#: Reruns Dask gives a trial that raised (a worker's trouble, say) before the error ends the sweep.
RETRIES = 2
#: Seconds to wait for a Dask scheduler to answer before saying it cannot be reached.
CONNECT_TIMEOUT = 10


def run_job(job: Job) -> dict:
    """Run one job's trial; returns its result dict and its wall time in seconds (``wall_time``)."""
    start = time.perf_counter()
    result = run_trial(**job.kwargs)
    return {"index": job.index, "result": result, "wall_time": time.perf_counter() - start}


class Executor(Protocol):
    """Runs jobs, yielding each with its :func:`run_job` outcome as it finishes."""

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, dict]]: ...


class Serial:
    """Every trial in this process, in grid order."""

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, dict]]:
        for job in jobs:
            yield job, run_job(job)


class Pool:
    """A local process pool of ``workers`` processes."""

    def __init__(self, workers: int) -> None:
        self.workers = workers

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, dict]]:
        if not jobs:
            return
        with worker_pool(min(self.workers, len(jobs))) as pool:
            with held():  # submit() forks the workers: a stop signal then would be lost (logicbots.signals)
                futures = {pool.submit(run_job, job): job for job in jobs}
            for fut in as_completed(futures):
                try:
                    outcome = fut.result()
                except BrokenProcessPool:  # killed from outside (the OOM killer, kill -9): not a trial's error
                    raise LogicbotsError("a worker process died (killed from outside, or out of memory) while "
                                         "running a trial; the trials finished so far are kept") from None
                yield futures[fut], outcome


#: Seconds a stopped worker gets to exit after SIGTERM before it is killed.
WORKER_GRACE = 2.0


@contextmanager
def worker_pool(workers: int, results: "multiprocessing.queues.SimpleQueue | None" = None) -> Iterator[ProcessPoolExecutor]:
    """A process pool whose workers end promptly when the sweep does not finish.

    ``ProcessPoolExecutor``'s own exit waits for every queued trial, so an
    interrupted sweep (Ctrl-C, SIGTERM raised by the CLI, a trial's error)
    kept its workers running for minutes.  Here an exception cancels what is
    queued and terminates the workers (killed after :data:`WORKER_GRACE`
    seconds) before it propagates.  Workers ignore SIGINT: Ctrl-C reaches
    the whole process group, and the parent alone decides what stops.  On
    Linux a worker is also sent SIGTERM by the kernel when the parent dies
    however it died (``kill -9`` included), so no worker outlives its sweep.
    ``results``: a queue each worker may send outcomes on as it goes
    (:class:`Batched`), handed to the workers as they start.
    """
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_start, initargs=(os.getpid(), results))
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        ours = [p for p in multiprocessing.active_children() if p not in before]
        for p in ours:
            p.terminate()
        for p in ours:
            p.join(WORKER_GRACE)
            if p.is_alive():
                p.kill()
                p.join()
        raise
    pool.shutdown()


#: In a worker of :func:`worker_pool`: the queue it sends outcomes on as they come (None: it returns them).
_RESULTS = None


def _worker_start(parent: int, results: "multiprocessing.queues.SimpleQueue | None") -> None:
    """In each worker: Ctrl-C is the parent's; SIGTERM ends the worker at once, and comes when the parent dies."""
    global _RESULTS
    _RESULTS = results
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the CLI's handler, inherited by fork
    if sys.platform.startswith("linux"):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL(None).prctl(pr_set_pdeathsig, int(signal.SIGTERM))
        if os.getppid() != parent:  # the parent died before the prctl
            os._exit(1)
    release()  # forked inside signals.held(): SIGTERM was blocked


class Batched:
    """The trials as arenas of batches (:func:`logicbots.batched.run_trials_batched`), ``batch`` at most at a time (default :data:`logicbots.batched.BATCH`).

    With ``workers > 1`` the jobs are dealt out in turn (job ``i`` to share
    ``i % workers``, so every share has the grid's mix of populations and
    qualities, and about its cost) and each worker runs its share in batches
    of equal size, sending each trial back as it finishes, so the store
    commits it at once and a kill loses at most the trials then running.
    A trial's ``wall_time`` is the time from its batch's start to its end.
    Jobs with fuse maps in the loop (``chips``) cannot be batched; they run
    one at a time (:class:`Pool`) after the rest.
    """

    def __init__(self, workers: int, batch: int | None = None) -> None:
        from ..batched import BATCH  # not at import: logicbots.batched imports this package

        self.workers = workers
        self.batch = BATCH if batch is None else batch
        #: Called now and then with the fraction of the batched work done (the batches' ticks over
        #: their step limits, over every share): a progress bar's better guide than trials done,
        #: since batched trials finish in bursts and the slowest last.
        self.on_work: Callable[[float], None] | None = None

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, dict]]:
        lone = [j for j in jobs if j.kwargs.get("chips")]
        together = [j for j in jobs if not j.kwargs.get("chips")]
        by_index = {j.index: j for j in together}
        if self.workers <= 1 or len(together) <= 1:
            for outcome in _batched_outcomes(together, self.batch, _every(WORK_EVERY, self._work)):
                yield by_index[outcome["index"]], outcome
        elif together:
            yield from self._pool(together, by_index)
        if lone:
            yield from (Serial() if self.workers <= 1 else Pool(self.workers)).run(lone)

    def _work(self, fraction: float) -> None:
        if self.on_work:
            self.on_work(fraction)

    def _pool(self, jobs: Sequence[Job], by_index: dict[int, Job]) -> Iterator[tuple[Job, dict]]:
        shares = [list(jobs[k::self.workers]) for k in range(min(self.workers, len(jobs)))]
        work = [0.0] * len(shares)
        results = multiprocessing.get_context().SimpleQueue()
        with worker_pool(len(shares), results) as pool:
            with held():  # submit() forks the workers (see Pool.run)
                futures = [pool.submit(_send_batched, k, share, self.batch) for k, share in enumerate(shares)]
            left = len(jobs)
            while left:
                if not results.empty():
                    message = results.get()
                    if "work" in message:  # a share's progress, weighed by its trials
                        work[message["share"]] = message["work"]
                        self._work(sum(w * len(sh) for w, sh in zip(work, shares)) / len(jobs))
                        continue
                    left -= 1
                    yield by_index[message["index"]], message
                    continue
                for fut in futures:  # a worker that stopped early: its error, or its death
                    if fut.done():
                        try:
                            fut.result()
                        except BrokenProcessPool:
                            raise LogicbotsError("a worker process died (killed from outside, or out of memory) "
                                                 "while running trials; the trials finished so far are kept") from None
                if all(f.done() for f in futures) and results.empty():
                    raise RuntimeError(f"the workers ended with {left} trials unreported")
                time.sleep(POLL)


#: Seconds between looks at the batched workers' queue when it is empty.
POLL = 0.01
#: Seconds between two reports of the batched work done (:attr:`Batched.on_work`).
WORK_EVERY = 0.5


def _every(seconds: float, report: Callable[[float], None]) -> Callable[[float], None]:
    """``report`` called at most once every ``seconds``, and always for the whole (1.0)."""
    last = [float("-inf")]

    def throttled(fraction: float) -> None:
        now = time.monotonic()
        if now - last[0] >= seconds or fraction >= 1.0:
            last[0] = now
            report(fraction)

    return throttled


def _batched_outcomes(jobs: Sequence[Job], batch: int, on_work: Callable[[float], None] | None = None) -> Iterator[dict]:
    """Each job's :func:`run_job`-style outcome as its trial finishes, the jobs in batches of equal size.

    ``on_work(fraction)`` after each tick: the batches done and the ticks of
    the one running over its step limit, as a fraction of all the batches.
    """
    from ..batched import run_trials_batched

    if not jobs:
        return
    batches = -(-len(jobs) // batch)
    size = -(-len(jobs) // batches)
    for b, first in enumerate(range(0, len(jobs), size)):
        chunk = jobs[first:first + size]
        limit = max(max(j.kwargs["steps"] for j in chunk), 1)
        on_tick = (lambda tick, b=b, limit=limit: on_work((b + min(tick / limit, 1.0)) / batches)) if on_work else None
        start = time.perf_counter()
        for position, result in run_trials_batched([j.kwargs for j in chunk], batch=size, on_tick=on_tick):
            yield {"index": chunk[position].index, "result": result, "wall_time": time.perf_counter() - start}


def _send_batched(share: int, jobs: Sequence[Job], batch: int) -> int:
    """In a worker: run share ``share``, sending each outcome, and now and then its work done, on the pool's queue."""
    sent = 0
    progress = _every(WORK_EVERY, lambda fraction: _RESULTS.put({"share": share, "work": fraction}))
    for outcome in _batched_outcomes(jobs, batch, progress):
        _RESULTS.put(outcome)
        sent += 1
    return sent


class Dask:
    """The trials as tasks on a ``dask.distributed`` scheduler (:meth:`connect`; :meth:`close` when done)."""

    def __init__(self, client: Client) -> None:
        self.client = client

    @classmethod
    def connect(cls, address: str) -> "Dask":
        """A client of the scheduler at ``address``, or one clear error (no dask, no answer)."""
        try:
            from distributed import Client
        except ImportError:
            raise LogicbotsError("--cluster needs Dask's distributed scheduler: pip install 'logicbots[dask]'") from None
        try:
            return cls(Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False))
        except (OSError, TimeoutError, ValueError) as err:
            raise LogicbotsError(f"cannot reach the Dask scheduler at {address}: {err}") from None

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, dict]]:
        from distributed import as_completed as completed

        if not jobs:
            return
        futures = self.client.map(run_job, list(jobs), pure=False, retries=RETRIES)
        by_key = {f.key: job for f, job in zip(futures, jobs)}
        try:
            for fut in completed(futures, loop=self.client.loop):
                yield by_key[fut.key], fut.result()
        finally:
            self.client.cancel(futures)  # nothing left running for a sweep that stopped

    def close(self) -> None:
        """Disconnect from the scheduler."""
        self.client.close()


__all__ = ["Batched", "CONNECT_TIMEOUT", "Dask", "Executor", "Pool", "RETRIES", "Serial", "WORKER_GRACE", "run_job", "worker_pool"]
