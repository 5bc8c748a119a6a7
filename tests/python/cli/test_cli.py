"""The ``swarmnav`` command line as a whole: its sub-commands, ``python -m swarmnav``, and
Ctrl-C (exit 130) and SIGTERM (exit 143) during ``swarmnav run``, the partial run written."""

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
from support.long_run import LONG_RUN, LONG_RUN_RECORD_EVERY, LONG_RUN_STEPS
from support.processes import cpu_seconds, wait_for
from support.terminal import TerminalRun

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


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_ctrl_c_or_sigterm_during_swarmnav_run_writes_the_partial_run(tmp_path, sig, code):
    """SIGINT (Ctrl-C; exit 130) or SIGTERM (a supervisor's stop, the same path; exit 143 = 128 +
    15) once the run is stepping (its progress bar, on a pseudo-terminal, shows steps done),
    then the stop is measured from the signal in CPU time, which a loaded host does not stretch:
    the engine stops within 50 ms, so what remains is saving the partial run and exiting (1.1-1.3
    CPU-s on a quiet host; 1.5 was too tight and failed once in a full suite run). A run that went
    on stepping for a second after the signal would use two more CPU seconds (two threads) and
    pass 3; the wall clock only guards against a hang (30 s)."""
    scenario = tmp_path / "long.yaml"
    scenario.write_text(LONG_RUN)
    out = tmp_path / "out"
    term = TerminalRun([sys.executable, "-m", "swarmnav", "run", str(scenario), "--out", str(out), "--threads", "2",
                        "--no-plot"], tmp_path / "stdout")
    try:
        wait_for(lambda: term.steps_shown(LONG_RUN_STEPS) > 0 or term.proc.poll() is not None, 120,
                 "the progress bar to show steps done")
        assert term.proc.poll() is None, "the run ended before it could be interrupted:\n" + term.text()
        at_signal = cpu_seconds(term.proc.pid)
        steps_before = term.steps_shown(LONG_RUN_STEPS)
        term.proc.send_signal(sig)
        exit_code, cpu = term.finish(timeout=30)
    finally:
        if term.proc.returncode is None:
            term.proc.kill()
            term.proc.wait()
    stderr = term.text()
    after = cpu - at_signal
    assert exit_code == code, stderr
    name = signal.Signals(sig).name
    assert after < 3.0, f"{after:.2f} CPU seconds from {name} to exit (a run that went on stepping?)"
    assert "Traceback" not in stderr
    assert "interrupted: partial run written to" in stderr
    assert stderr.rstrip().endswith("swarmnav: interrupted")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["interrupted"] is True
    assert steps_before <= metrics["steps"] < LONG_RUN_STEPS  # stopped after what the bar showed, before the end
    assert metrics["success"] is False and metrics["robots"] == 100
    with np.load(out / "trajectory.npz") as z:
        positions, times = z["positions"], z["times"]
    every = LONG_RUN_RECORD_EVERY
    assert positions.shape == (metrics["steps"] // every + 1, 100, 2)
    assert np.isfinite(positions).all()
    assert times[-1] == pytest.approx((metrics["steps"] // every) * every * 0.03)
    run = swarmnav.load_run(out)  # a complete, readable run directory
    assert run.metrics == metrics
    leftovers = [p.name for p in out.iterdir() if p.name.startswith(".")]
    assert leftovers == [], "temporary files left behind"
