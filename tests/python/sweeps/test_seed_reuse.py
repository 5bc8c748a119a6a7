"""A sweep worker prepares a scenario's seed-independent part once and places the robots per
seed (swarmnav.sweeps.task.scenario_of): the Scenario and every error must be exactly what
parse_scenario gives with the seed override."""
from __future__ import annotations

import glob
import os

import numpy as np
import pytest

from swarmnav.scenario import ScenarioError, load_scenario, parse_scenario, prepare_scenario
from swarmnav.sweeps import task as task_module
from support.scenario_documents import base_doc, edited

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SHIPPED = sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.yaml")))
RANDOM_START = {"random": {"center": [0, 0], "size": [8, 8], "min_separation": 1.0}}


def same_scenario(a, b) -> None:
    assert a.to_dict() == b.to_dict()
    assert a.source == b.source
    assert a._doc == b._doc  # what model_copy(update=...) checks again
    ta, tb = a.robot_table(), b.robot_table()
    for field in ("position", "radius", "max_speed", "vision_radius", "rays", "group", "target", "goal_radius"):
        assert np.array_equal(getattr(ta, field), getattr(tb, field)), field


def doc_of(path: str) -> dict:
    return load_scenario(path).to_dict()


@pytest.mark.parametrize("path", SHIPPED, ids=os.path.basename)
def test_placing_a_prepared_scenario_is_parsing_it_with_the_seed(path):
    doc = doc_of(path)
    jitter = [f"groups.{g}.start.jitter=0.3" for g in range(len(doc["groups"]))]
    prepared = prepare_scenario(doc, source=path, overrides=jitter)
    starts = []
    for seed in (0, 1, 7, 2**40):
        placed = prepared.place(seed)
        same_scenario(placed, parse_scenario(doc, source=path, overrides=[*jitter, f"world.seed={seed}"]))
        starts.append(placed.robot_table().position)
    # The jittered starts depend on the seed: the placement really ran again for each seed.
    assert not np.array_equal(starts[0], starts[1])


def test_random_starts_are_placed_again_per_seed():
    doc = edited({("groups", 0, "start"): RANDOM_START})
    prepared = prepare_scenario(doc, overrides=["groups.0.count=12"])
    a, b = prepared.place(3), prepared.place(4)
    assert not np.array_equal(a.robot_table().position, b.robot_table().position)
    same_scenario(a, parse_scenario(doc, overrides=["groups.0.count=12", "world.seed=3"]))
    same_scenario(b, parse_scenario(doc, overrides=["groups.0.count=12", "world.seed=4"]))
    # Placing does not change the prepared scenario: seed 3 again gives seed 3's starts.
    assert np.array_equal(prepared.place(3).robot_table().position, a.robot_table().position)


def test_a_placement_error_is_the_parse_error():
    doc = edited({("groups", 0, "count"): 40})
    crowded = "groups.0.start={random: {center: [0, 0], size: [2, 2], min_separation: 1.0}}"
    with pytest.raises(ScenarioError) as parsed:
        parse_scenario(doc, source="s.yaml", overrides=[crowded, "world.seed=5"])
    with pytest.raises(ScenarioError) as placed:
        prepare_scenario(doc, source="s.yaml", overrides=[crowded]).place(5)
    assert str(placed.value) == str(parsed.value)
    assert "cannot place 40 robots" in str(parsed.value) and f"(set by override {crowded!r})" in str(parsed.value)


@pytest.mark.parametrize("seed", [-1, 2**63, 1.0, True])
def test_place_refuses_a_bad_seed(seed):
    with pytest.raises(ValueError, match="seed must be an integer"):
        prepare_scenario(base_doc()).place(seed)


def tasks(doc, overrides, seeds, source="s.yaml"):
    return [{"key": str(s), "source": source, "doc": doc, "overrides": [*overrides, f"world.seed={s}"]} for s in seeds]


def test_a_worker_prepares_each_document_once(monkeypatch):
    task_module._prepared.clear()
    calls = []
    real = task_module.prepare_scenario
    monkeypatch.setattr(task_module, "prepare_scenario", lambda *a, **k: calls.append(a) or real(*a, **k))
    doc = edited({("groups", 0, "start", "jitter"): 0.2})
    for task in tasks(doc, ["world.duration=5"], range(4)):
        same_scenario(task_module.scenario_of(task), parse_scenario(doc, source="s.yaml", overrides=task["overrides"]))
    assert len(calls) == 1
    # Other overrides, another document, another source: prepared anew, never a stale match.
    other = edited({("groups", 0, "count"): 4, ("groups", 0, "start", "grid", "columns"): 2})
    for task in (tasks(doc, ["world.duration=6"], [1]) + tasks(other, ["world.duration=5"], [1])
                 + tasks(doc, ["world.duration=5"], [1], source="t.yaml")):
        same_scenario(task_module.scenario_of(task), parse_scenario(task["doc"], source=task["source"],
                                                                    overrides=task["overrides"]))
    assert len(calls) == 4
    # 1 and 1.0 print differently: a document that differs only so is not the same document.
    as_float = edited({("groups", 0, "start", "jitter"): 0.2, ("world", "duration"): 60.0})
    as_int = edited({("groups", 0, "start", "jitter"): 0.2, ("world", "duration"): 60})
    for d in (as_int, as_float):
        task_module.scenario_of(tasks(d, [], [0])[0])
    assert len(calls) == 6


def test_a_worker_raises_the_parse_errors_unchanged():
    task_module._prepared.clear()
    crowded = edited({("groups", 0, "start"): {"random": {"center": [0, 0], "size": [2, 2], "min_separation": 1.0}}})
    bad_value = edited({("world", "dt"): -1})
    for doc, overrides in ((crowded, ["groups.0.count=40"]), (bad_value, []), (base_doc(), ["world.nope=1"])):
        for task in tasks(doc, overrides, [0, 1]):
            with pytest.raises(ScenarioError) as parsed:
                parse_scenario(doc, source="s.yaml", overrides=task["overrides"])
            with pytest.raises(ScenarioError) as got:
                task_module.scenario_of(task)
            assert str(got.value) == str(parsed.value)


def test_tasks_without_a_trailing_seed_are_parsed_as_they_are():
    task_module._prepared.clear()
    task = {"key": "k", "source": "s.yaml", "doc": base_doc(), "overrides": ["world.seed=2", "world.duration=5"]}
    same_scenario(task_module.scenario_of(task), parse_scenario(base_doc(), source="s.yaml", overrides=task["overrides"]))
    assert not task_module._prepared
