"""Executors run a sweep's tasks and call ``emit(task, result)`` in the parent as each finishes.

Three implement the ``Executor`` protocol: ``SerialExecutor`` (in this process),
``ProcessPoolExecutor`` (local worker processes, ``process_pool.py``) and ``DaskExecutor``
(a Dask distributed cluster, ``dask_cluster.py``). A new backend is one more class with a
``run(tasks, emit, stop)`` method, chosen in ``executor_for``.
"""
from __future__ import annotations

import dataclasses
import os
import signal
import threading
from typing import Any, Callable, Optional, Protocol, Sequence

from ..interrupts import interrupt_for
from .task import run_task

#: ``emit(task, result)``: hands one finished run to the sweep (journal, bar, counts).
Emit = Callable[[dict, dict], None]


class Stop:
    """SIGINT/SIGTERM set a flag the loops poll; a second one raises KeyboardInterrupt at once
    (Terminated for SIGTERM). ``signum``: the last of them (SIGINT until one came)."""

    def __init__(self, say: Callable[[str], None]):
        self.requested = False
        self.signum = int(signal.SIGINT)
        self._say = say
        self._saved: dict = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._saved[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc):
        for sig, handler in self._saved.items():
            signal.signal(sig, handler)
        return False

    def _handle(self, signum, frame):
        self.signum = int(signum)
        if self.requested:
            raise interrupt_for(signum)
        self.requested = True
        by = "" if signum == signal.SIGINT else f" ({signal.Signals(signum).name})"
        self._say(f"stopping{by}: no new runs start; finished runs are kept (Ctrl-C again to stop at once)")

    def interrupt(self) -> None:
        """What a KeyboardInterrupt raised inside a run means: stop after this."""
        self.requested = True


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


class Executor(Protocol):
    """Runs ``tasks`` (each a dict for ``run_task``) and calls ``emit(task, result)`` once per
    finished task, in the calling thread. Polls ``stop.requested``: once it is set, no new
    task starts and the call returns after the finished ones are emitted."""

    def run(self, tasks: Sequence[dict], emit: Emit, stop: Stop) -> None: ...


@dataclasses.dataclass
class SerialExecutor:
    """Every run in this process, one after the other (``workers=0``)."""

    fn: Callable[[dict], dict] = run_task

    def run(self, tasks: Sequence[dict], emit: Emit, stop: Stop) -> None:
        for task in tasks:
            if stop.requested:
                return
            try:
                result = self.fn(task)
            except KeyboardInterrupt:
                stop.interrupt()
                return
            emit(task, result)


def executor_for(workers: Optional[int], client: Any = None, fn: Callable[[dict], dict] = run_task) -> Executor:
    """The executor a sweep asks for: a Dask ``client``, else ``workers`` local processes
    (None: one per core; 0: in this process)."""
    from .dask_cluster import DaskExecutor
    from .process_pool import ProcessPoolExecutor

    if client is not None:
        return DaskExecutor(client, fn)
    size = workers if workers is not None else default_workers()
    if size == 0:
        return SerialExecutor(fn)
    return ProcessPoolExecutor(size, fn)
