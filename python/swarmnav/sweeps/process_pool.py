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
from typing import Callable, Sequence

from .errors import SweepAborted
from .executors import Emit, Stop
from .task import crashed, run_task, worker_init


def _ping() -> int:
    return os.getpid()


def _pool_context():
    """'forkserver' where there is one: a clean single-threaded server that has imported swarmnav
    once forks the workers (fast, and safe whatever threads this process runs: tqdm's, Dask's,
    the caller's); elsewhere 'spawn' (fresh interpreters). Never plain 'fork' from here."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload([__name__])
        return ctx
    return multiprocessing.get_context("spawn")


def _new_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A started pool; SweepAborted when worker processes cannot start at all (then no run is to blame)."""
    pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context(), initializer=worker_init,
                                  initargs=(os.getpid(),))  # workers end when this process does
    try:
        pool.submit(_ping).result(timeout=300)
    except (cf.process.BrokenProcessPool, cf.TimeoutError) as exc:
        pool.shutdown(wait=False, cancel_futures=True)
        main = getattr(sys.modules.get("__main__"), "__file__", None)
        hint = (f"; the main script {main!r} is not a file the workers can import (a script read from "
                "standard input?): run it from a file, or use workers=0" if main and not os.path.isfile(main) else "")
        raise SweepAborted(f"cannot start worker processes ({type(exc).__name__}){hint}") from None
    return pool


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
    """``workers`` local processes (forkserver where there is one, else spawn)."""

    workers: int
    fn: Callable[[dict], dict] = run_task

    def run(self, tasks: Sequence[dict], emit: Emit, stop: Stop) -> None:
        queue = collections.deque(tasks)
        isolate: collections.deque = collections.deque()  # in flight when a worker died: rerun alone
        # Enough submitted that the pool's own thread refills its workers without waiting for this
        # thread (which journals each row); the ones not yet started are cancelled on Ctrl-C.
        window = 8 * self.workers
        while (queue or isolate) and not stop.requested:
            if isolate:
                task = isolate.popleft()
                pool = _new_pool(1)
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
                continue
            pool = _new_pool(self.workers)
            inflight: dict = {}
            clean = False
            try:
                while queue or inflight:
                    while queue and len(inflight) < window and not stop.requested:
                        task = queue.popleft()
                        inflight[pool.submit(self.fn, task)] = task
                    if stop.requested:
                        for future in [f for f in inflight if f.cancel()]:
                            inflight.pop(future)
                        if not inflight:
                            break
                    done, _ = cf.wait(inflight, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                    broken = False
                    for future in done:
                        task = inflight.pop(future)
                        if future.cancelled():
                            continue
                        exc = future.exception()
                        if isinstance(exc, cf.process.BrokenProcessPool):
                            isolate.append(task)
                            broken = True
                        elif exc is not None:
                            raise SweepAborted(f"the process pool failed: {type(exc).__name__}: {exc}") from exc
                        else:
                            emit(task, future.result())
                    if broken:  # every other run in flight failed with it: find the culprit one by one
                        isolate.extend(inflight.values())
                        inflight.clear()
                        break
                clean = True
            finally:
                if not clean:
                    _terminate(pool)
                pool.shutdown(wait=clean, cancel_futures=True)