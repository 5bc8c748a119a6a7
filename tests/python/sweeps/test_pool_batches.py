"""The local pool's batches of short runs and its forked workers: one journal row per run whatever
the batching, a stop that lets a batch end after its current run, resume after such a stop, and
the start method chosen by the threads the sweep's process runs."""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import subprocess
import sys
import threading

import pandas as pd
import pytest

from swarmnav.sweeps import Stop, SweepInterrupted, run_sweep, sweep
from swarmnav.sweeps import process_pool, task as task_module
from swarmnav.sweeps.process_pool import BatchSizes, ProcessPoolExecutor
from support.sweep_specs import comparable, env, journal_lines, spec_doc


# --- how many runs travel together --------------------------------------------------------------


def test_one_run_a_batch_until_a_run_has_finished():
    assert BatchSizes(2).next(1000) == 1


def test_a_batch_lasts_about_its_seconds_by_the_runs_so_far():
    sizes = BatchSizes(2)
    for t in (0.04, 0.06, None, "x", -1):  # only real times count: mean 0.05 s a run
        sizes.record(t)
    assert sizes.next(1000) == int(BatchSizes.BATCH_SECONDS / 0.05)
    assert sizes.next(20) == 20 // (4 * 2)  # a share of what is left: the workers end together
    assert sizes.next(3) == 1
    fast = BatchSizes(1)
    fast.record(1e-5)
    assert fast.next(10_000) == BatchSizes.MOST


# --- a batch in the worker ----------------------------------------------------------------------


def _echo(task):
    return {"key": task["key"]}


def _fails_on_b(task):
    if task["key"] == "b":
        raise ValueError("b is broken")
    return {"key": task["key"]}


TASKS = [{"key": k} for k in "abc"]


def test_a_batch_starts_no_run_once_the_sweep_stops(monkeypatch):
    halt = threading.Event()
    monkeypatch.setattr(task_module, "_halt", halt)
    assert task_module.run_batch(_echo, TASKS) == [{"key": "a"}, {"key": "b"}, {"key": "c"}]
    halt.set()
    assert task_module.run_batch(_echo, TASKS) == []


def test_a_run_that_raises_ends_its_batch_with_the_runs_before_it():
    assert task_module.run_batch(_fails_on_b, TASKS) == [{"key": "a"}]
    with pytest.raises(ValueError, match="b is broken"):
        task_module.run_batch(_fails_on_b, TASKS[1:])


# --- batches in a sweep ---------------------------------------------------------------------------


@pytest.fixture
def batch_sizes(monkeypatch):
    """The batch sizes the pool chose, in the order it chose them."""
    chosen: list = []
    plain = BatchSizes.next

    def recorded(self, left):
        chosen.append(plain(self, left))
        return chosen[-1]

    monkeypatch.setattr(BatchSizes, "next", recorded)
    return chosen


def test_batched_runs_keep_one_journal_row_each_as_in_one_process(tmp_path, batch_sizes):
    doc = spec_doc(seeds=40)
    pooled = run_sweep(doc, tmp_path / "pool", workers=2)
    assert max(batch_sizes) > 1, batch_sizes  # short runs did travel together
    rows = journal_lines(tmp_path / "pool")
    assert sorted(r["seed"] for r in rows) == list(range(40))
    serial = sweep(doc, out=tmp_path / "serial", workers=0)
    pd.testing.assert_frame_equal(comparable(pooled.table), comparable(serial))
    assert all(r["task_time"] >= r["wall_time"] > 0 for r in rows)  # each run timed on its own


class StopAfter(ProcessPoolExecutor):
    """Stops the sweep after ``rows`` rows, as the first Ctrl-C does (``Stop`` sets the flag)."""

    def __init__(self, workers: int, rows: int):
        super().__init__(workers)
        self.rows = rows

    def run(self, tasks, emit, stop):
        seen = [0]

        def counted(task, result):
            emit(task, result)
            seen[0] += 1
            if seen[0] == self.rows:
                stop.requested = True

        super().run(tasks, counted, stop)


def test_a_stop_inside_batches_keeps_every_finished_run_and_resume_runs_the_rest(tmp_path, batch_sizes):
    doc = spec_doc(seeds=60)
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(doc, tmp_path, executor=StopAfter(2, rows=20))
    assert max(batch_sizes) > 1, batch_sizes
    partial = journal_lines(tmp_path)
    # The batches in flight ended after their current run: fewer than all rows, none twice.
    assert 20 <= len(partial) < 60 and len({r["key"] for r in partial}) == len(partial)
    assert len(info.value.outcome.table) == len(partial)
    done = run_sweep(doc, tmp_path, workers=2, resume=True)
    assert (done.reused, done.ran) == (len(partial), 60 - len(partial))
    keys = [r["key"] for r in journal_lines(tmp_path)]
    assert len(keys) == len(set(keys)) == 60
    fresh = sweep(doc, out=tmp_path / "fresh", workers=0)
    pd.testing.assert_frame_equal(comparable(done.table), comparable(fresh))


def test_runs_not_started_by_a_stopped_batch_are_not_emitted():
    tasks = [{"key": f"k{i}"} for i in range(40)]
    emitted: list = []
    with Stop(lambda _: None) as stop:
        def emit(task, result):
            emitted.append(task["key"])
            if len(emitted) == 12:
                stop.requested = True

        ProcessPoolExecutor(2, _slow_echo).run(tasks, emit, stop)
    assert 12 <= len(emitted) < 40 and len(set(emitted)) == len(emitted)


def _slow_echo(task):
    import time

    time.sleep(0.01)
    return {"key": task["key"], "task_time": 0.01}


# --- the start method -----------------------------------------------------------------------------


FORKED = """
import signal, threading
from swarmnav.sweeps import Stop, process_pool

def sigterm_is_default(_):
    return signal.getsignal(signal.SIGTERM) == signal.SIG_DFL

assert threading.active_count() == 1
print(process_pool._pool_context().get_start_method())
with Stop(lambda _: None):  # the sweep's own SIGTERM handler is in place when the workers fork
    pool, _ = process_pool._new_pool(1)
    print(pool.submit(sigterm_is_default, None).result(timeout=60))
    pool.shutdown()
"""


def test_workers_fork_from_a_single_threaded_sweep_and_die_on_sigterm():
    # In a fresh interpreter: this one may run threads other tests left.
    r = subprocess.run([sys.executable, "-c", FORKED], env=env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["fork", "True"]


def test_a_process_with_another_thread_starts_its_workers_from_a_forkserver():
    done = threading.Event()
    t = threading.Thread(target=done.wait, daemon=True)
    t.start()
    try:
        assert process_pool._pool_context().get_start_method() == "forkserver"
    finally:
        done.set()
        t.join()



def test_workers_started_for_nothing_to_run_are_shut_down():
    before = set(multiprocessing.active_children())
    executor = ProcessPoolExecutor(2)
    executor.start()
    ours = set(multiprocessing.active_children()) - before  # forked: both; from a forkserver: one so far
    assert ours
    with Stop(lambda _: None) as stop:
        executor.run([], lambda task, result: None, stop)
    assert not any(p.is_alive() for p in ours)


class RefusingPool:
    """Runs batches in threads; its submit raises BrokenProcessPool once, at the ``refuse``-th call
    overall, as a real pool does when a worker died between the sweep's last wait and its submit."""

    calls = 0

    def __init__(self, refuse: int):
        self.refuse, self.threads = refuse, cf.ThreadPoolExecutor(2)

    def submit(self, fn, *args):
        RefusingPool.calls += 1
        if RefusingPool.calls == self.refuse:
            raise cf.process.BrokenProcessPool("a child process terminated abruptly")
        return self.threads.submit(fn, *args)

    def shutdown(self, wait=True, cancel_futures=False):
        self.threads.shutdown(wait=wait, cancel_futures=cancel_futures)


@pytest.mark.parametrize("refuse", [1, 3])  # with nothing in flight yet, and with runs in flight
def test_a_pool_that_breaks_before_a_submit_loses_no_run(monkeypatch, refuse):
    RefusingPool.calls = 0
    monkeypatch.setattr(process_pool, "_new_pool", lambda workers: (RefusingPool(refuse), threading.Event()))
    tasks = [{"key": f"k{i}"} for i in range(12)]
    emitted: list = []
    with Stop(lambda _: None) as stop:
        ProcessPoolExecutor(2, _echo).run(tasks, lambda task, result: emitted.append(result["key"]), stop)
    assert sorted(emitted) == sorted(t["key"] for t in tasks)  # each once
    assert RefusingPool.calls > refuse
