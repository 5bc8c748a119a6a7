"""swarmnav tune: spec validation, the cost (against hand-computed rows and against direct runs),
a small study end to end, resuming (more trials, an interrupted trial), and the CLI."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import optuna  # make test installs it (.ci/tune-deps.sh): missing, the tests fail

import swarmnav  # noqa: E402
from swarmnav import traps  # noqa: E402
from swarmnav.tuning import TuneError, parse_tune_spec, run_cost, trial_value, tune  # noqa: E402
from swarmnav.tuning.study import variant_name  # noqa: E402

REPO = Path(__file__).resolve().parents[3]


def small_doc(**extra) -> dict:
    """Two parameters, one small wedge trap to train on, another layout held out: seconds per trial."""
    doc = {"name": "t", "parameters": {"alpha_trapped": [0.5, 1.5], "perp_gain": {"low": 3.0, "high": 10.0}},
           "train": {"traps": {"families": ["v"], "layouts": [0]}, "seeds": 1},
           "held_out": {"traps": {"families": ["v"], "layouts": [1]}, "seeds": 1},
           "trials": 2, "batch": 2, "sampler_seed": 3}
    doc.update(extra)
    return doc


@pytest.mark.parametrize("change, where, words", [
    ({"parameters": {"alpha_trapd": [0.1, 0.5]}}, "parameters.alpha_trapd", "did you mean 'alpha_trapped'"),
    ({"parameters": {"alpha_trapped": [0.5, 0.1]}}, "parameters.alpha_trapped", "low must be below high"),
    ({"parameters": {"alpha_trapped": [0.2, 0.5]}}, "parameters.alpha_trapped", "must hold the default 1.0"),
    ({"parameters": {"alpha_trapped": [0.1, "x"]}}, "parameters.alpha_trapped", "two finite numbers"),
    ({"parameters": {"use_group": [0, 1]}}, "parameters.use_group", "is a bool"),
    ({"parameters": {"cluster_averaging": {"choices": ["plain", "nope"]}}}, "parameters.cluster_averaging",
     "choices must be among"),
    ({"held_out": {"traps": {"families": ["v"], "layouts": [0]}}}, "held_out", "also in train"),
    ({"train": {"traps": {"families": ["w"]}}}, "train.traps.families[0]", "not a trap family"),
    ({"train": {"seeds": 1}}, "train", "needs scenarios:, traps: or both"),
    ({"train": {"traps": {"families": ["v"]}, "overrides": {"controller.c1": 1}}}, "train.overrides",
     "belong in parameters"),
    ({"trails": 3}, "trails", "unknown key"),
    ({"batch": 0}, "batch", ">= 1"),
])
def test_bad_specs_name_the_key(change, where, words):
    with pytest.raises(TuneError) as info:
        parse_tune_spec(small_doc(**change), source="spec.yaml")
    text = str(info.value)
    assert text.startswith(f"spec.yaml: {where}: "), text
    assert words in text


def test_choices_and_files_parse():
    spec = parse_tune_spec(small_doc(parameters={"cluster_averaging": {"choices": ["plain", "weighted"]},
                                                 "use_gyroscopic": {"choices": [True, False]}},
                                     held_out={"scenarios": [str(REPO / "scenarios" / "open-field.yaml")]}))
    assert [p.choices for p in spec.parameters] == [("plain", "weighted"), (True, False)]
    assert spec.defaults == {"cluster_averaging": "plain", "use_gyroscopic": True}
    assert [e.name for e in spec.held_out.scenarios] == ["open-field"]


def test_cost_counts_failures_then_time():
    ok = {"status": "ok", "success": True, "time_to_goal_max": 30.0, "duration": 120.0}
    slow_fail = {"status": "ok", "success": False, "arrived": 5, "robots": 6, "duration": 120.0}
    assert run_cost(ok) == (False, 0.25)
    assert run_cost(slow_fail) == (True, 1.0)
    assert run_cost({"status": "diverged"}) == (True, 1.0)
    assert run_cost({"status": "invalid"}) is None
    # one failure (1) + mean time (0.25 + 1) / 2
    assert trial_value([ok, slow_fail]) == (1.625, None)
    # the fastest possible runs never beat one failure fewer
    fast_with_fail = [dict(ok, time_to_goal_max=0.0)] * 9 + [slow_fail]
    slow_all_ok = [dict(ok, time_to_goal_max=119.0)] * 10
    assert trial_value(slow_all_ok)[0] < trial_value(fast_with_fail)[0]
    value, why = trial_value([ok, {"status": "error", "scenario": "s", "seed": 2, "message": "boom"}])
    assert value is None and why == "s seed 2: error: boom"


def direct_cost(doc: dict, values: dict) -> float:
    """The trial cost from plain swarmnav.run calls (no sweep, no optuna)."""
    failed, times = 0, []
    for s_doc, seed in [(traps.document(f, layout), seed) for f in doc["families"] for layout in doc["layouts"]
                        for seed in range(doc["seeds"])]:
        over = [f"world.seed={seed}"] + [f"controller.{k}={v!r}" for k, v in values.items()]
        s = swarmnav.parse_scenario(s_doc, overrides=over)
        m = swarmnav.run(s, threads=1, progress=False).metrics
        if m["success"]:
            times.append(m["time_to_goal"]["max"] / s.world.duration)
        else:
            failed += 1
            times.append(1.0)
    return failed + sum(times) / len(times)


def test_small_study_end_to_end_and_resume(tmp_path):
    out = tmp_path / "tune"
    doc = small_doc()
    first = tune(doc, out, workers=0)
    trials = first.study.trials
    assert len(trials) == 2 and trials[0].user_attrs.get("defaults")
    assert trials[0].params == {"alpha_trapped": 1.0, "perp_gain": 6.0}
    # trial 0's cost is what plain runs of the defaults give
    spot = {"families": ["v"], "layouts": [0], "seeds": 1}
    assert trials[0].value == pytest.approx(direct_cost(spot, trials[0].params), abs=1e-12)
    assert trials[1].value == pytest.approx(direct_cost(spot, trials[1].params), abs=1e-12)
    assert first.best == min(trials, key=lambda t: t.value).params
    assert (out / "study.db").is_file()
    best = json.loads((out / "best.json").read_text())
    assert best["parameters"] == first.best and best["defaults_cost"] == trials[0].value
    report = (out / "report.md").read_text()
    assert "| alpha_trapped | 0.5 to 1.5 | 1 |" in report and "| trap-v | 1 |" in report
    assert len(first.held_out["before"]) == len(first.held_out["after"]) == 1

    # the same folder again without resume is refused; with resume and more trials it continues
    with pytest.raises(TuneError, match="--resume"):
        tune(doc, out, workers=0)
    rows_before = (out / "train" / "rows.jsonl").read_text().splitlines()
    more = tune(doc, out, workers=0, resume=True, trials=3)
    assert len(more.study.trials) == 3
    rows_after = (out / "train" / "rows.jsonl").read_text().splitlines()
    assert rows_after[:2] == rows_before and len(rows_after) == 3  # only the new trial ran
    # a changed search space does not silently continue the old study
    with pytest.raises(TuneError, match="other parameters"):
        tune(small_doc(parameters={"alpha_trapped": [0.5, 1.6]}), out, workers=0, resume=True)


def test_an_interrupted_trial_is_run_again_from_its_runs(tmp_path):
    out = tmp_path / "tune"
    doc = small_doc(trials=1)
    tune(doc, out, workers=0)
    # a session that asked for a trial and died before telling the result
    study = optuna.load_study(study_name="t", storage=f"sqlite:///{out / 'study.db'}")
    left = study.ask({"alpha_trapped": optuna.distributions.FloatDistribution(0.5, 1.5),
                      "perp_gain": optuna.distributions.FloatDistribution(3.0, 10.0)})
    params = dict(left.params)
    again = tune(doc, out, workers=0, resume=True, trials=2)
    states = [t.state.name for t in again.study.trials]
    assert states == ["COMPLETE", "FAIL", "COMPLETE"]
    assert again.study.trials[2].params == params
    assert again.study.trials[2].user_attrs["requeued_from"] == left.number
    assert again.study.trials[2].user_attrs["variant"] == variant_name(params)


def test_cli_tune_and_bad_spec(tmp_path):
    spec = tmp_path / "tune.yaml"
    import yaml

    spec.write_text(yaml.safe_dump(small_doc(trials=1)))
    env = dict(os.environ, MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, "-m", "swarmnav", "tune", str(spec), "--out", str(tmp_path / "o"),
                          "--workers", "0", "--quiet"], capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "best values: {\"alpha_trapped\": 1.0, \"perp_gain\": 6.0}" in run.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(small_doc(parameters={"alpha_trapped": [2, 3]})))
    run = subprocess.run([sys.executable, "-m", "swarmnav", "tune", str(bad), "--out", str(tmp_path / "b")],
                         capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [f"swarmnav: error: {bad}: parameters.alpha_trapped: "
                                               "the range must hold the default 1.0 (trial 0 runs the defaults)"]
