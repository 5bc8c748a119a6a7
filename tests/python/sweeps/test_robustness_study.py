"""The robustness study's plumbing: the file is checked, the plan shares the "none" level, the
summary is a Wilson interval of the right counts, and the report lands between its markers."""
from __future__ import annotations

from pathlib import Path

import pytest

from swarmnav.scenario import ScenarioError
from swarmnav.sweeps import robustness as rb
from swarmnav.sweeps.tables import wilson_interval

STUDY = Path(__file__).resolve().parents[3] / "studies" / "robustness.yaml"


def test_the_study_file_covers_what_the_issue_asks():
    spec = rb.load_study(STUDY)
    assert {"paper", "potential_field", "target_only"} <= set(spec.controllers)
    assert set(spec.kinematics) == {"holonomic", "unicycle"}
    assert len(spec.trap_families) >= 2 and len(spec.scenarios) == 3
    assert all(len(k.levels) >= 5 for k in spec.noise)
    # Every noise kind's key is a real scenario key at every level.
    from swarmnav import load_scenario

    for kind in spec.noise:
        for level in kind.levels:
            load_scenario(spec.scenarios[0], [f"{kind.key}={level}"])


@pytest.mark.parametrize("scenario", ["paper-corridor", "trap-u", "trap-room"])
def test_each_task_sets_its_noise_kinematics_and_controller(scenario):
    # A trap comes fully resolved (its groups carry every robot key): the task must still reach them.
    spec = rb.load_study(STUDY)
    t = dict(scenario=scenario, controller="potential_field", kinematics="unicycle", seed=3, kind="latency",
             level=10)
    s = rb.task_scenario(spec, t)
    assert s.controller["kind"] == "potential_field" and s.world.seed == 3
    assert all(g.kinematics == "unicycle" and g.sensing.latency_steps == 10 for g in s.groups)
    base = rb.task_scenario(spec, t | {"kind": "none", "level": None, "kinematics": "holonomic"})
    assert all(g.kinematics == "holonomic" and g.sensing.latency_steps == 0 for g in base.groups)


def test_plan_runs_the_none_level_once_per_seed():
    spec = rb.load_study(STUDY)
    tasks = rb.plan(spec, 2)
    per_seed = len(rb.scenario_names(spec)) * len(spec.controllers) * len(spec.kinematics)
    levels = sum(len(k.levels) - 1 for k in spec.noise)
    assert len(tasks) == 2 * per_seed * (1 + levels)
    assert len({rb.task_key(t) for t in tasks}) == len(tasks)
    assert [t["seed"] for t in tasks] == sorted(t["seed"] for t in tasks)  # seed by seed


def test_summary_pools_the_none_level_into_every_kind():
    spec = rb.StudySpec(name="x", seeds=3, scenarios=("a.yaml",), trap_families=(), overrides={},
                        controllers=("paper",), kinematics=("holonomic",),
                        noise=(rb.NoiseKind("n1", "sensing.ray_noise", (0, 0.1)),
                               rb.NoiseKind("n2", "sensing.ray_dropout", (0, 0.5))))
    rows = [dict(scenario="a", controller="paper", kinematics="holonomic", seed=s, kind="none", level=None,
                 success=s != 2, collisions=0) for s in range(3)]
    rows += [dict(scenario="a", controller="paper", kinematics="holonomic", seed=s, kind="n2", level=0.5,
                  success=s == 0, collisions=1) for s in range(3)]
    summary = rb.summarise(spec, rows)
    cell = {(c["kind"], c["level"], c["scenario"]): c for c in summary}
    for kind in ("n1", "n2"):
        none = cell[(kind, 0, "all")]
        assert (none["successes"], none["runs"]) == (2, 3)
        assert (none["low"], none["high"]) == pytest.approx(wilson_interval(2, 3))
    bad = cell[("n2", 0.5, "a")]
    assert (bad["successes"], bad["runs"], bad["collisions"]) == (1, 3, 3)
    assert ("n1", 0.1, "all") not in cell  # never run


def test_report_replaces_only_its_block(tmp_path):
    spec = rb.StudySpec(name="x", seeds=1, scenarios=("a.yaml",), trap_families=(), overrides={},
                        controllers=("paper",), kinematics=("holonomic", "unicycle"),
                        noise=(rb.NoiseKind("n1", "sensing.ray_noise", (0, 0.1), "m"),))
    rows = [dict(scenario="a", controller="paper", kinematics=k, seed=0, kind=kind, level=lv, success=True,
                 collisions=0) for k in ("holonomic", "unicycle") for kind, lv in (("none", None), ("n1", 0.1))]
    doc = tmp_path / "robustness-study.md"
    doc.write_text(f"# Title\n\nreading stays\n\n{rb.BEGIN}\nold\n{rb.END}\n\ntail stays\n")
    written = rb.write_report(spec, rows, tmp_path, 1, "s.yaml")
    text = doc.read_text()
    assert "reading stays" in text and "tail stays" in text and "old" not in text
    assert "![n1](images/robustness/n1.png)" in text
    assert "| 0.1 | 100 % (" in text
    assert (tmp_path / "images" / "robustness" / "n1.png").stat().st_size > 1000
    assert doc in written


@pytest.mark.parametrize("text, path", [
    ("seeds: 3\n", "<top>"),
    ("noise: {a: {key: sensing.ray_noise, levels: [0]}}\n", "noise.a.levels"),
    ("noise: {a: {key: sensing.ray_noise, levels: [0, 1]}}\ntrap_families: [blob]\n", "trap_families[0]"),
    ("noise: {a: {key: sensing.ray_noise, levels: [0, 1]}}\nseed: 3\n", "seed"),
])
def test_bad_study_files_name_the_key(tmp_path, text, path):
    f = tmp_path / "s.yaml"
    f.write_text(text)
    with pytest.raises(ScenarioError) as e:
        rb.load_study(f)
    if path != "<top>":
        assert f": {path}: " in str(e.value)


def test_complete_seeds_counts_only_seeds_with_every_run():
    spec = rb.StudySpec(name="x", seeds=3, scenarios=("a.yaml",), trap_families=(), overrides={},
                        controllers=("paper",), kinematics=("holonomic",),
                        noise=(rb.NoiseKind("n1", "sensing.ray_noise", (0, 0.1, 0.2)),))
    tasks = rb.plan(spec, 3)
    keys = [rb.task_key(t) for t in tasks]
    assert len(keys) == 9
    assert rb.complete_seeds(spec, keys, 3) == 3
    assert rb.complete_seeds(spec, keys[:5], 3) == 1   # seed 1 lacks a run
    assert rb.complete_seeds(spec, keys[3:], 3) == 0   # seed 0 lacks all


def _small_study(tmp_path) -> Path:
    f = tmp_path / "study.yaml"
    f.write_text(f"name: s\nscenarios: [{STUDY.parents[1] / 'scenarios' / 'paper-wall.yaml'}]\nseeds: 1\n"
                 "controllers: [paper]\nkinematics: [holonomic]\n"
                 "noise:\n  ray_noise: {key: sensing.ray_noise, levels: [0, 0.1]}\n")
    return f


def _rows(study: Path) -> list[str]:
    import json

    spec = rb.load_study(study)
    return [json.dumps(t | {"key": rb.task_key(t), "success": True, "arrived": 9, "robots": 9, "collisions": 0})
            for t in rb.plan(spec)]


def test_a_study_resumes_from_its_journal_and_drops_a_torn_last_line(tmp_path):
    study = _small_study(tmp_path)
    rows = _rows(study)
    assert len(rows) == 2  # the none level and 0.1, one seed
    out = tmp_path / "out"
    out.mkdir()
    journal = out / "rows.jsonl"
    journal.write_text("\n".join(rows) + '\n{"key": "to')
    done = rb.run_robustness(study, out, workers=1, docs=tmp_path / "docs", progress=False, report_only=True)
    assert done["runs"] == 2
    assert journal.read_text() == "\n".join(rows) + "\n"  # the torn tail cut away


@pytest.mark.parametrize("field, value, words", [
    ("success", "yes", "success: must be true or false"),
    ("collisions", 1.5, "collisions: must be an integer"),
    ("scenario", None, "scenario: must be text"),
    ("level", [1], "level: must be a number, text or null"),
])
def test_a_malformed_study_journal_row_is_one_line_naming_the_line(tmp_path, field, value, words):
    import json

    from swarmnav.sweeps.errors import SweepError

    study = _small_study(tmp_path)
    rows = _rows(study)
    bad = json.loads(rows[0]) | {field: value}
    out = tmp_path / "out"
    out.mkdir()
    (out / "rows.jsonl").write_text(json.dumps(bad) + "\n" + rows[1] + "\n")
    with pytest.raises(SweepError) as info:
        rb.run_robustness(study, out, workers=1, docs=tmp_path / "docs", progress=False, report_only=True)
    assert str(info.value).startswith(str(out / "rows.jsonl")) and "line 1: " in str(info.value)
    assert words in str(info.value)
