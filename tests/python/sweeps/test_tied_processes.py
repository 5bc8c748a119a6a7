"""The processes tests start (Dask schedulers and workers, sweeps) die with the test process,
kill -9 of pytest included (support/tied.py): a killed test run used to leave them running.

Each case starts a stand-in for pytest (a small Python parent) that starts the process as the
fixtures do, then kills the parent with SIGKILL and watches the child. A control case starts
the child untied and sees it survive: the watch can tell the two apart."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from support.processes import alive, wait_for
from support.tied import tied_popen

TESTS = Path(__file__).resolve().parents[1]

_PARENT = """
import json, subprocess, sys, time
sys.path.insert(0, sys.argv[1])
from support.tied import tied_popen
tied, session, args = sys.argv[2] == "tied", sys.argv[3] == "session", json.loads(sys.argv[4])
start = tied_popen if tied else subprocess.Popen
child = start(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=session)
print(child.pid, flush=True)
time.sleep(600)
"""


def _orphan_after_parent_killed(args: list, tied: bool, session: bool, ready=None, grace: float = 5.0) -> tuple:
    """(child pid, alive ``grace`` s after its parent was killed); the parent is killed once
    ``ready()`` is true (the child is up), right away without it."""
    parent = subprocess.Popen([sys.executable, "-c", _PARENT, str(TESTS), "tied" if tied else "plain",
                               "session" if session else "group", json.dumps(args)],
                              stdout=subprocess.PIPE, text=True, start_new_session=True)
    child = 0
    try:
        child = int(parent.stdout.readline())
        if ready is not None:
            wait_for(ready, 60, "the child to start")
        assert alive(child), "the child did not start"
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        deadline = time.monotonic() + grace
        while alive(child) and time.monotonic() < deadline:
            time.sleep(0.05)
        return child, alive(child)
    finally:
        if child and alive(child):
            os.kill(child, signal.SIGKILL)
        if parent.poll() is None:
            parent.kill()
        parent.communicate()


@pytest.mark.parametrize("session", [True, False])
def test_a_tied_process_dies_with_its_parent(session):
    _, survived = _orphan_after_parent_killed(["sleep", "300"], tied=True, session=session)
    assert not survived


def test_an_untied_process_outlives_its_parent_the_control():
    _, survived = _orphan_after_parent_killed(["sleep", "300"], tied=False, session=True)
    assert survived  # what the fixtures did before: the watch above would have seen it


@pytest.mark.dask
def test_a_dask_scheduler_started_as_the_fixture_does_dies_with_pytest(tmp_path):
    file = tmp_path / "scheduler.json"
    args = [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
            "--scheduler-file", str(file)]
    # Killed once it is up (its file written), not while Python is still starting.
    child, survived = _orphan_after_parent_killed(args, tied=True, session=True, ready=file.is_file, grace=10)
    assert not survived, f"the scheduler {child} outlived the test process"


def test_tied_popen_refuses_a_preexec_fn_of_its_own():
    with pytest.raises(TypeError, match="preexec_fn"):
        tied_popen(["true"], preexec_fn=lambda: None)
