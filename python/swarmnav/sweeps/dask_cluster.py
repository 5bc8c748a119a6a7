"""The Dask executor: the runs go to a Dask distributed cluster (``distributed.Client``)."""
from __future__ import annotations

import collections
import dataclasses
import hashlib
import itertools
import os
import threading
import time
from typing import Any, Callable, Sequence

from .errors import SweepAborted
from .executors import Emit, Stop
from .task import crashed, run_task


@dataclasses.dataclass
class DaskExecutor:
    """Sends the runs to a Dask distributed cluster, a window at a time; a killed worker's runs
    are rerun by the scheduler (or resubmitted here when their result was lost with it), and
    each finished future is read exactly once."""

    client: Any
    fn: Callable[[dict], dict] = run_task

    def run(self, tasks: Sequence[dict], emit: Emit, stop: Stop) -> None:
        queue = collections.deque(tasks)
        tag = hashlib.sha1(f"{os.getpid()}-{time.time()}".encode()).hexdigest()[:8]
        submitted = itertools.count()
        nthreads = sum(self.client.nthreads().values()) or 1
        window = max(8, 4 * nthreads)
        inflight: dict = {}
        resubmitted: collections.Counter = collections.Counter()  # by id(task): reruns after a loss
        wake = threading.Event()  # set from the client's thread when any future finishes
        try:
            while queue or inflight:
                while queue and len(inflight) < window and not stop.requested:
                    task = queue.popleft()
                    future = self.client.submit(self.fn, task, key=f"swarmnav-run-{tag}-{next(submitted)}", pure=False)
                    future.add_done_callback(lambda _: wake.set())
                    inflight[future] = task
                wake.clear()
                done = [f for f in inflight if f.done()]
                if not done:
                    if stop.requested:
                        break
                    wake.wait(0.2)
                    continue
                for future in done:
                    task = inflight.pop(future)
                    if future.status == "finished":
                        emit(task, future.result())
                        continue
                    exc = future.exception() if future.status == "error" else None
                    if exc is not None and type(exc).__name__ == "KilledWorker":
                        emit(task, crashed(task, f"the run killed every worker that tried it ({exc})"))
                    elif future.status in ("lost", "cancelled") and resubmitted[id(task)] < 3:
                        # A worker died holding the finished result (or the scheduler dropped the
                        # key): the run is pure in its spec, so run it again under a new key.
                        resubmitted[id(task)] += 1
                        queue.appendleft(task)
                    else:
                        raise SweepAborted(f"the Dask cluster failed a run ({future.status}): {exc!r}")
                if stop.requested:  # the finished ones are in; drop the rest
                    break
        finally:
            if inflight:
                self.client.cancel(list(inflight))