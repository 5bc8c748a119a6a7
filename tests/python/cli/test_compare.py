"""``swarmnav compare``: the leaderboard's plan, its table, the doc block it rewrites, and SIGTERM."""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from swarmnav import cli
from swarmnav.sweeps import compare as board
from support.processes import alive, descendants, wait_for
from support.tied import tied_popen

ROOT = Path(__file__).resolve().parents[3]


def test_plan_covers_every_kind_scenario_family_and_seed(tmp_path):
    for name in ("open-field", "paper-wall"):
        shutil.copy(ROOT / "scenarios" / f"{name}.yaml", tmp_path)
    tasks = board.plan(["paper", "orca"], tmp_path, 3, ["u", "room"])
    assert len(tasks) == 2 * (2 + 2) * 3
    assert ("orca", "paper", str(tmp_path / "paper-wall.yaml"), 2) in tasks
    assert ("paper", "own", str(tmp_path / "open-field.yaml"), 0) in tasks
    assert ("orca", "trap:room", "trap:room", 1) in tasks


def test_summary_counts_and_wilson_interval():
    runs = [{"kind": "orca", "set": "own", "scenario": "x", "seed": s, "success": s < 3,
             "collisions_robot_robot": 1 if s == 3 else 0, "collisions_robot_obstacle": 0,
             "time_all_arrived": 10.0 + s if s < 3 else None, "path_ratio": 1.1, "min_clearance": 0.2 - 0.1 * s,
             "error": ""} for s in range(4)]
    (row,) = board.summarize(runs, ["orca"], ["own"], {"orca": 1e5})
    assert (row["success"], row["runs"], row["runs_with_collisions"]) == (3, 4, 1)
    assert row["collisions_per_run"] == 0.25 and row["time_all_arrived"] == 11.0
    assert row["min_clearance"] == pytest.approx(-0.1)
    # Wilson 95 % for 3/4: (0.3006, 0.9544), by the formula.
    assert row["ci_low"] == pytest.approx(0.3006, abs=1e-4) and row["ci_high"] == pytest.approx(0.9544, abs=1e-4)


def test_compare_command_writes_the_table_the_figure_and_the_doc_block(tmp_path):
    scenarios = tmp_path / "scenarios"
    scenarios.mkdir()
    shutil.copy(ROOT / "scenarios" / "open-field.yaml", scenarios)
    doc = tmp_path / "docs" / "comparison.md"
    doc.parent.mkdir()
    doc.write_text("intro\n<!-- leaderboard:begin -->\nold\n<!-- leaderboard:end -->\nreading\n")
    out = tmp_path / "out"
    code = cli.main(["compare", "--seeds", "2", "--kinds", "potential_field,orca", "--traps", "",
                     "--scenario-dir", str(scenarios), "--out", str(out), "--doc", str(doc), "--quiet"])
    assert code == cli.EXIT_OK
    with (out / "runs.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4 and {r["kind"] for r in rows} == {"potential_field", "orca"}
    summary = json.loads((out / "leaderboard.json").read_text())["rows"]
    assert [(r["set"], r["kind"], r["runs"]) for r in summary] == [("own", "potential_field", 2), ("own", "orca", 2)]
    page = doc.read_text()
    assert page.startswith("intro\n<!-- leaderboard:begin -->\nProduced by `swarmnav compare") and "old" not in page
    assert page.endswith("<!-- leaderboard:end -->\nreading\n")
    assert "| own | orca |" in page and (doc.parent / "images" / "comparison.png").stat().st_size > 1000


def test_compare_refuses_unknown_kinds_and_families(capsys):
    assert cli.main(["compare", "--kinds", "orca,rvo"]) == cli.EXIT_INVALID
    assert "--kinds: unknown controller kind 'rvo'" in capsys.readouterr().err
    assert cli.main(["compare", "--traps", "u,labyrinth"]) == cli.EXIT_INVALID
    assert "--traps: unknown trap family 'labyrinth'" in capsys.readouterr().err


def test_sigterm_stops_compare_as_ctrl_c_does_exit_143_and_no_worker_left(tmp_path):
    """SIGTERM takes Ctrl-C's path: the runs in flight finish, the pool is shut down (no worker
    outlives the command) and the exit code is 128 + 15, after the one line Ctrl-C prints."""
    scenarios = tmp_path / "scenarios"
    scenarios.mkdir()
    shutil.copy(ROOT / "scenarios" / "paper-wall.yaml", scenarios)
    proc = tied_popen([sys.executable, "-m", "swarmnav", "compare", "--seeds", "400", "--kinds", "potential_field",
                       "--traps", "", "--scenario-dir", str(scenarios), "--workers", "2", "--out",
                       str(tmp_path / "out")], env=dict(os.environ, MPLBACKEND="Agg"), stdout=subprocess.PIPE,
                      stderr=subprocess.PIPE, text=True)
    workers: set = set()
    try:
        wait_for(lambda: len(descendants(proc.pid)) >= 2 or proc.poll() is not None, 120, "two workers")
        assert proc.poll() is None, "compare ended before it could be stopped"
        time.sleep(1.0)  # the workers are running
        workers = descendants(proc.pid)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
        # An orphaned worker would also hold the command's stderr open: look before reading it.
        wait_for(lambda: not any(alive(p) for p in workers), 10, "compare's workers to end")
    finally:
        if proc.poll() is None:
            proc.kill()
        for pid in workers:  # the test leaves nothing behind, whatever happened
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
        stderr = proc.communicate()[1]
    assert proc.returncode == 143, stderr
    assert stderr.strip().splitlines()[-1] == "swarmnav: interrupted" and "Traceback" not in stderr
