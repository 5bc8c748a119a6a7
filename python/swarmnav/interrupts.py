"""SIGTERM takes Ctrl-C's path: one exception for every stop signal.

Wherever swarmnav keeps its work on Ctrl-C, it catches ``KeyboardInterrupt`` (the partial run
saved, a sweep's rows tabled, a temporary output file removed). SIGTERM, what a supervisor, a
batch scheduler or a container runtime sends to stop a job, raises ``Terminated``, a
``KeyboardInterrupt`` that carries the signal, so the same code keeps the same work; the command
line then exits with 128 + the signal number (143 for SIGTERM, 130 for Ctrl-C).

>>> import signal
>>> exit_code(Terminated(signal.SIGTERM)), exit_code(KeyboardInterrupt())
(143, 130)
"""
from __future__ import annotations

import contextlib
import os
import signal
import threading
from typing import Iterator


class Terminated(KeyboardInterrupt):
    """A stop signal other than SIGINT, raised where Ctrl-C raises KeyboardInterrupt; ``signum`` says which."""

    def __init__(self, signum: int = signal.SIGTERM):
        super().__init__(int(signum))  # the only argument: a pickled copy is the same signal
        self.signum = int(signum)

    def __str__(self) -> str:
        try:
            return signal.Signals(self.signum).name
        except ValueError:
            return f"signal {self.signum}"


def signal_of(exc: BaseException) -> int:
    """The signal behind an interrupt: ``exc.signum`` (Terminated, SweepInterrupted), else SIGINT."""
    return int(getattr(exc, "signum", None) or signal.SIGINT)


def exit_code(exc: BaseException) -> int:
    """The exit code of a command stopped by ``exc``: 128 + its signal, as a shell reports a process
    killed by that signal (130 for Ctrl-C, 143 for SIGTERM)."""
    return 128 + signal_of(exc)


def interrupt_for(signum: int) -> KeyboardInterrupt:
    """What a handler raises for ``signum``: a plain KeyboardInterrupt for SIGINT (as Python's own
    handler does), else Terminated."""
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Inside the block SIGTERM raises Terminated in the main thread; the default is back
    afterwards. Only the default is replaced: a SIGTERM ignored from the start (as Python leaves
    an ignored SIGINT ignored) or handled by the program that called us stays as it was, and
    outside the main thread nothing changes. A process forked meanwhile (a process pool's
    worker) still dies of SIGTERM as by default: its parent decides."""
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGTERM) != signal.SIG_DFL:
        yield
        return
    owner = os.getpid()

    def handle(signum, frame):
        if os.getpid() != owner:  # a forked child that kept the handler
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        raise Terminated(signum)

    previous = signal.signal(signal.SIGTERM, handle)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
