"""Processes a test starts that must not outlive the test process, kill -9 of pytest included.

``tied_popen`` starts a process that the kernel kills when the process that started it dies
(``PR_SET_PDEATHSIG``, set between fork and exec and kept across exec), even when it runs in
a session of its own (a Dask scheduler or worker, a sweep): otherwise a killed test run leaves
them running, holding ports and cores. Linux only (CI and the test machines are Linux).
"""
from __future__ import annotations

import ctypes
import functools
import os
import signal
import subprocess

PR_SET_PDEATHSIG = 1


def _die_with(parent: int, sig: int) -> None:
    # In the child, between fork and exec: only async-signal-safe work here.
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, sig, 0, 0, 0) != 0:
        os._exit(125)
    if os.getppid() != parent:  # the parent died before the line above: nobody would kill us
        os._exit(125)


def tied_popen(args, *, sig: int = signal.SIGKILL, **kwargs) -> subprocess.Popen:
    """``subprocess.Popen(args, **kwargs)`` whose process gets ``sig`` when this one dies.

    The death signal follows the thread that forks (the kernel's rule): start these from the
    test's own thread, as pytest fixtures and tests do, not from a short-lived helper thread."""
    if "preexec_fn" in kwargs:
        raise TypeError("tied_popen sets preexec_fn itself")
    return subprocess.Popen(args, preexec_fn=functools.partial(_die_with, os.getpid(), sig), **kwargs)
