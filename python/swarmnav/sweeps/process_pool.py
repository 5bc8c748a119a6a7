"""The local executor: a pool of worker processes, one engine thread each; a run that kills
its worker (a crash or an abort in the engine) is found by rerunning the runs in flight one
by one, and recorded as an error."""
from __future__ import annotations

import collections
import concurrent.futures as cf
import contextlib
import dataclasses
import multiprocessing
import os
import sys
import threading
from typing import Callable, Optional, Sequence

from .errors import SweepAborted
from .executors import Emit, Stop
from .task import crashed, run_batch, run_task, worker_init


def _ping() -> int:
    return os.getpid()


def _pool_context():
    """'fork' on Linux while this process runs no thread but its main one: the workers start as
    copies of the sweep's process, everything imported (tens of milliseconds, where a fresh
    interpreter importing swarmnav takes half a second: 5-10 % of a sweep of short runs). A fork
    beside other threads (tqdm's, Dask's, the caller's) could copy a lock one of them holds, so
    then 'forkserver': a clean single-threaded server that has imported swarmnav once forks the
    workers; where neither exists, 'spawn' (fresh interpreters). (numpy's BLAS threads stop
    themselves across a fork.)"""
    methods = multiprocessing.get_all_start_methods()
    if sys.platform.startswith("linux") and "fork" in methods and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload([__name__])
        return ctx
    return multiprocessing.get_context("spawn")


def _new_pool(workers: int) -> tuple:
    """A started pool and the event that tells its workers to start no further run of their batch;
    SweepAborted when worker processes cannot start at all (then no run is to blame)."""
    ctx = _pool_context()
    halt = ctx.Event()
    pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=worker_init,
                                  initargs=(os.getpid(), halt))  # workers end when this process does
    try:
        pool.submit(_ping).result(timeout=300)
    except (cf.process.BrokenProcessPool, cf.TimeoutError) as exc:
        pool.shutdown(wait=False, cancel_futures=True)
        main = getattr(sys.modules.get("__main__"), "__file__", None)
        hint = (f"; the main script {main!r} is not a file the workers can import (a script read from "
                "standard input?): run it from a file, or use workers=0" if main and not os.path.isfile(main) else "")
        raise SweepAborted(f"cannot start worker processes ({type(exc).__name__}){hint}") from None
    return pool, halt


def _terminate(pool: cf.ProcessPoolExecutor) -> None:
    kill = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if kill is not None:
        kill()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            proc.terminate()


@dataclasses.dataclass
class ProcessPoolExecutor:
    """``workers`` local processes (forked from this one while it has no other thread, else
    from a forkserver where there is one, else spawned)."""

    workers: int
    fn: Callable[[dict], dict] = run_task
    _started: Optional[list] = dataclasses.field(default=None, init=False, repr=False)  # [pool, halt]

    def start(self) -> None:
        """Starts the workers now (the sweep calls it before it starts threads of its own, so
        that they can be forked); ``run`` uses them, or starts its own."""
        if self._started is None:
            self._started = list(_new_pool(self.workers))

    def run(self, tasks: Sequence[dict], emit: Emit, stop: Stop) -> None:
        queue = collections.deque(tasks)
        isolate: collections.deque = collections.deque()  # in flight when a worker died: rerun alone
        sizes = BatchSizes(self.workers)
        started, self._started = self._started, None
        try:
            self._run(queue, isolate, sizes, started, emit, stop)
        finally:
            if started is not None and started[0] is not None:  # never used (nothing to run, or a stop)
                started[0].shutdown(wait=True, cancel_futures=True)

    def _run(self, queue, isolate, sizes, started, emit: Emit, stop: Stop) -> None:
        while (queue or isolate) and not stop.requested:
            if isolate:
                self._run_alone(isolate.popleft(), emit, stop)
                continue
            if started is not None and started[0] is not None:
                pool, halt = started
                started[:] = [None, None]
            else:
                pool, halt = _new_pool(self.workers)
            inflight: dict = {}
            clean = False
            try:
                while queue or inflight:
                    # Enough submitted that the pool's own thread refills its workers without waiting
                    # for this thread (which journals each row); those not started are cancelled on Ctrl-C.
                    refused = False
                    while queue and len(inflight) < 2 * self.workers and not stop.requested:
                        batch = [queue.popleft() for _ in range(min(sizes.next(len(queue)), len(queue)))]
                        try:
                            inflight[pool.submit(run_batch, self.fn, batch)] = batch
                        except cf.process.BrokenProcessPool:  # it broke since the last wait: the futures
                            queue.extendleft(reversed(batch))  # in flight say which runs were in it
                            refused = True
                            break
                    if refused and not inflight:  # broke with no run in flight: a fresh pool for the rest
                        break
                    if stop.requested:
                        halt.set()  # the batches in flight end after their current run
                        for future in [f for f in inflight if f.cancel()]:
                            inflight.pop(future)
                        if not inflight:
                            break
                    done, _ = cf.wait(inflight, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                    broken = False
                    for future in done:
                        batch = inflight.pop(future)
                        if future.cancelled():
                            continue
                        exc = future.exception()
                        if isinstance(exc, cf.process.BrokenProcessPool):
                            isolate.extend(batch)
                            broken = True
                        elif exc is not None:
                            raise SweepAborted(f"the process pool failed: {type(exc).__name__}: {exc}") from exc
                        else:
                            results = future.result()
                            for task, result in zip(batch, results):
                                sizes.record(result.get("task_time"))
                                emit(task, result)
                            # Not started (the sweep is stopping, or a run raised): back to the front.
                            queue.extendleft(reversed(batch[len(results):]))
                    if broken:  # every other run in flight failed with it: find the culprit one by one
                        for batch in inflight.values():
                            isolate.extend(batch)
                        inflight.clear()
                        break
                clean = True
            finally:
                if not clean:
                    _terminate(pool)
                pool.shutdown(wait=clean, cancel_futures=True)

    def _run_alone(self, task: dict, emit: Emit, stop: Stop) -> None:
        """One run in a pool of its own: a run that kills its worker is recorded as an error."""
        pool, _ = _new_pool(1)
        try:
            future = pool.submit(self.fn, task)
            while not (stop.requested and future.cancel()):
                try:
                    result = future.result(timeout=0.2)
                except cf.TimeoutError:
                    continue
                except cf.process.BrokenProcessPool:
                    result = crashed(task, "the run killed its worker process (a crash or an abort in the engine)")
                emit(task, result)
                break
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


class BatchSizes:
    """How many runs go to a worker in one task: short runs travel together, so a batch costs one
    round trip through the pool's queues instead of one per run. A batch lasts about
    ``BATCH_SECONDS`` by the runs finished so far (one run a batch until one has finished), and
    never more than a share of what is left, so that the workers finish together. The rows and
    the journal stay one per run; a batch is only how the runs travel."""

    BATCH_SECONDS = 0.5
    MOST = 32

    def __init__(self, workers: int):
        self.workers = workers
        self.seconds = 0.0
        self.runs = 0

    def record(self, task_time) -> None:
        if isinstance(task_time, (int, float)) and task_time >= 0:
            self.seconds += task_time
            self.runs += 1

    def next(self, left: int) -> int:
        if not self.runs:
            return 1
        per_run = max(self.seconds / self.runs, 1e-6)
        size = min(self.MOST, int(self.BATCH_SECONDS / per_run), left // (4 * self.workers))
        return max(1, size)
