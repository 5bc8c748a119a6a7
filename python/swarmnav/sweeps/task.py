"""One run of a sweep, as a worker runs it: never raises for a bad run, reports its status."""
from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import signal
import socket
import time
import traceback
from pathlib import Path

from ..engine import run
from ..scenario import ScenarioError, parse_scenario


def run_task(task: dict) -> dict:
    """Runs one planned run and returns its result fields. Never raises for a bad run.

    Runs in the worker process (local pool or Dask worker) with one engine thread.
    """
    started = time.perf_counter()
    out: dict = {"key": task["key"], "status": "ok", "message": "",
                 "worker": f"{socket.gethostname()}:{os.getpid()}", "engine": engine_build()}
    try:
        scenario = parse_scenario(task["doc"], source=task["source"], overrides=task["overrides"])
        m = run(scenario, threads=1, progress=False).metrics
        out.update(
            success=bool(m["success"]), arrived=m["arrived"], robots=m["robots"],
            collisions_robot_robot=m["collisions"]["robot_robot"],
            collisions_robot_obstacle=m["collisions"]["robot_obstacle"],
            time_to_goal_mean=m["time_to_goal"]["mean"], time_to_goal_max=m["time_to_goal"]["max"],
            min_clearance_robot_robot=m["min_clearance"]["robot_robot"],
            min_clearance_robot_obstacle=m["min_clearance"]["robot_obstacle"],
            steps=m["steps"], sim_time=m["sim_time"], wall_time=m["wall_time"],
        )
    except ScenarioError as exc:
        out.update(status="invalid", message=str(exc))
    except RuntimeError as exc:
        if type(exc) is RuntimeError:  # the engine's NaN guard; subclasses (RecursionError, ...) are bugs
            out.update(status="diverged", success=False, message=str(exc))
        else:
            out.update(status="error", message=error_text(exc))
    except Exception as exc:  # a bad run records its status; the sweep goes on
        out.update(status="error", message=error_text(exc))
    out["task_time"] = round(time.perf_counter() - started, 6)
    return out


@functools.lru_cache(maxsize=None)
def engine_build() -> str:
    """A short digest of the engine binary this process loaded: rows from different builds
    of ``swarmnav._core`` (a rebuild in the middle of a sweep) can be told apart."""
    from .._engine import core

    try:
        return hashlib.sha256(Path(core.__file__).read_bytes()).hexdigest()[:12]
    except (OSError, AttributeError, TypeError):
        return "unknown"


def error_text(exc: BaseException) -> str:
    where = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
    at = f" (at {Path(where[0].filename).name}:{where[0].lineno})" if where else ""
    return f"{type(exc).__name__}: {exc}{at}"


def crashed(task: dict, why: str) -> dict:
    return {"key": task["key"], "status": "error", "message": why, "worker": "", "engine": "", "task_time": None}


def worker_init(sweep_pid: int | None = None) -> None:
    # Ctrl-C in a terminal reaches the whole process group; only the parent decides what to do.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sweep_pid is not None:
        follow_parent(sweep_pid)


def follow_parent(sweep_pid: int, every: float = 0.5) -> None:
    """A worker ends when the sweep that started it is gone (kill -9 included): the kernel kills
    it with its direct parent (PR_SET_PDEATHSIG; the forkserver when there is one), and a watch
    thread ends it when the sweep's process itself no longer exists."""
    import ctypes
    import threading
    import time

    with contextlib.suppress(Exception):  # Linux only; elsewhere the watch thread alone
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() == 1:  # the parent died before the line above
        os._exit(1)

    def gone() -> bool:
        try:
            os.kill(sweep_pid, 0)
        except (ProcessLookupError, PermissionError):  # PermissionError: the pid now is someone else's
            return True
        try:  # a killed sweep stays a zombie until its own parent reaps it: that is gone too
            return open(f"/proc/{sweep_pid}/stat").read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
        except OSError:
            return False

    def watch():
        while True:
            time.sleep(every)
            if gone():
                os._exit(1)

    threading.Thread(target=watch, name="swarmnav-follow-parent", daemon=True).start()
