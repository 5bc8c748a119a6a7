"""The Dask executor: the runs go to a Dask distributed cluster (``distributed.Client``)."""
from __future__ import annotations

import collections
import contextlib
import dataclasses
import hashlib
import itertools
import logging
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
        # The scheduler's address while the client still has it: once the client has given up
        # on the scheduler it may no longer say where that was.
        address = getattr(getattr(self.client, "scheduler", None), "address", None)
        nthreads = sum(self.client.nthreads().values()) or 1
        window = max(8, 4 * nthreads)
        inflight: dict = {}
        resubmitted: collections.Counter = collections.Counter()  # by id(task): reruns after a loss
        wake = threading.Event()  # set from the client's thread when any future finishes
        try:
            while queue or inflight:
                while queue and len(inflight) < window and not stop.requested:
                    task = queue.popleft()
                    try:
                        future = self.client.submit(self.fn, task, key=f"swarmnav-run-{tag}-{next(submitted)}",
                                                    pure=False)
                    except Exception:  # the client may give up on its scheduler between two submits
                        _check_connected(self.client, address)
                        raise
                    future.add_done_callback(lambda _: wake.set())
                    inflight[future] = task
                wake.clear()
                done = [f for f in inflight if f.done()]
                if not done:
                    if stop.requested:
                        break
                    _check_connected(self.client, address)
                    wake.wait(0.2)
                    continue
                for future in done:
                    task = inflight.pop(future)
                    if future.status == "finished":
                        try:  # the result is fetched from a worker: the scheduler may be gone by now
                            result = future.result()
                        except Exception:
                            _check_connected(self.client, address)
                            if resubmitted[id(task)] >= 3:
                                raise
                            resubmitted[id(task)] += 1
                            queue.appendleft(task)
                            continue
                        emit(task, result)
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
                        why = f"{type(exc).__name__}: {' '.join(str(exc).split())}" if exc is not None else "no result"
                        raise SweepAborted(f"the Dask cluster failed a run ({future.status}): {why}")
                if stop.requested:  # the finished ones are in; drop the rest
                    break
        finally:
            if inflight and self.client.status == "running":
                with contextlib.suppress(Exception):  # the scheduler may go away meanwhile
                    self.client.cancel(list(inflight))


def _check_connected(client: Any, address: str | None = None) -> None:
    """SweepAborted once the client has given up on its scheduler: its futures would never finish
    (the client tries to reconnect for a few seconds first, status 'connecting'). ``address``: the
    scheduler's, as known before (else the client's, when it still says)."""
    status = getattr(client, "status", "running")
    if status in ("closing", "closed", "failed"):
        address = address or getattr(getattr(client, "scheduler", None), "address", None) or "?"
        raise SweepAborted(f"lost the Dask scheduler at {address} (the client is {status}; is the scheduler still running?)")


@contextlib.contextmanager
def _quiet_dask():
    """Dask's own log lines (tracebacks of a broken connection) while the client closes: the
    sweep has already said in one line what went wrong."""
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        logger.setLevel(level)


class _NoTraceback(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        record.exc_info, record.exc_text, record.stack_info = None, None, None
        return True


def one_line_dask_logs() -> None:
    """Dask's log lines keep their one-line message but lose their tracebacks (for the command
    line: when a connection breaks, the sweep says in one line what happened and what to do)."""
    names = [n for n in logging.root.manager.loggerDict if n == "distributed" or n.startswith("distributed.")]
    for name in names:
        for handler in getattr(logging.getLogger(name), "handlers", []):
            if not any(isinstance(f, _NoTraceback) for f in handler.filters):
                handler.addFilter(_NoTraceback())


def close_client(client: Any, timeout: float = 5.0) -> None:
    """Closes a ``distributed.Client`` whatever state its scheduler is in, without tracebacks."""
    with _quiet_dask(), contextlib.suppress(Exception):
        client.close(timeout=timeout)