"""What a scenario's obstacles and groups give alone (the normalised obstacles, the per-group model
values, the placement's seed-independent part) is worked out once and shared by the seeds of a
sweep: every caller still gets its own copy, and a copy with other obstacles or groups never sees
the old values."""
from __future__ import annotations

import numpy as np

from swarmnav.scenario import parse_scenario, prepare_scenario
from swarmnav.scenario.robot_models import robot_models
from support.scenario_documents import base_doc, edited

WALL = {"wall": {"points": [[5, -3], [5, 3]], "thickness": 0.4}}
BOX = {"box": {"center": [8, 6], "size": [2, 1], "angle": 90}}


def test_obstacle_specs_are_new_dicts_on_every_call():
    s = parse_scenario(edited({("obstacles",): [WALL, BOX]}))
    first = s.obstacle_specs()
    first[0]["thickness"] = 99.0
    first[1]["points"].append((0.0, 0.0))
    again = s.obstacle_specs()
    assert again[0]["thickness"] == 0.4
    # The box as a counter-clockwise corner polygon, worked out by hand: 2 x 1 m turned by 90 degrees.
    assert np.allclose(again[1]["points"], [(8.5, 5), (8.5, 7), (7.5, 7), (7.5, 5)])


def test_a_copy_with_other_obstacles_or_groups_works_them_out_again():
    walled = parse_scenario(edited({("obstacles",): [WALL]}))
    assert [spec["kind"] for spec in walled.obstacle_specs()] == ["wall"]  # now kept
    assert walled._replaced(obstacles=[]).obstacle_specs() == []
    noisy = parse_scenario(edited({("sensing",): {"ray_noise": 0.05}}))
    plain = parse_scenario(base_doc())
    assert robot_models(plain) == {}  # now kept
    swapped = plain._replaced(groups=noisy.groups)
    assert robot_models(swapped)["sensing.ray_noise"].tolist() == [0.05] * 9
    # A new seed (what a sweep's runs change) keeps both.
    reseeded = walled._replaced(world=walled.world.model_copy(update={"seed": 3}))
    assert reseeded._obstacle_specs is walled._obstacle_specs


def test_placements_share_no_array():
    doc = edited({("groups", 1): {"name": "b", "count": 4, "target": [0, 20],
                                  "start": {"random": {"center": [0, 12], "size": [6, 6], "min_separation": 1.0}}}})
    prepared = prepare_scenario(doc)
    a = prepared.place(1)
    expected = parse_scenario(doc, overrides=["world.seed=2"]).robot_table()
    for field in ("position", "radius", "max_speed", "vision_radius", "rays", "group", "target", "goal_radius"):
        getattr(a._table, field)[...] = 7  # a caller that writes into its table
    b = prepared.place(2)
    for field in ("position", "radius", "max_speed", "vision_radius", "rays", "group", "target", "goal_radius"):
        assert np.array_equal(getattr(b.robot_table(), field), getattr(expected, field)), field
    # The grid group (no jitter) is where the grid puts it: spacing 2, 3 columns, centred on the origin.
    assert b.robot_table().position[:3].tolist() == [[-2.0, -2.0], [0.0, -2.0], [2.0, -2.0]]
