"""Sweeps on a real Dask distributed cluster: a ``dask scheduler`` and two ``dask worker``
processes on 127.0.0.1; one worker is SIGKILLed mid-sweep and every row must still arrive
exactly once, with the same values as a local run. CI installs Dask (.ci/sweep-deps.sh)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.dask
# Installed by the README's test command (pip install ".[test,sweep,dask]"): missing is a failure.
import distributed  # noqa: E402
import pandas as pd  # noqa: E402

from support.tied import tied_popen  # noqa: E402
from swarmnav.sweeps import JOURNAL, sweep  # noqa: E402

REPO = Path(__file__).resolve().parents[3]
SEEDS = 80
DOC = {"scenarios": [str(REPO / "scenarios" / "paper-wall.yaml")], "seeds": SEEDS,
       "overrides": {"groups.*.start.jitter": 0.3}}


def _env() -> dict:
    e = dict(os.environ, MPLBACKEND="Agg")
    e.pop("PYTHONWARNINGS", None)
    return e


def _start(args, log: Path) -> subprocess.Popen:
    # A session of its own (a signal to the test's group does not reach it), but tied to the test
    # process: when pytest is killed, the kernel kills the scheduler and the workers too.
    with open(log, "wb") as f:
        return tied_popen([sys.executable, "-m", "dask", *args], stdout=f, stderr=subprocess.STDOUT,
                          env=_env(), start_new_session=True)


def _stop(procs) -> None:
    for p in procs:
        if p.poll() is None:
            with_group = os.getpgid(p.pid) == p.pid
            (os.killpg if with_group else os.kill)(p.pid, signal.SIGKILL)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:  # pragma: no cover
            pass


def _sweep_on(address: str, tmp_path: Path, out: Path) -> subprocess.Popen:
    """``swarmnav sweep`` of DOC into ``out`` on the cluster at ``address``, in its own session."""
    spec = tmp_path / "s.yaml"
    spec.write_text(json.dumps(DOC))
    return tied_popen([sys.executable, "-m", "swarmnav", "sweep", str(spec), "--out", str(out),
                       "--scheduler", address, "--quiet"], env=_env(), stdout=subprocess.PIPE,
                      stderr=subprocess.PIPE, text=True, start_new_session=True)


def _rows(out: Path) -> list:
    path = out / JOURNAL
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.endswith("}")]


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two single-thread workers (no nanny: a killed worker stays dead)."""
    procs = []
    file = tmp_path / "scheduler.json"
    try:
        procs.append(_start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                             "--scheduler-file", str(file)], tmp_path / "scheduler.log"))
        deadline = time.monotonic() + 30
        while not file.is_file() and time.monotonic() < deadline:
            assert procs[0].poll() is None, (tmp_path / "scheduler.log").read_text()
            time.sleep(0.1)
        time.sleep(0.2)  # the file is written whole, but be gentle
        address = json.loads(file.read_text())["address"]
        workers = []
        for i in (1, 2):
            w = _start(["worker", "--scheduler-file", str(file), "--nthreads", "1", "--no-dashboard", "--no-nanny",
                        "--host", "127.0.0.1", "--name", f"w{i}", "--local-directory", str(tmp_path / f"w{i}")],
                       tmp_path / f"w{i}.log")
            procs.append(w)
            workers.append(w)
        with distributed.Client(address, timeout="20s", set_as_default=False) as client:
            client.wait_for_workers(2, timeout=30)
        yield address, workers, procs[0]
    finally:
        _stop(procs[::-1])


def test_a_killed_worker_loses_no_row_and_duplicates_none(tmp_path, cluster):
    started = time.monotonic()
    address, (victim, survivor), _ = cluster
    out = tmp_path / "out"
    proc = _sweep_on(address, tmp_path, out)
    try:
        deadline = time.monotonic() + 40
        # Kill the victim once it has delivered some rows: it is working, with runs queued.
        while time.monotonic() < deadline and proc.poll() is None:
            if sum(r["worker"].endswith(f":{victim.pid}") for r in _rows(out)) >= 3:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep ended before a worker could be killed"
        victim.send_signal(signal.SIGKILL)
        victim.wait(timeout=10)
        at_kill = len(_rows(out))
        stdout, stderr = proc.communicate(timeout=45)
    finally:
        _stop([proc])
    assert proc.returncode == 0, stderr
    assert at_kill < SEEDS, "the worker was killed after the sweep had finished"
    rows = _rows(out)
    keys = [r["key"] for r in rows]
    assert len(keys) == SEEDS and len(set(keys)) == SEEDS  # every row exactly once
    by_worker = {pid: sum(r["worker"].endswith(f":{pid}") for r in rows) for pid in (victim.pid, survivor.pid)}
    assert by_worker[victim.pid] >= 3 and by_worker[victim.pid] + by_worker[survivor.pid] == SEEDS
    table = pd.read_parquet(out / "results.parquet")
    assert table["seed"].tolist() == list(range(SEEDS)) and (table["status"] == "ok").all()
    # The same numbers as a local run: rerun runs are the same runs.
    local = sweep(DOC, out=tmp_path / "local", workers=2)
    cols = ["seed", "success", "arrived", "time_to_goal_max", "min_clearance_robot_robot", "steps"]
    pd.testing.assert_frame_equal(table[cols], local[cols], check_dtype=False)
    assert time.monotonic() - started < 60


def test_the_python_api_takes_a_client(tmp_path, cluster):
    address, _, _ = cluster
    doc = dict(DOC, seeds=6)
    with distributed.Client(address, timeout="20s", set_as_default=False) as client:
        df = sweep(doc, out=tmp_path / "out", client=client)
    assert df["seed"].tolist() == list(range(6)) and (df["status"] == "ok").all()
    assert len((tmp_path / "out" / JOURNAL).read_text().splitlines()) == 6


def test_a_lost_scheduler_stops_the_sweep_in_one_line_without_a_traceback(tmp_path, cluster):
    """The scheduler dies mid-sweep: the sweep used to wait forever for futures that could not
    finish, then print Dask's traceback after its own message. Now: exit 1 within the client's
    reconnect time (8 s here) plus a margin, one line of ours, the finished rows kept."""
    address, _, scheduler = cluster
    out = tmp_path / "out"
    proc = _sweep_on(address, tmp_path, out)
    try:
        deadline = time.monotonic() + 40
        while time.monotonic() < deadline and proc.poll() is None and len(_rows(out)) < 3:
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep ended before the scheduler could be killed"
        scheduler.send_signal(signal.SIGKILL)
        scheduler.wait(timeout=10)
        killed = time.monotonic()
        _, stderr = proc.communicate(timeout=60)
        took = time.monotonic() - killed
    finally:
        _stop([proc])
    assert proc.returncode == 1, stderr
    assert took < 30, f"{took:.1f} s to notice the scheduler was gone"
    assert "Traceback" not in stderr and "ClosedClientError" not in stderr, stderr
    ours = [line for line in stderr.splitlines() if line.startswith("swarmnav:")]
    assert len(ours) == 1 and "sweep stopped: lost the Dask scheduler at " + address in ours[0], stderr
    assert ours[0].endswith("--resume") and stderr.rstrip().endswith(ours[0]), stderr  # nothing after it
    rows = _rows(out)
    assert 3 <= len(rows) < SEEDS and len({r["key"] for r in rows}) == len(rows)
    assert len(pd.read_parquet(out / "results.parquet")) == len(rows)  # the tables hold what finished


_LOCAL_CLUSTER_SWEEP = """
import sys
import distributed
import swarmnav
if __name__ == "__main__":
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with distributed.Client(cluster) as client:
        swarmnav.sweep(sys.argv[1], out=sys.argv[2], client=client)
"""


def test_local_cluster_workers_end_when_the_sweep_script_is_killed(tmp_path):
    """A script that sweeps on a LocalCluster of its own is killed -9 mid-run: its worker
    processes (Dask's, started by multiprocessing) end too, by Dask's watch of their parent."""
    from support.long_run import LONG_RUN
    from support.processes import alive, cpu_seconds, descendants, wait_for

    (tmp_path / "long.yaml").write_text(LONG_RUN)
    (tmp_path / "s.yaml").write_text("scenarios: [long.yaml]\nseeds: 4\n")
    script = tmp_path / "sweep_script.py"
    script.write_text(_LOCAL_CLUSTER_SWEEP)
    proc = tied_popen([sys.executable, str(script), str(tmp_path / "s.yaml"), str(tmp_path / "out")], env=_env(),
                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    kids: set = set()
    try:
        def busy_workers():  # two children each stepping a run (the resource tracker idles)
            found = {p for p in descendants(proc.pid) if cpu_seconds(p) > 1.0}
            return found if len(found) >= 2 else None

        kids = wait_for(busy_workers, 180, "two busy Dask worker processes")
        kids |= descendants(proc.pid)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        wait_for(lambda: not any(alive(p) for p in kids), 30, "the Dask workers to end")
    finally:
        for p in kids:
            if alive(p):
                os.kill(p, signal.SIGKILL)
        _stop([proc])


class _FakeClient:
    def __init__(self, status: str, close_raises: bool = False):
        self.status, self.close_raises, self.closed = status, close_raises, False

        class _Scheduler:
            address = "tcp://10.0.0.1:8786"

        self.scheduler = _Scheduler()

    def close(self, timeout=None):
        self.closed = True
        if self.close_raises:
            import logging

            logging.getLogger("distributed.client").error("cannot close", exc_info=RuntimeError("gone"))
            raise OSError("the scheduler is gone")


@pytest.mark.parametrize("status", ["closing", "closed", "failed"])
def test_a_client_that_gave_up_on_its_scheduler_aborts_the_sweep(status):
    from swarmnav.sweeps.dask_cluster import _check_connected
    from swarmnav.sweeps.errors import SweepAborted

    with pytest.raises(SweepAborted, match=f"lost the Dask scheduler at tcp://10.0.0.1:8786 \\(the client is {status}"):
        _check_connected(_FakeClient(status))


def test_a_closed_client_that_forgot_its_scheduler_is_named_by_the_address_known_before():
    # Seen in the lost-scheduler test: a closed client no longer says where its scheduler was,
    # and the line read "lost the Dask scheduler at ?".
    from swarmnav.sweeps.dask_cluster import _check_connected
    from swarmnav.sweeps.errors import SweepAborted

    client = _FakeClient("closed")
    client.scheduler = None
    with pytest.raises(SweepAborted, match="lost the Dask scheduler at tcp://10.0.0.2:8786 "):
        _check_connected(client, "tcp://10.0.0.2:8786")
    with pytest.raises(SweepAborted, match="lost the Dask scheduler at \\? "):
        _check_connected(client)


@pytest.mark.parametrize("status", ["running", "connecting", "newly-created"])
def test_a_client_still_at_work_or_reconnecting_goes_on(status):
    from swarmnav.sweeps.dask_cluster import _check_connected

    _check_connected(_FakeClient(status))


def test_closing_a_broken_client_prints_nothing_and_raises_nothing(capfd):
    from swarmnav.sweeps.dask_cluster import close_client

    client = _FakeClient("closed", close_raises=True)
    close_client(client)
    assert client.closed
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_dask_log_lines_keep_their_message_and_lose_their_traceback():
    import io
    import logging

    from swarmnav.sweeps.dask_cluster import one_line_dask_logs

    logger = logging.getLogger("distributed.client")
    stream = io.StringIO()
    handler = logging.StreamHandler(stream)  # as Dask's own handlers: on its loggers
    logger.addHandler(handler)
    try:
        one_line_dask_logs()
        one_line_dask_logs()  # twice: still one filter per handler
        assert sum(type(f).__name__ == "_NoTraceback" for f in handler.filters) == 1
        try:
            raise ConnectionError("refused")
        except ConnectionError:
            logger.exception("Failed to reconnect to scheduler")
    finally:
        logger.removeHandler(handler)
    text = stream.getvalue()
    assert text == "Failed to reconnect to scheduler\n", text
