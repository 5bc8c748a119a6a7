"""The ``swarmnav`` command line as a whole: its sub-commands, ``python -m swarmnav``, and
Ctrl-C during ``swarmnav run`` (exit 130, the partial run written)."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav import cli
from support.long_run import LONG_RUN, LONG_RUN_STEPS, _default_sigint

#: The sub-commands the README documents, in the order ``swarmnav --help`` lists them.
COMMANDS = ["validate", "run", "demo", "params", "plot", "animate", "replay", "report", "sweep", "study", "tune", "compare"]


def test_every_sub_command_is_registered_in_order():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert list(sub.choices) == COMMANDS
    for name, p in sub.choices.items():
        assert callable(p.get_default("func")), name


def test_python_dash_m_and_help_list_the_commands():
    proc = subprocess.run([sys.executable, "-m", "swarmnav", "--help"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    # Each command starts a line indented by four spaces (wrapped help text is indented more).
    listed = [line.split()[0] for line in proc.stdout.splitlines() if re.match(r"    \S", line)]
    assert listed == COMMANDS, proc.stdout


def test_params_lists_the_engine_table(capsys):
    assert cli.main(["params", "--json"]) == cli.EXIT_OK
    listed = json.loads(capsys.readouterr().out)
    assert [p["name"] for p in listed] == [p["name"] for p in swarmnav._core.controller_parameters("paper")]


def _wait_for_cpu(pid: int, seconds: float, timeout: float) -> None:
    """Until the process has used ``seconds`` of CPU time (the run is stepping: starting
    Python and building the world take a fraction of that), or timeout. CPU time, not a
    thread count or the wall clock: numpy's own threads appear at import, and a loaded
    host stretches the start-up."""
    tick = os.sysconf("SC_CLK_TCK")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except FileNotFoundError:
            return
        if (int(fields[11]) + int(fields[12])) / tick >= seconds:  # utime + stime
            return
        time.sleep(0.05)


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_ctrl_c_during_swarmnav_run_writes_the_partial_run_and_exits_130(tmp_path):
    scenario = tmp_path / "long.yaml"
    scenario.write_text(LONG_RUN)
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "swarmnav", "run", str(scenario), "--out", str(out), "--threads", "2", "--no-plot"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint,
    )
    try:
        _wait_for_cpu(proc.pid, 2.0, timeout=60)  # the run is stepping
        assert proc.poll() is None, "the run ended before it could be interrupted"
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=30)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert took < 5.0, f"took {took:.1f} s to stop after SIGINT"
    assert "Traceback" not in stderr
    assert "interrupted: partial run written to" in stderr
    assert stderr.rstrip().endswith("swarmnav: interrupted")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["interrupted"] is True
    assert 0 < metrics["steps"] < LONG_RUN_STEPS
    assert metrics["success"] is False and metrics["robots"] == 100
    with np.load(out / "trajectory.npz") as z:
        positions, times = z["positions"], z["times"]
    assert positions.shape == (metrics["steps"] // 10 + 1, 100, 2)
    assert np.isfinite(positions).all()
    assert times[-1] == pytest.approx((metrics["steps"] // 10) * 10 * 0.03)
    run = swarmnav.load_run(out)  # a complete, readable run directory
    assert run.metrics == metrics
    leftovers = [p.name for p in out.iterdir() if p.name.startswith(".")]
    assert leftovers == [], "temporary files left behind"
