"""Sweeps: run statuses, the local process pool, the journal, interrupt and resume, the summary.
Small sweeps on open-field."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

# Installed by the README's test command (pip install ".[test,sweep,dask]"): missing is a failure.
import pandas as pd
import pyarrow  # noqa: F401

import swarmnav
from swarmnav.scenario import load_scenario
from swarmnav.sweeps import (
    JOURNAL, RESULT_COLUMNS, SweepError, SweepInterrupted, read_journal, run_sweep, run_task, summarize, sweep,
    wilson_interval,
)
from swarmnav.sweeps import task as task_module
from support.sweep_specs import FAST, OPEN, SCENARIOS, comparable, env, journal_lines, spec_doc


# --- one run ----------------------------------------------------------------------------------


def task_for(overrides=(), seed=0) -> dict:
    doc = json.loads(json.dumps(load_scenario(OPEN).to_dict()))
    return {"key": "k", "source": OPEN, "doc": doc, "overrides": [*overrides, f"world.seed={seed}"]}


def test_run_task_ok_matches_a_plain_run():
    out = run_task(task_for(["world.duration=30"]))
    direct = swarmnav.run(load_scenario(OPEN, ["world.duration=30"]), threads=1, progress=False).metrics
    assert out["status"] == "ok" and out["message"] == ""
    assert (out["success"], out["arrived"], out["time_to_goal_max"]) == (direct["success"], direct["arrived"],
                                                                          direct["time_to_goal"]["max"])
    assert out["task_time"] >= out["wall_time"] > 0
    assert out["worker"].endswith(f":{os.getpid()}") and len(out["engine"]) == 12


def test_run_task_statuses(monkeypatch):
    bad = run_task(task_for(["robot.rays=0"]))
    assert bad["status"] == "invalid" and "robot.rays" in bad["message"]

    def diverge(*a, **k):
        raise RuntimeError("robot 3 at step 7: NaN force")

    def engine_raises(fake):  # both ways of a run: a seeded task's (run_metrics) and run()
        monkeypatch.setattr(task_module, "run", fake)
        monkeypatch.setattr(task_module, "run_metrics", fake)

    engine_raises(diverge)
    out = run_task(task_for())
    assert (out["status"], out["success"], out["message"]) == ("diverged", False, "robot 3 at step 7: NaN force")

    def boom(*a, **k):
        return 1 / 0

    engine_raises(boom)
    out = run_task(task_for())
    assert out["status"] == "error" and out["message"].startswith("ZeroDivisionError: division by zero (at ")

    def recurse(*a, **k):
        raise RecursionError("deep")

    engine_raises(recurse)
    assert run_task(task_for())["status"] == "error"  # a RuntimeError subclass is a bug, not divergence


# --- sweeps on the local pool -----------------------------------------------------------------


def test_sweep_writes_every_table(tmp_path):
    doc = spec_doc(seeds=3, grid={"controller.d_formation": [3.5, 4.0], "robot.rays": [16, 0]})
    df = sweep(doc, out=tmp_path, workers=2)
    assert len(df) == 3 * 4
    assert list(df.columns) == ["scenario", "variant", "controller.d_formation", "robot.rays", *RESULT_COLUMNS]
    assert df["status"].value_counts().to_dict() == {"ok": 6, "invalid": 6}
    invalid = df[df["status"] == "invalid"]
    assert (invalid["robot.rays"] == 0).all() and invalid["message"].str.contains("robot.rays").all()
    assert invalid["success"].isna().all() and invalid["arrived"].isna().all()
    ok = df[df["status"] == "ok"]
    assert ok["success"].all() and (ok["arrived"] == 9).all() and (ok["robots"] == 9).all()
    assert str(df["arrived"].dtype) == "Int64" and str(df["success"].dtype) == "boolean"
    # Plan order, not completion order.
    assert df[["controller.d_formation", "robot.rays", "seed"]].values.tolist()[:4] == [[3.5, 16, 0], [3.5, 16, 1],
                                                                                         [3.5, 16, 2], [3.5, 0, 0]]
    parquet = pd.read_parquet(tmp_path / "results.parquet")
    assert parquet.shape == df.shape and parquet["seed"].tolist() == df["seed"].tolist()
    csv = pd.read_csv(tmp_path / "results.csv")
    assert csv.shape == df.shape and csv["status"].tolist() == df["status"].tolist()
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert len(summary) == 4
    assert summary["success_rate"].tolist()[:2] == [1.0, pytest.approx(float("nan"), nan_ok=True)]
    md = (tmp_path / "summary.md").read_text()
    assert "100 % (3/3)" in md and "3 invalid" in md
    assert len(journal_lines(tmp_path)) == 12
    manifest = json.loads((tmp_path / "sweep.json").read_text())
    assert manifest["scenarios"]["open-field"]["sha256"]


def test_results_do_not_depend_on_the_workers(tmp_path):
    doc = spec_doc(seeds=4, overrides={**FAST, "groups.*.start.jitter": 0.3},
                   grid={"controller.d_formation": [3.0, 4.0]})
    serial = sweep(doc, out=tmp_path / "a", workers=0)
    pooled = sweep(doc, out=tmp_path / "b", workers=2)
    pd.testing.assert_frame_equal(comparable(serial), comparable(pooled))
    assert serial["time_to_goal_max"].nunique() > 1  # the seeds do change the runs


def test_bad_runs_do_not_stop_the_sweep(tmp_path, monkeypatch):
    real, real_metrics = task_module.run, task_module.run_metrics

    def trouble(scenario):
        if scenario.world.seed == 1:
            raise RuntimeError("robot 0 at step 3: position is NaN")
        if scenario.world.seed == 2:
            raise KeyError("oops")

    # Both ways of a run: run() and a seeded task's run_metrics(scenario, world, steps).
    monkeypatch.setattr(task_module, "run", lambda scenario, **kw: trouble(scenario) or real(scenario, **kw))
    monkeypatch.setattr(task_module, "run_metrics", lambda scenario, *a: trouble(scenario) or real_metrics(scenario, *a))
    df = sweep(spec_doc(seeds=4), out=tmp_path, workers=0)
    assert df["status"].tolist() == ["ok", "diverged", "error", "ok"]
    assert df.loc[2, "message"].startswith("KeyError: 'oops'")
    s = summarize(journal_lines(tmp_path))[0]
    assert (s["runs"], s["ok"], s["diverged"], s["error"], s["successes"]) == (4, 2, 1, 1, 2)
    assert s["success_rate"] == pytest.approx(2 / 3)  # diverged counts as a failure, error not at all


def crash_on_seed_1(task):
    """A run that takes its worker process down (as a Box2D assertion would)."""
    if task["overrides"][-1] == "world.seed=1":
        os._exit(3)
    return run_task(task)


def test_a_run_that_kills_its_worker_is_recorded_and_the_rest_go_on(tmp_path):
    outcome = run_sweep(spec_doc(seeds=6), tmp_path, workers=2, _fn=crash_on_seed_1)
    df = outcome.table
    assert len(df) == 6 and len(journal_lines(tmp_path)) == 6
    assert df.set_index("seed")["status"].to_dict() == {0: "ok", 1: "error", 2: "ok", 3: "ok", 4: "ok", 5: "ok"}
    assert "killed its worker process" in df.loc[df["seed"] == 1, "message"].item()


def test_workers_that_cannot_start_abort_the_sweep_without_blaming_runs(tmp_path):
    # With another thread running, the workers come from a forkserver, and forkserver workers
    # re-import the main script: from standard input they cannot.
    script = (f"import json, threading\nfrom swarmnav.sweeps import sweep\n"
              f"threading.Thread(target=threading.Event().wait, daemon=True).start()\n"
              f"sweep(json.loads({json.dumps(spec_doc())!r}), out={str(tmp_path / 'out')!r}, workers=2)\n")
    r = subprocess.run([sys.executable, "-"], input=script, env=env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "SweepAborted: cannot start worker processes" in r.stderr
    assert "standard input" in r.stderr
    assert journal_lines(tmp_path / "out") == []  # no run was recorded as an error


def test_a_single_threaded_script_from_standard_input_forks_its_workers(tmp_path):
    # Forked workers are copies of the sweep's process: they need not import the main script. The
    # progress bar's thread starts after them (with it first, they would come from a forkserver).
    script = (f"import json, os\nfrom swarmnav.sweeps import sweep\n"
              f"df = sweep(json.loads({json.dumps(spec_doc())!r}), out={str(tmp_path / 'out')!r}, workers=2, "
              f"progress=True)\n"
              f"print(sorted(df['status']), os.getpid())\n")
    r = subprocess.run([sys.executable, "-"], input=script, env=env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    statuses, pid = r.stdout.rsplit(" ", 1)
    assert statuses == "['ok', 'ok']"
    rows = journal_lines(tmp_path / "out")
    assert len(rows) == 2 and all(not row["worker"].endswith(f":{pid.strip()}") for row in rows)  # not in the parent


# --- journal, interrupt, resume ---------------------------------------------------------------


def interrupt_after(n):
    calls = {"n": 0}

    def fn(task):
        calls["n"] += 1
        if calls["n"] > n:
            raise KeyboardInterrupt
        return run_task(task)

    return fn


def test_interrupt_keeps_the_finished_rows_and_resume_runs_the_rest(tmp_path):
    doc = spec_doc(seeds=5, grid={"controller.d_formation": [3.5, 4.0]})
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(doc, tmp_path / "s", workers=0, _fn=interrupt_after(4))
    partial = info.value.outcome
    assert (partial.planned, len(partial.table), partial.interrupted) == (10, 4, True)
    assert len(journal_lines(tmp_path / "s")) == 4
    assert len(pd.read_parquet(tmp_path / "s" / "results.parquet")) == 4
    with pytest.raises(SweepError, match="already holds a sweep"):
        run_sweep(doc, tmp_path / "s", workers=0)
    done = run_sweep(doc, tmp_path / "s", workers=2, resume=True)
    assert (done.ran, done.reused, len(done.table)) == (6, 4, 10)
    keys = [r["key"] for r in journal_lines(tmp_path / "s")]
    assert len(keys) == len(set(keys)) == 10
    fresh = sweep(doc, out=tmp_path / "fresh", workers=0)
    pd.testing.assert_frame_equal(comparable(done.table), comparable(fresh))
    again = run_sweep(doc, tmp_path / "s", workers=2, resume=True)
    assert (again.ran, again.reused) == (0, 10)


def test_resume_after_a_torn_last_line(tmp_path):
    doc = spec_doc(seeds=3)
    sweep(doc, out=tmp_path, workers=0)
    path = tmp_path / JOURNAL
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:2]) + lines[2][: len(lines[2]) // 2])  # a crash mid-write
    assert len(read_journal(path)) == 2
    out = run_sweep(doc, tmp_path, workers=0, resume=True)
    assert (out.ran, out.reused, len(out.table)) == (1, 2, 3)
    assert [json.loads(x)["seed"] for x in path.read_text().splitlines()] == [0, 1, 2]


def test_a_complete_last_line_without_newline_is_kept(tmp_path):
    doc = spec_doc(seeds=2)
    sweep(doc, out=tmp_path, workers=0)
    path = tmp_path / JOURNAL
    path.write_text(path.read_text().rstrip("\n"))
    out = run_sweep(doc, tmp_path, workers=0, resume=True)
    assert (out.ran, out.reused) == (0, 2)
    assert path.read_text().endswith("\n")


def test_a_damaged_journal_line_in_the_middle_is_an_error(tmp_path):
    doc = spec_doc(seeds=3)
    sweep(doc, out=tmp_path, workers=0)
    path = tmp_path / JOURNAL
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(lines[0] + "{not json\n" + "".join(lines[1:]))
    with pytest.raises(SweepError, match="line 2 is not a journal row"):
        run_sweep(doc, tmp_path, workers=0, resume=True)


def test_resume_with_more_seeds_runs_only_the_new_ones(tmp_path):
    sweep(spec_doc(seeds=2), out=tmp_path, workers=0)
    out = run_sweep(spec_doc(seeds=4), tmp_path, workers=0, resume=True)
    assert (out.ran, out.reused, len(out.table)) == (2, 2, 4)
    fewer = run_sweep(spec_doc(seeds=[1]), tmp_path, workers=0, resume=True)
    assert (fewer.ran, fewer.stale, fewer.table["seed"].tolist()) == (0, 3, [1])


def test_resume_refuses_a_changed_scenario_file(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text((SCENARIOS / "open-field.yaml").read_text())
    doc = {"scenarios": [str(scenario)], "seeds": 1, "overrides": FAST}
    sweep(doc, out=tmp_path / "out", workers=0)
    scenario.write_text(scenario.read_text().replace("target: [20, 0]", "target: [21, 0]"))
    with pytest.raises(SweepError, match="changed since this sweep started"):
        run_sweep(doc, tmp_path / "out", workers=0, resume=True)


def test_resume_into_an_empty_folder_runs_everything(tmp_path):
    out = run_sweep(spec_doc(seeds=2), tmp_path / "new", workers=0, resume=True)
    assert (out.ran, out.reused) == (2, 0)


# --- the summary ------------------------------------------------------------------------------


@pytest.mark.parametrize("k, n, low, high", [
    (10, 10, 0.7225, 1.0), (0, 10, 0.0, 0.2775), (5, 10, 0.2366, 0.7634), (50, 50, 0.9287, 1.0), (1, 1, 0.2065, 1.0),
])
def test_wilson_interval(k, n, low, high):
    lo, hi = wilson_interval(k, n)
    assert (round(lo, 4), round(hi, 4)) == (low, high)


def test_wilson_interval_without_runs():
    assert wilson_interval(0, 0) == (None, None)


def test_summary_groups_and_time_to_goal():
    rows = [dict(scenario="a", variant="v", seed=i, status="ok", success=i < 3, time_to_goal_max=10.0 + i,
                 collisions_robot_robot=i == 3, collisions_robot_obstacle=0) for i in range(4)]
    rows.append(dict(scenario="a", variant="v", seed=9, status="invalid", success=None))
    rows.append(dict(scenario="b", variant="v", seed=0, status="invalid", success=None))
    a, b = summarize(rows)
    assert (a["runs"], a["ok"], a["invalid"], a["successes"], a["success_rate"]) == (5, 4, 1, 3, 0.75)
    assert a["mean_time_to_goal"] == pytest.approx(11.0) and a["collisions"] == 1
    assert (b["success_rate"], b["ci_low"], b["mean_time_to_goal"]) == (None, None, None)
