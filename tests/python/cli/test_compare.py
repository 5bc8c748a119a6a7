"""``swarmnav compare``: the leaderboard's plan, its table and the doc block it rewrites."""
import csv
import json
import shutil
from pathlib import Path

import pytest

from swarmnav import cli
from swarmnav.sweeps import compare as board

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
