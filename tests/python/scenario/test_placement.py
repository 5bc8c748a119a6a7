"""Start layouts (grid, positions, random, jitter) and the geometry helpers behind them."""

from __future__ import annotations

import math

import numpy as np

from swarmnav.scenario import geometry, parse_scenario
from support.scenario_documents import edited


def positions_of(start: dict, count: int, seed: int = 0, **group) -> np.ndarray:
    doc = edited({("groups", 0, "start"): start, ("groups", 0, "count"): count, ("world", "seed"): seed})
    doc["groups"][0].update(group)
    return parse_scenario(doc).robot_table().position


def test_grid_3_columns():
    pos = positions_of({"grid": {"center": [0, 0], "spacing": 2, "columns": 3}}, 9)
    expected = [(x, y) for y in (-2, 0, 2) for x in (-2, 0, 2)]  # rows from the lowest y, along x
    assert pos.tolist() == [list(map(float, p)) for p in expected]


def test_grid_4_columns_off_centre():
    pos = positions_of({"grid": {"center": [5, -1], "spacing": 2, "columns": 4}}, 12)
    expected = [(5 + x, -1 + y) for y in (-2, 0, 2) for x in (-3, -1, 1, 3)]
    np.testing.assert_allclose(pos, expected)


def test_grid_partial_last_row_is_left_aligned():
    pos = positions_of({"grid": {"center": [0, 0], "spacing": 1, "columns": 4}}, 10)
    np.testing.assert_allclose(pos[:4], [[-1.5, -1], [-0.5, -1], [0.5, -1], [1.5, -1]])
    np.testing.assert_allclose(pos[8:], [[-1.5, 1], [-0.5, 1]])


def test_grid_fewer_robots_than_columns_is_centred():
    pos = positions_of({"grid": {"center": [0, 0], "spacing": 2, "columns": 3}}, 2)
    np.testing.assert_allclose(pos, [[-1, 0], [1, 0]])


def test_positions_are_taken_as_given():
    pos = positions_of({"positions": [[0, 0], [2, 0], [-1.5, 3]]}, 3)
    assert pos.tolist() == [[0, 0], [2, 0], [-1.5, 3]]


def test_jitter_is_bounded_and_seeded():
    grid = {"grid": {"center": [0, 0], "spacing": 2, "columns": 3}}
    plain = positions_of(grid, 9)
    a = positions_of({**grid, "jitter": 0.3}, 9, seed=1)
    assert np.all(np.abs(a - plain) <= 0.3) and np.any(np.abs(a - plain) > 0.1)
    np.testing.assert_array_equal(a, positions_of({**grid, "jitter": 0.3}, 9, seed=1))
    assert not np.allclose(a, positions_of({**grid, "jitter": 0.3}, 9, seed=2))


def test_random_start_is_seeded_spaced_and_clear():
    start = {"random": {"center": [0, 0], "size": [8, 8], "min_separation": 1.0}}
    doc = edited({("groups", 0, "start"): start, ("groups", 0, "count"): 20,
                  ("obstacles",): [{"circle": {"center": [0, 0], "radius": 1.5}}]})  # fmt: skip
    pos = parse_scenario(doc).robot_table().position
    assert np.all(np.abs(pos) <= 4)
    gaps = np.hypot(*(pos[:, None] - pos[None]).transpose(2, 0, 1))[np.triu_indices(20, 1)]
    assert gaps.min() >= 1.0
    assert np.all(np.hypot(*pos.T) >= 1.5 + 0.25)
    np.testing.assert_array_equal(pos, parse_scenario(doc).robot_table().position)
    other = parse_scenario(doc, overrides=["world.seed=7"]).robot_table().position
    assert not np.allclose(pos, other)


def test_random_start_keeps_clear_of_earlier_groups():
    random = {"random": {"center": [0, 0], "size": [7, 7], "min_separation": 0.5}}
    doc = edited({("groups", 1): {"name": "late", "count": 30, "target": [-20, 0], "start": random}})
    table = parse_scenario(doc).robot_table()
    first, late = table.position[table.group == 0], table.position[table.group == 1]
    assert np.hypot(*(late[:, None] - first[None]).transpose(2, 0, 1)).min() >= 0.5


def test_jitter_does_not_move_the_random_draws():
    # Placement and jitter use separate streams: jitter only adds a small offset.
    random = {"random": {"center": [0, 0], "size": [20, 20], "min_separation": 1.0}}
    plain = positions_of(random, 9)
    assert np.abs(positions_of({**random, "jitter": 0.01}, 9) - plain).max() <= 0.01


def test_seed_derivation_is_the_documented_one():
    pos = positions_of({"grid": {"center": [0, 0], "spacing": 2, "columns": 3}, "jitter": 0.3}, 9, seed=5)
    rng = np.random.default_rng(np.random.SeedSequence([5, 0, 1]))
    offsets = rng.uniform(-0.3, 0.3, size=(9, 2))
    grid = positions_of({"grid": {"center": [0, 0], "spacing": 2, "columns": 3}}, 9)
    np.testing.assert_allclose(pos, grid + offsets)


def test_grid_spaced_exactly_two_radii_is_accepted():
    pos = positions_of({"grid": {"center": [0.1, 0.7], "spacing": 0.5, "columns": 7}}, 49)
    assert pos.shape == (49, 2)


# --- geometry -----------------------------------------------------------------------------


def test_signed_distances():
    np.testing.assert_allclose(geometry.signed_distance_circle([[0, 0], [3, 4]], (0, 0), 1), [-1, 4])
    square = geometry.box_corners((0, 0), (2, 2))
    for verts in (square, square[::-1]):  # either orientation
        np.testing.assert_allclose(geometry.signed_distance_polygon([[0, 0], [0.5, 0], [3, 0], [2, 2]], verts),
                                   [-1, -0.5, 2, math.sqrt(2)])  # fmt: skip
    # An L-shaped wall: the square caps close the outer corner at (-0.1, 2.1).
    wall = [[0, 0], [0, 2], [2, 2]]
    np.testing.assert_allclose(geometry.signed_distance_wall([[-0.1, 2.1], [0, 1], [0.3, 1], [2.15, 2]], wall, 0.2),
                               [0, -0.1, 0.2, 0.05], atol=1e-12)  # fmt: skip


def test_wall_segment_boxes_have_square_caps():
    (box,) = geometry.wall_segment_boxes([[0, 0], [4, 0]], 0.2)
    np.testing.assert_allclose(box, [[-0.1, -0.1], [4.1, -0.1], [4.1, 0.1], [-0.1, 0.1]], atol=1e-12)


def test_close_pairs_matches_brute_force():
    rng = np.random.default_rng(3)
    pts = np.concatenate([rng.uniform(0, 10, (800, 2)), np.zeros((5, 2))])  # some coincide
    found = set()
    for i, j in geometry.close_pairs(pts, 0.4, chunk=300):
        assert np.all(i < j)
        found |= set(zip(i.tolist(), j.tolist()))
    d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    assert found == {(i, j) for i, j in zip(*np.nonzero(d < 0.4)) if i < j}
