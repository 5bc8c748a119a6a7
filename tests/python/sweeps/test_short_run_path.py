"""A sweep run whose last override is its seed takes the short way (swarmnav.sweeps.task.metrics_of):
one engine world a run, the loader's start check left to it. The rows must be what
run(parse_scenario(...)) gives, and a bad run's message the loader's own."""
from __future__ import annotations

import glob
import os

import pytest

from swarmnav import _core, run
from swarmnav.scenario import ScenarioError, load_scenario, parse_scenario
from swarmnav.sweeps import task as task_module
from swarmnav.sweeps.task import run_task
from support.scenario_documents import edited

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
PAPER = sorted(glob.glob(os.path.join(ROOT, "scenarios", "paper-*.yaml")))


def task_for(doc, overrides, seed, source="s.yaml"):
    return {"key": str(seed), "source": source, "doc": doc, "overrides": [*overrides, f"world.seed={seed}"]}


def long_way(task) -> dict:
    return run(parse_scenario(task["doc"], source=task["source"], overrides=task["overrides"]),
               threads=1, progress=False).metrics


def row_of(m: dict) -> dict:
    return {"success": m["success"], "arrived": m["arrived"], "robots": m["robots"],
            "collisions_robot_robot": m["collisions"]["robot_robot"],
            "collisions_robot_obstacle": m["collisions"]["robot_obstacle"],
            "time_to_goal_mean": m["time_to_goal"]["mean"], "time_to_goal_max": m["time_to_goal"]["max"],
            "min_clearance_robot_robot": m["min_clearance"]["robot_robot"],
            "min_clearance_robot_obstacle": m["min_clearance"]["robot_obstacle"],
            "steps": m["steps"], "sim_time": m["sim_time"]}


@pytest.mark.parametrize("path", PAPER, ids=os.path.basename)
def test_the_short_way_gives_the_long_way_rows(path):
    task_module._prepared.clear()
    doc = load_scenario(path).to_dict()
    jitter = [f"groups.{g}.start.jitter=0.3" for g in range(len(doc["groups"]))]
    for seed in (0, 1, 13):
        task = task_for(doc, jitter, seed, source=path)
        got = run_task(task)
        assert got["status"] == "ok", got["message"]
        assert {k: got[k] for k in row_of(long_way(task))} == row_of(long_way(task))


def test_the_short_way_builds_one_world_a_run(monkeypatch):
    task_module._prepared.clear()
    built = []

    class Counted(_core.World):
        def __init__(self, *a, **k):
            built.append(1)
            super().__init__(*a, **k)

    monkeypatch.setattr(_core, "World", Counted)
    doc = edited({("world", "duration"): 3})
    run_task(task_for(doc, [], 0))  # prepares: the settings' check world, the run's
    built.clear()
    for seed in (1, 2, 3):
        assert run_task(task_for(doc, [], seed))["status"] == "ok"
    assert len(built) == 3  # the loader's start check would build a second world a run


OVERLAP = {("groups", 0, "count"): 2, ("groups", 0, "start"): {"positions": [[0, 0], [0.3, 0]]}}
IN_WALL = {("obstacles",): [{"circle": {"center": [0, 0], "radius": 1.0}}]}
TINY_MEMORY = {("world", "max_memory_bytes"): 1000}


@pytest.mark.parametrize("edits", [OVERLAP, IN_WALL, TINY_MEMORY, {**OVERLAP, **TINY_MEMORY}],
                         ids=["robots-overlap", "robot-in-obstacle", "memory", "overlap-and-memory"])
def test_a_bad_start_reads_as_the_loader_words_it(edits):
    task_module._prepared.clear()
    doc = edited(edits)
    for seed in (0, 1):
        task = task_for(doc, [], seed)
        with pytest.raises(ScenarioError) as parsed:
            parse_scenario(doc, source="s.yaml", overrides=task["overrides"])
        got = run_task(task)
        assert (got["status"], got["message"]) == ("invalid", str(parsed.value))
    if edits.keys() >= OVERLAP.keys():  # the start check comes first, before the memory estimate
        assert "overlaps" in got["message"]
