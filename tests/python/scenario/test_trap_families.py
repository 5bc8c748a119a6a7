"""The harder trap families and the grid search that keeps every drawn layout solvable."""
import math

import numpy as np
import pytest

import swarmnav
from swarmnav.scenario import engine_check, geometry, reachability, traps

NEW_FAMILIES = ("dead_end", "evacuation", "office", "rows")  # issue 24, item 6
DRAWN_SEEDS = range(20)
ROBOT_RADIUS = 0.25  # the layouts set none: the schema's default
ROUNDING = 0.01  # the documents round coordinates to 1 mm, and turning a layout rounds them again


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


@pytest.fixture(scope="module")
def drawn():
    """The documents of seeds 0-19 of each new family (drawing them is most of these tests' time)."""
    return {family: [traps.document(family, seed) for seed in DRAWN_SEEDS] for family in NEW_FAMILIES}


def _start_clearance(s) -> np.ndarray:
    """Each placed robot's distance to the nearest obstacle."""
    points = s.robot_table().position
    return np.min([geometry.signed_distance(spec, points) for spec in s.obstacle_specs()], axis=0)


def _inside(points, corners) -> np.ndarray:
    """How deep each point lies inside the convex polygon `corners` (negative outside)."""
    return -geometry.signed_distance_polygon(np.atleast_2d(points), corners)


def _door_width(wall: dict) -> float:
    """The clear width of a room drawn as one wall whose two ends are its door's jambs."""
    points = np.array(wall["points"])
    return float(np.linalg.norm(points[0] - points[-1])) - wall["thickness"]


def _distance_to_line(points, a, b) -> np.ndarray:
    """Each point's distance to the line through a and b."""
    u = (b - a) / np.linalg.norm(b - a)
    rel = np.atleast_2d(points) - a
    return np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0])


@pytest.mark.parametrize("family", NEW_FAMILIES)
def test_new_family_layouts_load_with_free_starts_and_a_path_for_every_robot(family, drawn):
    assert engine_check.engine() is not None  # without the engine parse_scenario skips its start-overlap check
    docs = drawn[family]
    assert len({str(d["obstacles"]) for d in docs}) == len(docs)
    for seed, doc in enumerate(docs):
        s = swarmnav.parse_scenario(doc, source=f"<{family} {seed}>")  # refuses overlapping starts
        assert s.name == f"trap-{family}-{seed}"
        assert _start_clearance(s).min() >= ROBOT_RADIUS, (family, seed)
        assert reachability.solvable(s, traps.PATH_CLEARANCE), (family, seed)


@pytest.mark.parametrize("family", NEW_FAMILIES)
def test_new_family_draws_are_deterministic_per_seed(family, drawn):
    assert [traps.document(family, seed) for seed in DRAWN_SEEDS] == drawn[family]


def test_new_families_are_harder_traps():
    assert set(NEW_FAMILIES) <= set(traps.HARDER) and set(NEW_FAMILIES) <= set(traps.FAMILIES)


def test_dead_end_packs_30_to_60_robots_into_a_bay_whose_closed_end_holds_the_goal(drawn):
    for doc in drawn["dead_end"]:
        (group,) = doc["groups"]
        (obstacle,) = doc["obstacles"]
        wall, t = obstacle["wall"], obstacle["wall"]["thickness"]
        mouth_a, back_a, back_b, mouth_b = points = np.array(wall["points"])  # a U: walls on three sides
        goal_radius, target = group["goal_radius"], np.array(group["target"])
        assert 30 <= group["count"] <= 60
        discs = group["count"] * math.pi * ROBOT_RADIUS ** 2
        assert 2.5 * discs - 0.05 <= math.pi * goal_radius ** 2 <= 3.5 * discs + 0.05
        width = np.linalg.norm(back_a - back_b) - t  # clear, between the side walls
        depth = np.linalg.norm(mouth_a - back_a) - t / 2  # clear, from the opening to the back wall
        assert width * depth >= 2.5 * discs
        assert 0.6 - ROUNDING <= width - 2 * goal_radius <= 2.0 + ROUNDING
        assert 4 - ROUNDING <= depth - 2 * goal_radius - 0.3 <= 10 + ROUNDING
        # The goal disc lies inside the bay, clear of its walls, 0.3 m in front of the back wall.
        assert _inside(target, points)[0] >= goal_radius + t / 2 - ROUNDING
        assert geometry.signed_distance_wall([target], points, t)[0] >= goal_radius - ROUNDING
        back = (back_a + back_b) / 2
        assert np.linalg.norm(target - back) == pytest.approx(goal_radius + 0.3 + t / 2, abs=ROUNDING)
        # The opening faces the robots' start block within 30°.
        mouth, start = (mouth_a + mouth_b) / 2, np.mean(group["start"]["positions"], axis=0)
        cos = np.dot(mouth - start, back - mouth) / (np.linalg.norm(mouth - start) * np.linalg.norm(back - mouth))
        assert math.degrees(math.acos(min(1.0, cos))) <= 30.5


def test_evacuation_room_holds_40_to_100_robots_and_has_one_door_with_the_goal_outside(drawn):
    for seed, doc in enumerate(drawn["evacuation"]):
        (group,) = doc["groups"]
        (obstacle,) = doc["obstacles"]
        wall, t = obstacle["wall"], obstacle["wall"]["thickness"]
        points = np.array(wall["points"])
        corners = points[1:5]
        assert 40 <= group["count"] <= 100
        # One wall: a jamb, the four corners, the other jamb, both jambs on the side they cut.
        assert len(points) == 6
        assert _distance_to_line(points[[0, -1]], corners[3], corners[0]).max() <= ROUNDING
        assert 1.2 - ROUNDING <= _door_width(wall) <= 2.5 + ROUNDING
        starts = swarmnav.parse_scenario(doc).robot_table().position
        assert _inside(starts, corners).min() >= t / 2 + ROBOT_RADIUS, seed
        outside = -_inside(group["target"], corners)[0] - t / 2 - group["goal_radius"]  # goal disc to the wall
        assert 3 - ROUNDING <= outside <= 8 + ROUNDING


def test_office_groups_start_in_rooms_off_one_corridor_and_head_for_its_lobby(drawn):
    for seed, doc in enumerate(drawn["office"]):
        # Each room, and the lobby, is one wall: a rectangle whose two ends are its door's jambs.
        rooms = [o["wall"] for o in doc["obstacles"] if "wall" in o and len(o["wall"]["points"]) == 6]
        assert {tuple(g["target"]) for g in doc["groups"]} == {tuple(doc["groups"][0]["target"])}
        assert len({g["goal_radius"] for g in doc["groups"]}) == 1
        target = np.array(doc["groups"][0]["target"])
        (lobby,) = [r for r in rooms if _inside(target, np.array(r["points"][1:5]))[0] > 0]
        offices = [r for r in rooms if r is not lobby]
        assert 3 <= len(offices) <= 6, seed
        corridor = _door_width(lobby)  # the lobby's door is the corridor's end
        assert 2.0 - ROUNDING <= corridor <= 3.0 + ROUNDING
        jambs = np.array(lobby["points"])[[0, -1]]
        mid, across = jambs.mean(axis=0), jambs[1] - jambs[0]
        axis_end = mid + np.array([-across[1], across[0]])  # the corridor's centre line runs through the door
        for room in offices:
            points, t = np.array(room["points"]), room["thickness"]
            assert 1.2 - ROUNDING <= _door_width(room) <= 1.6 + ROUNDING
            along_corridor = np.linalg.norm(points[4] - points[1]) - t  # the door's side
            deep = np.linalg.norm(points[1] - points[2]) - t
            assert 4.6 - ROUNDING <= along_corridor <= 6.0 + ROUNDING and 4.0 - ROUNDING <= deep <= 6.0 + ROUNDING
            door = points[[0, -1]].mean(axis=0)  # on the corridor's wall
            assert _distance_to_line(door, mid, axis_end)[0] == pytest.approx(corridor / 2 + t / 2, abs=ROUNDING)
        homes = []
        for g in doc["groups"]:
            assert 2 <= g["count"] <= 6
            starts = np.array(g["start"]["positions"])
            (home,) = [k for k, r in enumerate(offices) if _inside(starts, np.array(r["points"][1:5])).min() > 0]
            homes.append(home)
        assert 2 <= len(homes) == len(set(homes)), seed  # several rooms, one group each


def _row_direction(obstacle: dict) -> np.ndarray:
    """The unit vector along a piece of furniture (a box's length, a thick wall's line)."""
    if "box" in obstacle:
        angle = math.radians(obstacle["box"]["angle"])
        return np.array([math.cos(angle), math.sin(angle)])
    a, b = np.array(obstacle["wall"]["points"])
    return (b - a) / np.linalg.norm(b - a)


def _row_piece(obstacle: dict, along: np.ndarray, across: np.ndarray) -> tuple:
    """A piece of furniture as (offset across the rows, half its depth, where it starts and ends along them)."""
    if "box" in obstacle:
        centre, (length, depth) = np.array(obstacle["box"]["center"]), obstacle["box"]["size"]
        middle = centre @ along
        return centre @ across, depth / 2, middle - length / 2, middle + length / 2
    a, b = np.array(obstacle["wall"]["points"])
    depth = obstacle["wall"]["thickness"]
    ends = sorted([a @ along, b @ along])
    return a @ across, depth / 2, ends[0] - depth / 2, ends[1] + depth / 2  # square caps


def test_rows_fill_a_room_with_aisles_of_two_to_three_diameters_between_robots_and_goal(drawn):
    for seed, doc in enumerate(drawn["rows"]):
        (group,) = doc["groups"]
        room, *furniture = doc["obstacles"]
        assert 6 <= group["count"] <= 20
        along = _row_direction(furniture[0])
        target, starts = np.array(group["target"]), np.array(group["start"]["positions"])
        if target @ along < starts.mean(axis=0) @ along:
            along = -along  # from the robots towards the goal
        across = np.array([-along[1], along[0]])
        assert all(abs(abs(_row_direction(o) @ along) - 1) < 1e-5 for o in furniture)  # every row parallel
        pieces = [_row_piece(o, along, across) for o in furniture]
        rows: dict = {}
        for offset, half, start, end in pieces:  # a row of tables is several pieces on one line
            key = next((k for k in rows if abs(k - offset) < 0.05), offset)
            rows.setdefault(key, []).append((half, start, end))
        assert 3 <= len(rows) <= 7, seed
        walls = np.array(room["wall"]["points"]) @ across
        faces = [walls.min() + room["wall"]["thickness"] / 2]
        for offset in sorted(rows):
            half = rows[offset][0][0]
            faces += [offset - half, offset + half]
        faces.append(walls.max() - room["wall"]["thickness"] / 2)
        aisles = np.diff(faces)[::2]  # side wall to row, row to row, ..., row to side wall
        assert np.all((1.1 - ROUNDING <= aisles) & (aisles <= 1.6 + ROUNDING)), (seed, aisles)
        for pieces_of_row in rows.values():
            length = max(p[2] for p in pieces_of_row) - min(p[1] for p in pieces_of_row)
            assert 8 - ROUNDING <= length <= 20 + ROUNDING
        row_start = min(p[2] for p in pieces)
        row_end = max(p[3] for p in pieces)
        placed = swarmnav.parse_scenario(doc).robot_table().position
        assert (placed @ along).max() + ROBOT_RADIUS < row_start  # the robots on one side
        assert target @ along - group["goal_radius"] > row_end  # the goal disc past the rows' far ends


def test_unknown_family_is_refused_with_the_known_names():
    with pytest.raises(ValueError, match="unknown trap family 'x'.*maze"):
        traps.document("x", 0)
