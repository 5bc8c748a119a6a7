"""Door flow (docs/outputs.md, "Door flow"): passages across each door line and J = (N − 1)/(t_N − t_1)."""
import numpy as np
import pytest

import swarmnav
from swarmnav.door_flow import crossing_times, door_flow
from swarmnav.scenario import ScenarioError, parse_scenario

DOOR = ((0.0, -1.0), (0.0, 1.0))  # 2 m wide, across the x axis at x = 0


def straight_runs(starts, velocity, frames=51, dt=0.1):
    """positions (frames × robots × 2) of robots moving at constant velocity from `starts`."""
    times = np.arange(frames) * dt
    starts = np.asarray(starts, float)
    return times, starts[None, :, :] + times[:, None, None] * np.asarray(velocity, float)


def test_three_robots_through_a_door_at_one_per_second():
    # At 1 m/s from x = -0.55, -1.55, -2.55 they reach x = 0 at 0.55, 1.55 and 2.55 s (between frames:
    # the interpolation places them): J = (3 − 1)/(2.55 − 0.55) = 1 robot/s, J_s = 1/2 per metre.
    times, positions = straight_runs([[-0.55, 0.0], [-1.55, 0.5], [-2.55, -0.9]], [1.0, 0.0])
    assert crossing_times(times, positions, DOOR) == pytest.approx([0.55, 1.55, 2.55])
    (entry,) = door_flow(times, positions, [("d", DOOR)])
    assert entry["passages"] == 3 and entry["width"] == 2.0
    assert entry["first"] == pytest.approx(0.55) and entry["last"] == pytest.approx(2.55)
    assert entry["flow"] == pytest.approx(1.0) and entry["specific_flow"] == pytest.approx(0.5)


def test_only_the_door_counts_and_each_robot_once():
    times, positions = straight_runs([[-0.5, 1.5], [-0.5, 0.0], [0.0, -2.0]], [1.0, 0.0])
    # Robot 0 passes beside the door (y = 1.5), robot 2 starts on the door's own line but beside it.
    positions = positions.copy()
    positions[10:, 1, 0] = 2 * positions[10, 1, 0] - positions[10:, 1, 0]  # robot 1 turns at x = 0.5, back over the line at 1.5 s
    first = crossing_times(times, positions, DOOR)
    assert np.isnan(first[0]) and np.isnan(first[2])
    assert first[1] == pytest.approx(0.5)
    assert positions[-1, 1, 0] < 0  # it did come back over the line
    (entry,) = door_flow(times, positions, [("d", DOOR)])
    assert entry["passages"] == 1 and entry["flow"] is None  # one passage: no interval, no flow


def test_moving_along_the_line_is_no_passage():
    times, positions = straight_runs([[0.0, -3.0]], [0.0, 1.0])
    assert np.isnan(crossing_times(times, positions, DOOR)[0])


def one_robot_through_a_door(doors):
    return {"name": "door", "world": {"dt": 0.05, "duration": 6, "seed": 0},
            "robot": {"radius": 0.25, "max_speed": 1.0},
            "controller": {"kind": "target_only"},
            "groups": [{"name": "one", "count": 1, "target": [3, 0], "goal_radius": 0.5,
                        "start": {"positions": [[-2, 0]]}}],
            "obstacles": [], "doors": doors}


def test_a_run_reports_its_doors():
    s = parse_scenario(one_robot_through_a_door([{"name": "gate", "line": [[0, -1], [0, 1]]},
                                                 {"name": "elsewhere", "line": [[5, 5], [6, 5]]}]))
    r = swarmnav.run(s, threads=1, progress=False)
    gate, elsewhere = r.metrics["doors"]
    x = r.positions[:, 0, 0]
    k = int(np.argmax(x >= 0))  # the first frame past the line, and the crossing between it and the one before
    expected = r.times[k - 1] + (0 - x[k - 1]) / (x[k] - x[k - 1]) * (r.times[k] - r.times[k - 1])
    assert gate["name"] == "gate" and gate["passages"] == 1 and gate["first"] == pytest.approx(expected, abs=1e-4)
    assert elsewhere["passages"] == 0 and elsewhere["first"] is None and elsewhere["flow"] is None


def test_a_run_without_doors_has_no_door_metrics():
    m = swarmnav.run(parse_scenario(one_robot_through_a_door([])), threads=1, progress=False).metrics
    assert "doors" not in m


@pytest.mark.parametrize("doors,words", [
    ([{"name": "a", "line": [[0, 0], [0, 0]]}], "doors[0].line: the door's two ends must be at least 0.01 m apart"),
    ([{"name": "a", "line": [[0, 0]]}], "doors[0].line: expected the door's two ends"),
    ([{"name": "a", "line": [[0, 0], [1, 0]]}, {"name": "a", "line": [[0, 1], [1, 1]]}], "two doors are named 'a'"),
    ([{"line": [[0, 0], [1, 0]]}], "doors[0].name"),
    ([{"name": "a", "line": [[0, 0], [1, 0]], "width": 2}], "doors[0].width"),
])
def test_bad_doors_are_refused_naming_the_key(doors, words):
    with pytest.raises(ScenarioError) as e:
        parse_scenario(one_robot_through_a_door(doors))
    assert words in str(e.value)


def test_evacuation_and_office_layouts_mark_their_doors():
    evacuation = swarmnav.traps.scenario("evacuation", 0)
    assert [d.name for d in evacuation.doors] == ["exit"] and 1.2 <= evacuation.doors[0].width <= 2.5
    office = swarmnav.traps.scenario("office", 0)
    assert office.doors[-1].name == "lobby" and len(office.doors) >= 3
