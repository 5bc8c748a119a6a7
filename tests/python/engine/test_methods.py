"""The comparison methods (orca, social_force, bug2, potential_field) in the engine.

ORCA is checked against RVO2's own figures on antipodal circle swaps (tests/anchors/rvo2-circle.json,
measured with snape/RVO2 in the same setting): every robot arrives, the last arrival within 1.25×
of RVO2's, the mean path length within 10 % of RVO2's, and — unlike RVO2 — no two discs ever overlap.
"""
import json
import math
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav import _core

ROOT = Path(__file__).resolve().parents[3]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
ANCHOR = json.loads((ROOT / "tests" / "anchors" / "rvo2-circle.json").read_text())
METHODS = ["orca", "social_force", "bug2", "potential_field"]


def circle_document(run: dict, n: int | None = None, radius: float | None = None) -> dict:
    """RVO2's circle setting: agents evenly on a circle swap to the antipodal point; arrival within
    one radius of the goal; ORCA with RVO2's neighbour distance, neighbour count and horizons."""
    n = n or run["agents"]
    big = radius or run["circle_radius"]
    groups = []
    for i in range(n):
        a = 2 * math.pi * i / n
        p = [big * math.cos(a), big * math.sin(a)]
        groups.append({"name": f"a{i}", "count": 1, "target": [-p[0], -p[1]], "goal_radius": run["radius"],
                       "start": {"positions": [p]}})
    return {
        "name": f"circle-{n}", "version": 1,
        "world": {"dt": run["dt"], "duration": 3 * run["all_arrived_time"], "seed": 0},
        "robot": {"radius": run["radius"], "max_speed": run["max_speed"], "vision_radius": run["neighbor_dist"]},
        "groups": groups, "obstacles": [],
        "controller": {"kind": "orca", "time_horizon": run["time_horizon"],
                       "obstacle_time_horizon": run["time_horizon"], "neighbour_distance": run["neighbor_dist"],
                       "max_neighbours": run["max_neighbors"]},
    }  # fmt: skip


def path_lengths(result) -> np.ndarray:
    """Each robot's path length up to its arrival, m."""
    steps = np.linalg.norm(np.diff(np.asarray(result.positions), axis=0), axis=-1)
    return np.array([steps[:a, i].sum() for i, a in enumerate(np.asarray(result.arrival_step))])


@pytest.mark.parametrize("run", ANCHOR["runs"], ids=lambda r: f"{r['agents']}-agents")
def test_orca_matches_rvo2_on_the_antipodal_circle(run):
    s = swarmnav.parse_scenario(circle_document(run), source="circle")
    r = swarmnav.run(s, threads=2, progress=False)
    m = r.metrics
    assert m["arrived"] == m["robots"] == run["agents"], m
    assert m["time_to_goal"]["max"] <= 1.25 * run["all_arrived_time"], m["time_to_goal"]
    mean_path = path_lengths(r).mean()
    assert abs(mean_path / run["mean_path_length"] - 1.0) <= 0.10, (mean_path, run["mean_path_length"])
    # No overlap at all: the engine counts none, and every recorded frame agrees.
    assert m["collisions"]["robot_robot"] == 0, m
    positions = np.asarray(r.positions)
    for frame in positions[:: max(1, len(positions) // 200)]:
        d = np.linalg.norm(frame[:, None] - frame[None], axis=-1) + np.eye(len(frame)) * 1e9
        assert d.min() >= 2 * run["radius"], d.min()


def test_orca_symmetric_deadlock_and_the_perturbation_that_breaks_it():
    # 16 agents on a 6 m circle: RVO2 never finishes (perfect symmetry). So does ORCA here with
    # RVO2's tiny perturbation (the default, 1e-4 m/s); 0.1 m/s breaks it (docs/controller.md).
    doc = circle_document(ANCHOR["runs"][0], n=16, radius=6.0)
    stuck = swarmnav.run(swarmnav.parse_scenario(doc, source="circle-16"), threads=1, progress=False).metrics
    assert stuck["arrived"] == 0 and stuck["collisions"]["robot_robot"] == 0, stuck
    doc["controller"]["perturbation"] = 0.1
    m = swarmnav.run(swarmnav.parse_scenario(doc, source="circle-16"), threads=1, progress=False).metrics
    assert m["success"], m


def test_the_fair_potential_field_succeeds_in_the_open_field():
    ok = 0
    for seed in range(20):
        s = swarmnav.load_scenario(ROOT / "scenarios" / "open-field.yaml",
                                   ["controller.kind=potential_field", f"world.seed={seed}", "groups.0.start.jitter=0.3"])
        ok += swarmnav.run(s, threads=1, progress=False).metrics["success"]
    assert ok >= 19, f"{ok}/20"


@pytest.mark.parametrize("kind", _core.controller_kinds())
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_kind_runs_every_shipped_scenario(kind, path):
    s = swarmnav.load_scenario(path, [f"controller.kind={kind}", "world.duration=4"])
    m = swarmnav.run(s, threads=1, progress=False).metrics
    assert m["steps"] == round(4 / s.world.dt) or m["arrived"] == m["robots"], m
    r = m["min_clearance"]["robot_robot"]
    assert r is None or math.isfinite(r)


@pytest.mark.parametrize("kind", METHODS)
def test_method_kinds_are_bit_identical_at_any_thread_count(kind):
    s = swarmnav.load_scenario(ROOT / "scenarios" / "paper-wall.yaml", [f"controller.kind={kind}", "world.duration=6"])
    one = swarmnav.run(s, threads=1, progress=False).positions
    two = swarmnav.run(s, threads=2, progress=False).positions
    assert np.array_equal(np.asarray(one), np.asarray(two))


@pytest.mark.parametrize("kind", METHODS)
def test_method_parameters_are_documented_and_checked(kind):
    table = _core.controller_parameters(kind)
    assert table, kind
    for p in table:
        assert p["unit"] and p["description"], p
        if p["kind"] in ("float", "int"):
            assert p["min"] <= p["default"] <= p["max"] and p["max"] < 1e300, p
    first = next(p for p in table if p["kind"] in ("float", "int"))
    with pytest.raises(ValueError, match=rf"controller\.{first['name']}: must be within"):
        _core.make_controller(kind, {first["name"]: first["max"] * 2 + 1})
    with pytest.raises(ValueError, match=r"controller\.nonsense: unknown parameter"):
        _core.make_controller(kind, {"nonsense": 1.0})


def test_docs_list_every_method_parameter_and_event():
    text = (ROOT / "docs" / "controller.md").read_text()
    for kind in METHODS:
        assert f"### `{kind}`" in text, kind
        missing = [p["name"] for p in _core.controller_parameters(kind) if f"| `{p['name']}` |" not in text]
        assert not missing, f"docs/controller.md lacks {kind}'s {missing}: python scripts/params_table.py --kind {kind}"
        events = _core.make_controller(kind, {}).event_names()
        assert all(f"`{e}`" in text for e in events), (kind, events)
