"""One run of a sweep, as a worker runs it: never raises for a bad run, reports its status."""
from __future__ import annotations

import collections
import contextlib
import functools
import gc
import hashlib
import os
import re
import signal
import socket
import time
import traceback
from pathlib import Path

from ..engine import build_world, run, run_metrics
from ..scenario import PreparedScenario, Scenario, ScenarioError, parse_scenario, prepare_scenario
from ..scenario.estimates import check_recording, steps_of


def run_task(task: dict) -> dict:
    """Runs one planned run and returns its result fields. Never raises for a bad run.

    Runs in the worker process (local pool or Dask worker) with one engine thread.
    """
    started = time.perf_counter()
    out: dict = {"key": task["key"], "status": "ok", "message": "",
                 "worker": f"{socket.gethostname()}:{os.getpid()}", "engine": engine_build()}
    try:
        m = metrics_of(task)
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


_SEED_OVERRIDE = re.compile(r"world\.seed=([0-9]+)")
_PREPARED_KEPT = 8
_prepared: collections.OrderedDict[tuple, PreparedScenario] = collections.OrderedDict()


def metrics_of(task: dict) -> dict:
    """``run(scenario_of(task), threads=1, progress=False).metrics``: the same metrics and the same
    errors. A task whose last override is its seed (every run a plan makes) takes the short way:
    its prepared scenario placed for the seed without the loader's start check, and one engine
    world, which makes that check as it is built (the loader's check builds a world of its own).
    Whatever fails on the short way is done again the long way, so that its error is the loader's
    or run()'s own."""
    short = _seeded_world(task)
    if short is None:
        return run(scenario_of(task), threads=1, progress=False).metrics
    return run_metrics(*short)


def _seeded_world(task: dict) -> tuple | None:
    """(scenario, its world, steps) for a task ending in a seed override, as run() builds them
    after its budget checks; None for any other task or when anything fails."""
    seeded = _seed_split(task)
    if seeded is None:
        return None
    try:
        scenario = _prepared_for(task, seeded[0]).place(seeded[1], check_starts=False)
        steps = steps_of(scenario.world.duration, scenario.world.dt)
        # run()'s budget checks (check_run): its robot count and memory checks are the loader's
        # own, with the same values (the scenario's duration, no introspection); the recording's
        # counts its steps as run() does.
        check_recording(scenario, scenario.source, steps)
        return scenario, build_world(scenario, threads=1), steps  # the engine's start check
    except Exception:  # noqa: BLE001 - the long way raises it again, as the loader or run() words it
        return None


def scenario_of(task: dict) -> Scenario:
    """``parse_scenario`` of the task's document and overrides, the same Scenario and the same
    errors. The runs of a sweep mostly differ in their seed alone, the plan's last override: the
    seed-independent part (validation, the controller's table, the shape and target checks) is
    prepared once per worker for each document and other overrides; each run places its robots.
    Any error is left to ``parse_scenario`` itself, so its message cannot differ."""
    doc, source, overrides = task["doc"], task["source"], list(task["overrides"])
    seeded = _seed_split(task)
    if seeded is None:
        return parse_scenario(doc, source=source, overrides=overrides)
    try:
        return _prepared_for(task, seeded[0]).place(seeded[1])
    except (ScenarioError, ValueError):
        return parse_scenario(doc, source=source, overrides=overrides)


def _seed_split(task: dict) -> tuple | None:
    """(the overrides but the last, the seed) when the task's last override is ``world.seed=N``."""
    overrides = list(task["overrides"])
    match = _SEED_OVERRIDE.fullmatch(overrides[-1]) if overrides and isinstance(overrides[-1], str) else None
    return None if match is None else (overrides[:-1], int(match.group(1)))


def _prepared_for(task: dict, overrides: list) -> PreparedScenario:
    """The worker's prepared scenario for the task's document and ``overrides`` (kept for the
    last few documents); prepare_scenario's errors are raised."""
    doc, source = task["doc"], task["source"]
    # repr, not a digest of the values: two documents share a key only when they print alike
    # (1 and 1.0, True and 1, "1" and 1 do not).
    key = (repr(source), repr(doc), repr(overrides))
    prepared = _prepared.get(key)
    if prepared is None:
        prepared = prepare_scenario(doc, source=source, overrides=overrides)
        _prepared[key] = prepared
        while len(_prepared) > _PREPARED_KEPT:
            _prepared.popitem(last=False)
    else:
        _prepared.move_to_end(key)
    return prepared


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


#: Set by the sweep (through ``worker_init``) when it stops: a batch starts no further run.
_halt = None


def run_batch(fn, tasks: list) -> list:
    """``fn`` of each task in turn, in the worker; the results of those run. Stops before the next
    run once the sweep is stopping, and after a run that raised (that run and the rest are not in
    the results: the sweep gives them to a worker again, where the error then ends the sweep)."""
    results: list = []
    for task in tasks:
        if _halt is not None and _halt.is_set():
            break
        try:
            results.append(fn(task))
        except Exception:
            if not results:
                raise
            break
    return results


def crashed(task: dict, why: str) -> dict:
    return {"key": task["key"], "status": "error", "message": why, "worker": "", "engine": "", "task_time": None}


def worker_init(sweep_pid: int | None = None, halt=None) -> None:
    global _halt
    _halt = halt
    # What the worker starts with (the sweep's whole heap, when forked) stays: the collector then
    # leaves it out of every full collection, which would otherwise walk it every few runs.
    gc.freeze()
    # Ctrl-C in a terminal reaches the whole process group; only the parent decides what to do.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # A forked worker has the sweep's own SIGTERM handler (it only sets a flag): the pool ends
    # its workers with SIGTERM.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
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
