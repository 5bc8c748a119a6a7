"""The executors against the Executor protocol, without a cluster: the serial one, and the Dask
one's bookkeeping with a stand-in client whose futures are cancelled or fail on demand (a
real cluster, with killed workers, is in test_sweep_dask.py)."""

from __future__ import annotations

import collections

import pytest

from swarmnav.sweeps import DaskExecutor, SerialExecutor, Stop, SweepAborted, executor_for
from swarmnav.sweeps.process_pool import ProcessPoolExecutor


class FakeFuture:
    def __init__(self, status: str, value=None, error=None):
        self.status, self._value, self._error = status, value, error

    def add_done_callback(self, callback) -> None:
        callback(self)

    def done(self) -> bool:
        return True

    def result(self):
        return self._value

    def exception(self):
        return self._error


class FakeClient:
    """Runs each submitted task at once; ``fates[key]`` lists the statuses its submissions get
    in turn ("finished" when the list runs out)."""

    def __init__(self, fates: dict):
        self.fates = {k: collections.deque(v) for k, v in fates.items()}
        self.submitted: list = []
        self.cancelled: list = []

    def nthreads(self) -> dict:
        return {"tcp://w1": 1, "tcp://w2": 1}

    def submit(self, fn, task, key: str, pure: bool):
        assert pure is False and key not in [k for k, _ in self.submitted], "a resubmission needs a new key"
        self.submitted.append((key, task["key"]))
        fate = self.fates.get(task["key"])
        status = fate.popleft() if fate else "finished"
        return FakeFuture(status, value=fn(task) if status == "finished" else None)

    def cancel(self, futures) -> None:
        self.cancelled += list(futures)


def echo(task: dict) -> dict:
    return {"key": task["key"], "status": "ok"}


def collect(executor, tasks) -> list:
    emitted: list = []
    with Stop(lambda _: None) as stop:
        executor.run(tasks, lambda task, result: emitted.append((task["key"], result["status"])), stop)
    return emitted


TASKS = [{"key": f"run-{i}"} for i in range(5)]


def test_serial_runs_every_task_in_order():
    assert collect(SerialExecutor(echo), TASKS) == [(t["key"], "ok") for t in TASKS]


def test_executor_for_picks_by_arguments():
    assert isinstance(executor_for(0), SerialExecutor)
    assert isinstance(executor_for(3), ProcessPoolExecutor) and executor_for(3).workers == 3
    assert isinstance(executor_for(None, client=FakeClient({})), DaskExecutor)


def test_dask_resubmits_a_lost_or_cancelled_run_under_a_new_key():
    client = FakeClient({"run-1": ["cancelled"], "run-3": ["lost", "cancelled"]})
    emitted = collect(DaskExecutor(client, echo), TASKS)
    assert sorted(emitted) == [(t["key"], "ok") for t in TASKS]  # each exactly once
    per_task = collections.Counter(task for _, task in client.submitted)
    assert per_task == {"run-0": 1, "run-1": 2, "run-2": 1, "run-3": 3, "run-4": 1}


def test_dask_gives_up_after_three_resubmissions():
    client = FakeClient({"run-2": ["cancelled"] * 4})
    with pytest.raises(SweepAborted, match=r"failed a run \(cancelled\)"):
        collect(DaskExecutor(client, echo), TASKS)
    assert collections.Counter(task for _, task in client.submitted)["run-2"] == 4


def test_dask_records_a_run_that_killed_its_workers():
    class KilledWorker(Exception):
        pass

    class Client(FakeClient):
        def submit(self, fn, task, key, pure):
            if task["key"] == "run-0":
                self.submitted.append((key, task["key"]))
                return FakeFuture("error", error=KilledWorker("run-0 killed 3 workers"))
            return super().submit(fn, task, key, pure)

    emitted = collect(DaskExecutor(Client({}), echo), TASKS)
    assert dict(emitted)["run-0"] == "error" and sorted(k for k, _ in emitted) == [t["key"] for t in TASKS]


class ClosingClient(FakeClient):
    """A client that gives up on its scheduler after ``good`` submissions: later submits raise,
    as distributed's ClosedClientError does, and its status says it is closed."""

    def __init__(self, good: int):
        super().__init__({})
        self.good, self.status = good, "running"

    def submit(self, fn, task, key: str, pure: bool):
        if len(self.submitted) >= self.good:
            self.status = "closed"
            raise RuntimeError("Client is closed. Can't send update-graph message.")
        return super().submit(fn, task, key, pure)


@pytest.mark.parametrize("good", [0, 2])
def test_dask_a_client_closed_between_two_submits_is_our_one_line(good):
    with pytest.raises(SweepAborted) as info:
        collect(DaskExecutor(ClosingClient(good), echo), TASKS)
    assert "lost the Dask scheduler" in str(info.value)
