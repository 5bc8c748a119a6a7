"""Sweeps: spec validation, the plan, run statuses, the journal, interrupt and resume, the
local process pool, the summary, the CLI and the study. Small sweeps on open-field."""
from __future__ import annotations

import importlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pd = pytest.importorskip("pandas", reason="sweeps need pandas (pip install '.[sweep]')")
pytest.importorskip("pyarrow", reason="sweeps need pyarrow (pip install '.[sweep]')")

import swarmnav  # noqa: E402
from swarmnav.scenario import load_scenario, parse_scenario  # noqa: E402
from swarmnav.sweeps import (  # noqa: E402
    JOURNAL, RESULT_COLUMNS, SweepError, SweepInterrupted, load_spec, parse_spec, plan, read_journal,
    run_sweep, run_task, summarize, sweep, wilson_interval,
)

sweep_module = importlib.import_module("swarmnav.sweeps.task")
from swarmnav.sweeps.plan import yaml_text  # noqa: E402
REPO = Path(__file__).resolve().parents[3]
SCENARIOS = REPO / "scenarios"
OPEN = str(SCENARIOS / "open-field.yaml")
# Runs that arrive (success) in about 16 s of simulated time, a few ms of engine time.
FAST = {"world.duration": 30}
TIMING = ["wall_time", "task_time"]


def spec_doc(**extra) -> dict:
    doc = {"scenarios": [OPEN], "seeds": 2, "overrides": dict(FAST)}
    doc.update(extra)
    return doc


def env() -> dict:
    e = dict(os.environ, MPLBACKEND="Agg")
    e.pop("PYTHONWARNINGS", None)
    return e


def cli(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "swarmnav", *args], cwd=cwd, env=env(), capture_output=True,
                          text=True, timeout=timeout)


def journal_lines(out: Path) -> list:
    path = out / JOURNAL
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()] if path.is_file() else []


def comparable(df):
    return df.drop(columns=TIMING).reset_index(drop=True)


# --- the spec ---------------------------------------------------------------------------------


def test_spec_defaults_and_key_normalisation():
    spec = parse_spec(spec_doc(seeds=3, grid={"groups[0].count": [4, 9]}))
    assert spec.seeds == (0, 1, 2)
    assert list(spec.variants) == ["default"] and spec.variants["default"] == {}
    assert list(spec.grid) == ["groups.0.count"]
    assert [s.name for s in spec.scenarios] == ["open-field"]
    assert parse_spec(spec_doc(seeds=[7, 3])).seeds == (7, 3)


@pytest.mark.parametrize("change, where, reason", [
    ({"scenarios": None}, "scenarios", "must be a list of scenario files"),
    ({"scenarios": []}, "scenarios", "must be a list"),
    ({"seed": 3}, "seed", "did you mean 'seeds'"),
    ({"seeds": 0}, "seeds", "at least 1"),
    ({"seeds": True}, "seeds", "a count"),
    ({"seeds": "1e3"}, "seeds", "write 1000"),
    ({"seeds": [1, 1]}, "seeds", "given twice: 1"),
    ({"seeds": [0, -2]}, "seeds[1]", "integer >= 0"),
    ({"seeds": []}, "seeds", "at least one seed"),
    ({"grid": {"controller.d_formation": 3.5}}, "grid.controller.d_formation", "non-empty list"),
    ({"grid": {"controller.d_formation": []}}, "grid.controller.d_formation", "non-empty list"),
    ({"grid": {"controller.d_formation": [3, 3]}}, "grid.controller.d_formation", "given twice"),
    ({"grid": {"world.seed": [1, 2]}}, "grid.world.seed", "comes from the spec's seeds"),
    ({"grid": {"status": [1]}}, "grid.status", "column of the results table"),
    ({"grid": {"controller..d": [1]}}, "grid.controller..d", "not a key path"),
    ({"grid": {"groups.*.count": [1]}}, "grid.groups.*.count", "not in grid keys"),
    ({"grid": [1, 2]}, "grid", "must be a mapping"),
    ({"overrides": ["world.dt=0.1"]}, "overrides", "must be a mapping"),
    ({"overrides": {"world.seed": 3}}, "overrides.world.seed", "comes from the spec's seeds"),
    ({"variants": {}}, "variants", "must be a mapping"),
    ({"variants": {"a b": {}}}, "variants.a b", "letters, digits"),
    ({"variants": {"v": {"robot.rays": 8}}, "grid": {"robot.rays": [16]}}, "variants.v.robot.rays", "also a grid key"),
    ({"overrides": {"robot.rays": 8}, "grid": {"robot.rays": [16]}}, "overrides.robot.rays", "also a grid key"),
    ({"scenarios": ["no/such/file.yaml"]}, "scenarios[0]", "no such scenario file"),
    ({"scenarios": ["no/such/*.yaml"]}, "scenarios[0]", "matches no file"),
    ({"scenarios": [str(SCENARIOS / "paper-*.yaml"), "no/such.yaml"]}, "scenarios[1]", "no such scenario file"),
    ({"name": 3}, "name", "must be text"),
])
def test_spec_errors_name_the_key(change, where, reason):
    doc = spec_doc()
    doc.update(change)
    with pytest.raises(SweepError) as info:
        parse_spec(doc, source="s.yaml")
    message = str(info.value)
    assert message.startswith(f"s.yaml: {where}: "), message
    assert reason in message


def test_spec_requires_scenarios_and_seeds():
    with pytest.raises(SweepError, match=r"s.yaml: seeds: is required"):
        parse_spec({"scenarios": [OPEN]}, source="s.yaml")
    with pytest.raises(SweepError, match=r"s.yaml: scenarios: is required"):
        parse_spec({"seeds": 2}, source="s.yaml")
    with pytest.raises(SweepError, match="a sweep spec is a mapping"):
        parse_spec([OPEN], source="s.yaml")


def test_spec_file_paths_relative_to_the_spec(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.yaml").write_text((SCENARIOS / "open-field.yaml").read_text())
    (tmp_path / "sweep.yaml").write_text("scenarios: [sub/*.yaml]\nseeds: 1\n")
    spec = load_spec(tmp_path / "sweep.yaml")
    assert [s.source for s in spec.scenarios] == [os.path.join("sub", "a.yaml")]
    (tmp_path / "dup.yaml").write_text("scenarios: [sub/a.yaml, sub/a.yaml, sub/*.yaml]\nseeds: 1\n"
                                       "exclude: [nothing.yaml]\n")
    assert len(load_spec(tmp_path / "dup.yaml").scenarios) == 1  # the same file once
    (tmp_path / "bad.yaml").write_text("scenarios: [sub/a.yaml]\nseeds: 1\nseeds: 2\n")
    with pytest.raises(SweepError, match="given twice"):
        load_spec(tmp_path / "bad.yaml")


def test_spec_rejects_two_files_with_one_name_and_broken_scenarios(tmp_path):
    text = (SCENARIOS / "open-field.yaml").read_text()
    (tmp_path / "a.yaml").write_text(text)
    (tmp_path / "b.yaml").write_text(text)
    with pytest.raises(SweepError, match="both named 'open-field'"):
        parse_spec({"scenarios": ["a.yaml", "b.yaml"], "seeds": 1}, base=tmp_path)
    (tmp_path / "c.yaml").write_text(text.replace("count: 9", "count: -1"))
    with pytest.raises(SweepError, match=r"scenarios\[0\]: the scenario does not load: .*count"):
        parse_spec({"scenarios": ["c.yaml"], "seeds": 1}, base=tmp_path)


def test_exclude_drops_files(tmp_path):
    for name in ("a", "b"):
        (tmp_path / f"{name}.yaml").write_text((SCENARIOS / "open-field.yaml").read_text()
                                               .replace("name: open-field", f"name: {name}"))
    spec = parse_spec({"scenarios": ["*.yaml"], "exclude": ["b.yaml"], "seeds": 1}, base=tmp_path)
    assert [s.name for s in spec.scenarios] == ["a"]
    with pytest.raises(SweepError, match="no scenario left"):
        parse_spec({"scenarios": ["*.yaml"], "exclude": ["*.yaml"], "seeds": 1}, base=tmp_path)


# --- the plan ---------------------------------------------------------------------------------


TWO_GROUPS = {
    "name": "two", "world": {"duration": 5},
    "groups": [{"name": "a", "count": 2, "target": [10, 0], "start": {"positions": [[0, 0], [0, 2]]}},
               {"name": "b", "count": 2, "target": [-10, 0], "start": {"positions": [[4, 0], [4, 2]]}}],
}


def test_plan_order_keys_and_precedence(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(json.dumps(TWO_GROUPS))
    spec = parse_spec({
        "scenarios": [str(path), OPEN], "seeds": [5, 6],
        "overrides": {"groups.*.start.jitter": 0.2, "controller.c1": 0.1},
        "variants": {"base": {}, "pf": {"controller.kind": "potential_field", "controller.c1": 0.7}},
        "grid": {"controller.d_formation": [3.0, 4.0]},
    })
    runs = plan(spec)
    assert len(runs) == 2 * 2 * 2 * 2
    assert len({r.key for r in runs}) == len(runs)
    assert [(r.labels["scenario"], r.labels["variant"], r.labels["controller.d_formation"], r.labels["seed"])
            for r in runs[:5]] == [("two", "base", 3.0, 5), ("two", "base", 3.0, 6), ("two", "base", 4.0, 5),
                                   ("two", "base", 4.0, 6), ("two", "pf", 3.0, 5)]
    first = runs[4].task["overrides"]
    assert first[:2] == ["groups.0.start.jitter=0.2", "groups.1.start.jitter=0.2"]  # '*' per scenario
    assert first[-1] == "world.seed=5"
    scenario = parse_scenario(runs[4].task["doc"], source="two", overrides=first)
    assert scenario.controller["c1"] == 0.7  # the variant beats the spec-wide overrides
    assert scenario.controller["kind"] == "potential_field" and scenario.controller["d_formation"] == 3.0
    assert scenario.world.seed == 5 and scenario.groups[1].start.jitter == 0.2
    open_runs = [r for r in runs if r.labels["scenario"] == "open-field"]
    assert open_runs[0].task["overrides"][0] == "groups.0.start.jitter=0.2"


def test_star_needs_a_list():
    with pytest.raises(SweepError, match=r"overrides.world.\*.x: .*world is not a list"):
        plan(parse_spec(spec_doc(overrides={"world.*.x": 1})))


@pytest.mark.parametrize("value", [1e-05, 1.0e12, 3, True, False, "yes", "3", "1e3", None, [1, 2.5], {"a": [1]},
                                   "text: with colon", "é"])
def test_override_values_read_back_as_given(value):
    text = yaml_text(value)
    from swarmnav.scenario import apply_overrides

    assert apply_overrides({}, [f"x.y={text}"], "t")["x"]["y"] == value


def test_plan_is_the_same_whatever_the_spec_object():
    doc = spec_doc(grid={"controller.d_formation": [3.0, 4.0]})
    assert [r.key for r in plan(doc)] == [r.key for r in plan(parse_spec(doc))]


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

    monkeypatch.setattr(sweep_module, "run", diverge)
    out = run_task(task_for())
    assert (out["status"], out["success"], out["message"]) == ("diverged", False, "robot 3 at step 7: NaN force")

    def boom(*a, **k):
        return 1 / 0

    monkeypatch.setattr(sweep_module, "run", boom)
    out = run_task(task_for())
    assert out["status"] == "error" and out["message"].startswith("ZeroDivisionError: division by zero (at ")

    def recurse(*a, **k):
        raise RecursionError("deep")

    monkeypatch.setattr(sweep_module, "run", recurse)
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
    real = sweep_module.run

    def flaky(scenario, **kw):
        if scenario.world.seed == 1:
            raise RuntimeError("robot 0 at step 3: position is NaN")
        if scenario.world.seed == 2:
            raise KeyError("oops")
        return real(scenario, **kw)

    monkeypatch.setattr(sweep_module, "run", flaky)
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
    # Spawned and forkserver workers re-import the main script: from standard input they cannot.
    script = (f"import json\nfrom swarmnav.sweeps import sweep\n"
              f"sweep(json.loads({json.dumps(spec_doc())!r}), out={str(tmp_path / 'out')!r}, workers=2)\n")
    r = subprocess.run([sys.executable, "-"], input=script, env=env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "SweepAborted: cannot start worker processes" in r.stderr
    assert "standard input" in r.stderr
    assert journal_lines(tmp_path / "out") == []  # no run was recorded as an error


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


# --- the command line -------------------------------------------------------------------------


def write_spec(path: Path, doc: dict) -> Path:
    path.write_text(json.dumps(doc))  # JSON is YAML
    return path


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


# --- the study --------------------------------------------------------------------------------


def test_study_writes_table_chart_and_docs_block(tmp_path):
    study = {"name": "mini", "scenarios": [OPEN], "seeds": 5, "overrides": {**FAST, "groups.*.start.jitter": 0.3},
             "variants": {"full": {}, "potential_field": {"controller.kind": "potential_field"},
                          "no_priority": {"controller.use_priority": False}}}
    spec = write_spec(tmp_path / "mini.yaml", study)
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "experiments.md").write_text("# E\n\n<!-- study:mini:begin -->\nold\n<!-- study:mini:end -->\n\nkept\n")
    r = cli("study", "--spec", str(spec), "--seeds", "2", "--out", str(tmp_path / "out"), "--docs", str(docs),
            "--workers", "2")
    assert r.returncode == 0, r.stderr
    picture = docs / "study" / "mini.png"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 10_000
    page = (docs / "experiments.md").read_text()
    assert "old" not in page and page.endswith("<!-- study:mini:end -->\n\nkept\n")
    assert "| scenario | full | potential_field | no_priority |" in page
    assert "over 2 seeds per cell" in page and "| open-field | 100 % (34–100) |" in page
    assert (docs / "study" / "mini.md").read_text() in page
    assert len(pd.read_parquet(tmp_path / "out" / "results.parquet")) == 6


def test_the_paper_claims_study_spec():
    spec = load_spec(REPO / "studies" / "paper-claims.yaml")
    assert list(spec.variants) == ["full", "potential_field", "no_clustering", "no_perpendicular",
                                   "no_gyroscopic", "no_priority"]
    assert spec.seeds == tuple(range(50))
    names = [s.name for s in spec.scenarios]
    assert {"paper-wall", "paper-corridor", "paper-c-shape"} <= set(names) and "open-field" not in names
    runs = plan(spec)
    assert len(runs) == len(names) * 6 * 50
    for r in runs[::50]:  # one seed of every scenario x variant: the overrides all validate
        s = parse_scenario(r.task["doc"], source=r.task["source"], overrides=r.task["overrides"])
        assert all(g.start.jitter == 0.3 for g in s.groups)


def test_the_benchmark_spec():
    spec = load_spec(REPO / "studies" / "benchmark-paper.yaml")
    assert [s.name for s in spec.scenarios] == ["paper-c-shape", "paper-corridor", "paper-wall"]
    assert len(plan(spec)) == 300
