"""The safety layer (docs/controller.md, "The safety layer"): no contact, by construction.

The proof by test is the fixed set of 1,000 random dense scenes (swarmnav.scenario.dense_scenes,
seed 0): crowds at goals, bays, counterflow, evacuations, aisles and every trap family, random
radii and speeds, holonomic and unicycle, with and without an acceleration limit. Each must end
with no contact and no overlap. cpp/bench/safety_scenes.py runs bigger sets.
"""
import math

import numpy as np
import pytest

import swarmnav
from swarmnav.scenario import ScenarioError, dense_scenes, parse_scenario
from swarmnav.world import build_world

SCENES = 1000
CHUNK = 250


def touching(index: int) -> str | None:
    """What went wrong in scene ``index`` of the CI set, or None."""
    m = swarmnav.run(parse_scenario(dense_scenes.document(index, seed=0)), threads=1, progress=False).metrics
    contacts = m["collisions"]["robot_robot"] + m["collisions"]["robot_obstacle"]
    clearances = [c for c in m["min_clearance"].values() if c is not None]
    if contacts or (clearances and min(clearances) < 0):
        return f"scene {index} ({m['scenario']}): {m['collisions']}, least clearance {m['min_clearance']}"
    return None


@pytest.mark.parametrize("first", range(0, SCENES, CHUNK))
def test_dense_scenes_never_touch(first):
    bad = [problem for i in range(first, first + CHUNK) if (problem := touching(i))]
    assert not bad, "\n".join(bad)


def test_the_scene_set_covers_what_it_claims():
    kinds = {dense_scenes.KINDS[i % len(dense_scenes.KINDS)] for i in range(SCENES)}
    assert {"goal_crowd", "bay", "counterflow", "evacuation", "aisles"} <= kinds
    assert {f"trap:{f}" for f in swarmnav.traps.FAMILIES} <= kinds
    # The robots and actuators, drawn alike for every kind (the trap layouts are slow to draw: left out).
    docs = [dense_scenes.document(i, seed=0) for i in range(SCENES)
            if not dense_scenes.KINDS[i % len(dense_scenes.KINDS)].startswith("trap:")]
    unicycles = sum(d["robot"].get("kinematics") == "unicycle" for d in docs) / len(docs)
    limits = [d["actuation"]["max_acceleration"] for d in docs if "actuation" in d]
    assert 0.2 < unicycles < 0.4 and 0.5 < len(limits) / len(docs) < 0.7
    assert 1.0 <= min(limits) and max(limits) <= 3.0
    radii = [d["robot"]["radius"] for d in docs]
    assert min(radii) < 0.12 and max(radii) > 0.38


def head_on(safety: bool, max_acceleration: float = 1.0) -> swarmnav.Result:
    """Two robots driving straight at each other (the target_only kind ignores everyone) at 2 m/s
    with an acceleration limit: without the layer they must meet."""
    doc = {"name": "head-on", "world": {"dt": 0.02, "duration": 8, "seed": 0},
           "robot": {"radius": 0.25, "max_speed": 2.0, "vision_radius": 6.0},
           "actuation": {"max_acceleration": max_acceleration},
           "controller": {"kind": "target_only", "safety": safety},
           "groups": [{"name": "east", "count": 1, "target": [10, 0], "start": {"positions": [[-10, 0]]}},
                      {"name": "west", "count": 1, "target": [-10, 0], "start": {"positions": [[10, 0]]}}],
           "obstacles": []}
    return swarmnav.run(parse_scenario(doc), threads=1, progress=False)


def test_braking_robots_that_ignore_each_other_do_not_meet():
    assert head_on(safety=False).metrics["collisions"]["robot_robot"] > 0  # the case the layer is for
    r = head_on(safety=True)
    assert r.metrics["collisions"] == {"robot_robot": 0, "robot_obstacle": 0}
    gap = np.linalg.norm(r.positions[:, 0] - r.positions[:, 1], axis=1) - 0.5
    assert gap.min() > 0


def test_a_robot_braking_for_a_wall_starts_in_time():
    doc = {"name": "wall", "world": {"dt": 0.02, "duration": 12, "seed": 0},
           "robot": {"radius": 0.25, "max_speed": 2.0, "vision_radius": 6.0, "rays": 64},
           "actuation": {"max_acceleration": 1.0},
           "controller": {"kind": "target_only", "safety": True},
           "groups": [{"name": "one", "count": 1, "target": [12, 0], "start": {"positions": [[-6, 0]]}}],
           "obstacles": [{"box": {"center": [6.5, 0], "size": [1.0, 8.0]}}]}
    r = swarmnav.run(parse_scenario(doc), threads=1, progress=False)
    assert r.metrics["collisions"]["robot_obstacle"] == 0
    # The sight speed: a face 0.2 m wide falls between two of 64 rays (spacing Δθ = 2π/64) until it
    # is 0.2/Δθ = 2.037 m away; counted Δθ nearer (a corner between rays), less the radius and the
    # margin (0.1 radii), the robot must stop within s = 2.037·(1 − Δθ) − 0.275 m from one step on:
    # the largest c with c·dt + c²/(2a) ≤ s.
    spacing = 2 * math.pi / 64
    s = (0.2 / spacing) * (1 - spacing) - 0.25 - 0.025
    dt, a = 0.02, 1.0
    cruise = (-dt + math.sqrt(dt * dt + 2 * s / a)) * a
    x = r.positions[:, 0, 0]
    speed = np.diff(x) / dt
    assert speed[150:250] == pytest.approx(np.full(100, cruise), abs=2e-3)
    # From cruise speed with 1 m/s² the robot needs cruise²/(2a) to stop: it is slowing by then.
    surface_to_wall = 6.0 - (x[1:] + 0.25)
    first_slowing = int(np.argmax((speed < cruise - 0.01) & (np.arange(speed.size) > 150)))
    assert surface_to_wall[first_slowing] >= cruise ** 2 / (2 * a)
    assert surface_to_wall.min() > 0


@pytest.mark.parametrize("kind,default", [("paper", True), ("orca", False), ("target_only", False)])
def test_the_layer_is_on_by_default_for_the_paper_kind_alone(kind, default):
    doc = dense_scenes.document(0, seed=0)
    doc["controller"] = {"kind": kind}
    assert build_world(parse_scenario(doc)).safety["enabled"] is default
    doc["controller"] = {"kind": kind, "safety": not default, "safety_margin": 0.5}
    settings = build_world(parse_scenario(doc)).safety
    assert settings["enabled"] is (not default) and settings["margin"] == 0.5


@pytest.mark.parametrize("key,value,words", [
    ("safety", "yes", "expected true or false"),
    ("safety", 1, "expected true or false"),
    ("safety_margin", -0.1, "must be 0 to 4"),
    ("safety_margin", 4.5, "must be 0 to 4"),
    ("safety_margin", math.nan, "finite"),
    ("safety_margin", True, "expected a number"),
    ("safety_margin", "0.1", "expected a number"),
])
def test_bad_safety_keys_are_refused_naming_the_key(key, value, words):
    doc = dense_scenes.document(0, seed=0)
    doc["controller"][key] = value
    with pytest.raises(ScenarioError) as e:
        parse_scenario(doc)
    assert f"controller.{key}" in str(e.value) and words in str(e.value)
