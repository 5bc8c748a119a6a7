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
    with open(log, "wb") as f:
        return subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=f, stderr=subprocess.STDOUT,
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
        yield address, workers
    finally:
        _stop(procs[::-1])


def test_a_killed_worker_loses_no_row_and_duplicates_none(tmp_path, cluster):
    started = time.monotonic()
    address, (victim, survivor) = cluster
    spec = tmp_path / "s.yaml"
    spec.write_text(json.dumps(DOC))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "swarmnav", "sweep", str(spec), "--out", str(out),
                             "--scheduler", address, "--quiet"], env=_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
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
    address, _ = cluster
    doc = dict(DOC, seeds=6)
    with distributed.Client(address, timeout="20s", set_as_default=False) as client:
        df = sweep(doc, out=tmp_path / "out", client=client)
    assert df["seed"].tolist() == list(range(6)) and (df["status"] == "ok").all()
    assert len((tmp_path / "out" / JOURNAL).read_text().splitlines()) == 6
