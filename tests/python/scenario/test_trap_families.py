"""The harder trap families and the grid search that keeps every drawn layout solvable."""
import math

import numpy as np
import pytest

import swarmnav
from swarmnav.scenario import reachability, traps


def _scenario(obstacles, start=(0.0, 0.0), target=(20.0, 0.0), goal_radius=1.0):
    return swarmnav.parse_scenario({
        "name": "t", "world": {"dt": 0.03, "duration": 10},
        "groups": [{"name": "g", "count": 1, "target": list(target), "goal_radius": goal_radius,
                    "start": {"positions": [list(start)]}}],
        "obstacles": obstacles})


def test_open_world_path_is_the_straight_distance_to_the_goal_disc():
    # 20 m to the target, 1 m goal radius: 19 m, up to the grid's cell size.
    length = reachability.path_lengths(_scenario([]), clearance=0.3, cell=0.2)[0]
    assert 19.0 - 0.3 <= length <= 19.0 + 0.3


def test_a_wall_across_the_way_is_passed_round_its_end():
    # A wall at x = 10 from y = -5 to y = 5 (0.2 thick); with 0.5 m clearance the shortest way
    # goes round an end at (10, ±5.6): two straight legs of √(10² + 5.6²) minus the goal radius.
    wall = [{"wall": {"points": [[10, -5], [10, 5]], "thickness": 0.2}}]
    length = reachability.path_lengths(_scenario(wall), clearance=0.5, cell=0.1)[0]
    expected = 2 * math.hypot(10, 5.6) - 1.0
    assert expected - 0.3 <= length <= expected * 1.08 + 0.3


def test_a_slit_narrower_than_the_clearance_is_closed_and_a_wide_door_is_open():
    def barrier(gap):  # a closed ring round the goal with one door `gap` wide on its −x side
        h = gap / 2
        ring = [[15, h], [15, 5], [25, 5], [25, -5], [15, -5], [15, -h]]
        return [{"wall": {"points": ring, "thickness": 0.2}}]

    assert not reachability.solvable(_scenario(barrier(0.4)), clearance=0.3, cell=0.1)
    assert reachability.solvable(_scenario(barrier(1.5)), clearance=0.3, cell=0.1)


def test_a_goal_inside_a_closed_box_is_unreachable():
    box = [{"wall": {"points": [[15, 3], [25, 3], [25, -3], [15, -3], [15, 3]], "thickness": 0.2}}]
    assert np.isinf(reachability.path_lengths(_scenario(box), clearance=0.3)[0])


@pytest.mark.parametrize("family", [f for f in traps.HARDER if f != "crowd"])
def test_every_harder_family_draws_solvable_distinct_layouts(family):
    docs = [traps.document(family, seed) for seed in range(3)]
    assert len({str(d["obstacles"]) for d in docs}) == 3
    for seed, doc in enumerate(docs):
        s = traps.scenario(family, seed)
        assert s.name == f"trap-{family}-{seed}"
        assert reachability.solvable(s, traps.PATH_CLEARANCE)


def test_the_crowd_family_has_200_robots_or_more_and_a_path_for_each():
    s = traps.scenario("crowd", 0)
    assert len(s.robot_table()) >= 200
    assert reachability.solvable(s, traps.PATH_CLEARANCE)


def test_slit_obstacles_have_slits_narrower_than_a_robot():
    for seed in range(3):
        s = traps.scenario("slits", seed)
        boxes = [o.shape for o in s.obstacles]
        centres = np.array([b.center for b in boxes])
        lengths = np.array([b.size[0] for b in boxes])
        angles = np.array([b.angle % 180 for b in boxes])
        # Along each row of posts (same angle), the gap between neighbours' ends is the slit.
        gaps = []
        for i in range(len(boxes)):
            d = np.hypot(*(centres - centres[i]).T)
            d[i] = np.inf
            d[np.abs(angles - angles[i]) > 1e-6] = np.inf
            j = int(np.argmin(d))
            gaps.append(d[j] - (lengths[i] + lengths[j]) / 2)
        assert 0.1 < min(gaps) and max(gaps) < 2 * s.robot.radius


def test_unknown_family_is_refused_with_the_known_names():
    with pytest.raises(ValueError, match="unknown trap family 'x'.*maze"):
        traps.document("x", 0)
