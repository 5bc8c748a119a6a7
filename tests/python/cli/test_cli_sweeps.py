"""``swarmnav sweep`` and ``swarmnav study`` on the command line: tables, one-line errors, Ctrl-C,
SIGTERM and resume."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

# Installed by the README's test command (pip install ".[test,sweep,dask]"): missing is a failure.
import pandas as pd

from support.processes import alive, descendants, wait_for
from support.sweep_specs import OPEN, SCENARIOS, cli, env, journal_lines, spec_doc, write_spec
from support.tied import tied_popen



# --- the command line -------------------------------------------------------------------------


def test_cli_sweep(tmp_path):
    spec = write_spec(tmp_path / "s.yaml", spec_doc(seeds=2, grid={"controller.d_formation": [3.5, 4.0]}))
    r = cli("sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert "| open-field | default | 3.5 " in r.stdout and "100 % (2/2)" in r.stdout
    assert "4 runs (4 run now, 0 from the journal)" in r.stdout
    assert "engine time " in r.stdout and "over 2 worker(s)" in r.stdout
    assert len(pd.read_csv(tmp_path / "out" / "results.csv")) == 4
    again = cli("sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2")
    assert again.returncode == 2 and "--resume" in again.stderr
    resumed = cli("sweep", str(spec), "--out", str(tmp_path / "out"), "--resume", "--quiet")
    assert resumed.returncode == 0 and "0 run now, 4 from the journal" in resumed.stdout


@pytest.mark.parametrize("doc, message", [
    ({"scenarios": [OPEN], "seeds": 2, "grid": {"controller.d_formation": 3}}, "grid.controller.d_formation: needs"),
    ({"scenarios": [OPEN], "seedz": 2}, "seedz: unknown key 'seedz'; did you mean 'seeds'?"),
])
def test_cli_bad_spec_is_one_line_exit_2(tmp_path, doc, message):
    spec = write_spec(tmp_path / "s.yaml", doc)
    r = cli("sweep", str(spec), "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and message in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_cli_usage_errors(tmp_path):
    spec = write_spec(tmp_path / "s.yaml", spec_doc())
    both = cli("sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "2", "--scheduler", "tcp://127.0.0.1:1")
    assert both.returncode == 2 and "not allowed with" in both.stderr
    neg = cli("sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "-1")
    assert neg.returncode == 2 and "must be >= 0" in neg.stderr
    missing = cli("sweep", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o"))
    assert missing.returncode == 2 and "cannot read the sweep spec" in missing.stderr
    noaddr = cli("sweep", str(spec), "--out", str(tmp_path / "o"), "--scheduler", "127.0.0.1:8786")
    assert noaddr.returncode == 2 and "tcp://HOST:PORT" in noaddr.stderr


def test_cli_ctrl_c_keeps_rows_and_resume_completes(tmp_path):
    # paper-wall with jittered starts: tens of ms a run, so the sweep is still going when we interrupt.
    doc = {"scenarios": [str(SCENARIOS / "paper-wall.yaml")], "seeds": 120,
           "overrides": {"groups.*.start.jitter": 0.3}}
    spec = write_spec(tmp_path / "s.yaml", doc)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "swarmnav", "sweep", str(spec), "--out", str(out),
                             "--workers", "2", "--quiet"], env=env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while len(journal_lines(out)) < 10 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert "--resume" in stderr
    rows = journal_lines(out)
    assert 10 <= len(rows) < 120
    table = pd.read_csv(out / "results.csv")
    assert len(table) == len(rows) and len({r["key"] for r in rows}) == len(rows)
    resumed = cli("sweep", str(spec), "--out", str(out), "--workers", "2", "--resume", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert f"({120 - len(rows)} run now, {len(rows)} from the journal)" in resumed.stdout
    rows = journal_lines(out)
    assert len(rows) == 120 and len({r["key"] for r in rows}) == 120
    final = pd.read_parquet(out / "results.parquet")
    assert final["seed"].tolist() == list(range(120)) and (final["status"] == "ok").all()


def test_cli_sigterm_stops_a_study_as_ctrl_c_does_and_exits_143(tmp_path):
    """SIGTERM (a supervisor stopping the job) takes Ctrl-C's path: the finished rows are kept and
    tabled, the --resume command is printed, the workers end with the study, and the exit code is
    128 + 15."""
    study = {"name": "mini", "scenarios": [str(SCENARIOS / "paper-wall.yaml")], "seeds": 120,
             "overrides": {"groups.*.start.jitter": 0.3}, "variants": {"full": {}}}
    spec = write_spec(tmp_path / "mini.yaml", study)
    out, docs = tmp_path / "out", tmp_path / "docs"
    docs.mkdir()
    proc = tied_popen([sys.executable, "-m", "swarmnav", "study", "--spec", str(spec), "--out", str(out),
                       "--docs", str(docs), "--workers", "2", "--quiet"], env=env(), stdout=subprocess.PIPE,
                      stderr=subprocess.PIPE, text=True)
    workers: set = set()
    try:
        wait_for(lambda: len(journal_lines(out)) >= 10 or proc.poll() is not None, 120, "ten rows in the journal")
        assert proc.poll() is None, "the study ended before it could be stopped"
        workers = descendants(proc.pid)
        assert len(workers) >= 2, workers
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 143, stderr
    assert "Traceback" not in stderr
    assert "--resume" in stderr and "interrupted:" in stderr
    rows = journal_lines(out)
    assert 10 <= len(rows) < 120
    assert len(pd.read_csv(out / "results.csv")) == len(rows)
    wait_for(lambda: not any(alive(p) for p in workers), 10, "the study's workers to end")
