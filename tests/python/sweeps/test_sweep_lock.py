"""Two sweeps into one --out at once: the second is refused (one line) and the first goes on;
after kill -9 of a sweep, its worker processes (and a forkserver, if any) end within seconds."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from support.long_run import LONG_RUN
from support.processes import alive as _alive
from support.processes import descendants as _descendants
from support.processes import wait_for as _wait
from support.tied import tied_popen

pytest.importorskip("pandas")


def _spec(tmp_path: Path, seeds: int) -> Path:
    (tmp_path / "long.yaml").write_text(LONG_RUN)
    (tmp_path / "s.yaml").write_text(f"scenarios: [long.yaml]\nseeds: {seeds}\n")
    return tmp_path / "s.yaml"


def _start(spec: Path, out: Path, workers: int) -> subprocess.Popen:
    return tied_popen([sys.executable, "-m", "swarmnav", "sweep", str(spec), "--out", str(out),
                       "--workers", str(workers), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                      text=True, start_new_session=True)


def test_a_second_sweep_into_the_same_out_is_refused(tmp_path):
    spec, out = _spec(tmp_path, 2), tmp_path / "out"
    first = _start(spec, out, 1)
    try:
        _wait(lambda: (out / "sweep.json").exists(), 120, "the first sweep")
        second = subprocess.run([sys.executable, "-m", "swarmnav", "sweep", str(spec), "--out", str(out), "--workers",
                                 "1", "--resume", "--quiet"], capture_output=True, text=True, timeout=120)
        assert second.returncode == 1, second.stderr
        assert "another sweep is writing into this folder" in second.stderr
        assert len(second.stderr.strip().splitlines()) == 1
        assert first.poll() is None
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.communicate()


def test_workers_end_when_the_sweep_is_killed(tmp_path):
    spec, out = _spec(tmp_path, 4), tmp_path / "out"
    sweep = _start(spec, out, 2)
    kids: set = set()
    try:
        # Two workers (forked from the sweep; a forkserver beside them when the sweep had threads).
        kids = _wait(lambda: (lambda d: d if len(d) >= 2 else None)(_descendants(sweep.pid)), 180,
                     "two workers")
        time.sleep(1.0)
        kids = _descendants(sweep.pid) | kids
        sweep.send_signal(signal.SIGKILL)  # the sweep only: its workers must notice by themselves
        _wait(lambda: not any(_alive(p) for p in kids), 30, f"workers {sorted(p for p in kids if _alive(p))} to end")
        sweep.communicate(timeout=30)
    finally:
        for p in kids:
            if _alive(p):
                os.kill(p, signal.SIGKILL)
