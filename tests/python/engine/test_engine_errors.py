"""The engine's input errors are structured: ``_core.EngineError`` (a ``ValueError``) names the
item (``what``, ``index``), the setting at fault (``field``) and the ``reason``, and its message
is the engine's one line; the loader turns them into key paths of the scenario."""
from __future__ import annotations

import pickle

import pytest

import swarmnav
from swarmnav import _core
from swarmnav.scenario.engine_check import key_path

SCENE = {"name": "e", "world": {"duration": 1},
         "groups": [{"name": "a", "count": 2, "target": [20, 0], "start": {"positions": [[0, 0], [0, 3]]}},
                    {"name": "b", "count": 1, "target": [20, 5], "start": {"positions": [[0, 6]]}}],
         "obstacles": [{"circle": {"center": [10, 0], "radius": 1}}, {"box": {"center": [10, 8], "size": [1, 2]}}]}  # fmt: skip


def _raised(call):
    with pytest.raises(_core.EngineError) as info:
        call()
    return info.value


def test_engine_error_is_a_value_error():
    assert issubclass(_core.EngineError, ValueError)


def test_world_setting():
    e = _raised(lambda: _core.World(dt=-1.0))
    assert (e.what, e.index, e.field) == ("world", -1, "dt")
    assert str(e) == f"world.dt: {e.reason}"
    assert e.reason.startswith("must be a finite number > 0")


def test_robot_field_and_index():
    w = _core.World(dt=0.03, threads=1)
    w.add_robot((0.0, 0.0), (5.0, 0.0))
    e = _raised(lambda: w.add_robot((3.0, 0.0), (5.0, 0.0), radius=0.001))
    assert (e.what, e.index, e.field) == ("robot", 1, "radius")
    assert str(e) == f"robot 1: {e.reason}"


def test_obstacle_index_and_field():
    w = _core.World(dt=0.03, threads=1)
    w.add_circle((0.0, 0.0), 1.0)
    e = _raised(lambda: w.add_wall([(0.0, 5.0)], 0.2))
    assert (e.what, e.index, e.field) == ("obstacle", 1, "points")
    assert str(e) == f"obstacles[1]: {e.reason}"
    assert "at least 2 points" in e.reason


def test_start_overlap_names_the_robot():
    w = _core.World(dt=0.03, threads=1)
    w.add_circle((0.0, 0.0), 1.0, "post")
    w.add_robot((5.0, 0.0), (9.0, 0.0))
    w.add_robot((0.5, 0.0), (9.0, 0.0))
    e = _raised(w.check_start)
    assert (e.what, e.index, e.field) == ("robot", 1, "position")
    assert (e.other_what, e.other_index) == ("obstacle", 0)
    assert "overlaps post" in e.reason


def test_start_overlap_names_the_later_robot_and_the_other():
    w = _core.World(dt=0.03, threads=1)
    for x in (0.0, 3.0, 2.7):  # robot 2 is 0.3 m from robot 1 (radii 0.25 + 0.25), 2.7 m from robot 0
        w.add_robot((x, 0.0), (9.0, 0.0))
    e = _raised(w.check_start)
    assert (e.what, e.index, e.other_what, e.other_index) == ("robot", 2, "robot", 1)
    assert "centres 0.3 m apart, radii sum 0.5 m" in e.reason
    assert (_raised(lambda: _core.World(dt=-1.0)).other_what, _raised(lambda: _core.World(dt=-1.0)).other_index) == ("", -1)


def test_attributes_survive_pickling():
    """Sweeps move errors between processes."""
    e = pickle.loads(pickle.dumps(_raised(lambda: _core.World(threads=-1))))
    assert isinstance(e, _core.EngineError)
    assert (e.what, e.index, e.field) == ("world", -1, "threads")


def test_key_paths_of_engine_errors():
    s = swarmnav.parse_scenario(SCENE)
    t = s.robot_table()
    w = _core.World(dt=0.03, threads=1)
    w.add_robot((0.0, 0.0), (5.0, 0.0))
    w.add_robot((0.0, 3.0), (5.0, 0.0))
    radius = _raised(lambda: w.add_robot((0.0, 6.0), (5.0, 0.0), radius=0.001))  # robot 2: group b
    assert key_path(s, t, radius) == ("robot", "radius")  # group b takes its radius from robot:
    dropout = _raised(lambda: w.add_robots([[0.0, 9.0]], [0.25], [2.0], [4.0], [32], [0], [[5.0, 0.0]], [2.0],
                                           models={"sensing.ray_dropout": [2.0]}))
    assert dropout.index == 2 and dropout.field == "sensing.ray_dropout"
    assert key_path(s, t, dropout) == ("groups", 1, "sensing", "ray_dropout")
    crowded = _core.World(dt=0.03, threads=1)
    crowded.add_robot((0.0, 0.0), (5.0, 0.0))
    crowded.add_robot((0.1, 0.0), (5.0, 0.0))  # robot 1 (group a's second) placed onto robot 0
    overlap = _raised(crowded.check_start)
    assert overlap.index == 1 and key_path(s, t, overlap) == ("groups", 0, "start", "positions", 1)
    wall = _raised(lambda: _core.World().add_wall([(0.0, 5.0)], 0.2))
    assert key_path(s, t, wall) == ("obstacles", 0, "circle")  # points is not a circle's key
    box = _core.World()
    box.add_circle((0.0, 0.0), 1.0)
    thin = _raised(lambda: box.add_wall([(0.0, 5.0)], 0.001))
    assert key_path(s, t, thin) == ("obstacles", 1, "box")
    assert key_path(s, t, _raised(lambda: _core.World(record_every=-1))) == ("world", "record_every")
    boxed = _core.World()
    boxed.add_circle((0.0, 0.0), 1.0)
    flat = _raised(lambda: boxed.add_box((10.0, 8.0), (1.0, 0.001)))  # obstacles[1] is the scenario's box
    assert (flat.what, flat.index, flat.field) == ("obstacle", 1, "size")
    assert str(flat) == f"obstacles[1]: {flat.reason}"
    assert key_path(s, t, flat) == ("obstacles", 1, "box", "size")
    nan = _raised(lambda: _core.World().add_box((0.0, float("nan")), (1.0, 1.0)))
    assert (nan.index, nan.field, str(nan)) == (0, "center", "obstacles[0]: centre must be finite")


def test_the_loader_reports_the_engines_float32_check_at_the_obstacle():
    far = {**SCENE, "obstacles": [{"circle": {"center": [10, 0], "radius": 1}},
                                  {"box": {"center": [9.99e5, 9.99e5], "size": [0.02, 0.02]}}]}
    with pytest.raises(swarmnav.ScenarioError) as info:
        swarmnav.parse_scenario(far)
    assert info.value.path == ("obstacles", 1, "box")
    assert "float32, whose coordinates are 0.0625 m apart" in info.value.reason
    assert info.value.reason.endswith("enlarge it or move it closer to the origin")


def test_the_loaders_start_verdict_is_the_engines():
    """The loader asks World.check_start: robots touching as a layout writes it (-0.9 - -1.4 is
    0.49999999999999994 in double, radii 0.25 + 0.25) load and build; a micrometre closer, the
    loader refuses them as the engine would, at the later robot's key path."""
    from swarmnav.world import build_world

    def two(x):
        return {**SCENE, "groups": [{"name": "a", "count": 2, "target": [20, 0],
                                     "start": {"positions": [[-1.4, 0], [x, 0]]}}], "obstacles": []}

    assert -0.9 - -1.4 < 0.5
    build_world(swarmnav.parse_scenario(two(-0.9)))
    with pytest.raises(swarmnav.ScenarioError) as info:
        swarmnav.parse_scenario(two(-0.9 - 1e-6))
    assert info.value.path == ("groups", 0, "start", "positions", 1)
    assert info.value.reason.startswith("robot 1 of group 'a' at (-0.90, 0.00) overlaps robot 0 of group 'a'")


def test_the_robot_defaults_are_the_engines_to_check_too():
    """Robot settings have the engine's ranges alone (the schema checks their type): a bad
    ``robot:`` default is refused at its key even when every group sets its own value; a default
    speed too high for dt harms no robot when no group takes it; the engine's ray range (to 4096)
    is the scenario's."""
    own = {**SCENE, "groups": [{**g, "radius": 0.3, "max_speed": 1.0} for g in SCENE["groups"]]}
    with pytest.raises(swarmnav.ScenarioError) as info:
        swarmnav.parse_scenario({**own, "robot": {"radius": 0.001}})
    assert info.value.path == ("robot", "radius") and info.value.reason == "radius must be >= 0.01 m (got 0.001)"
    swarmnav.parse_scenario({**own, "robot": {"max_speed": 100.0}})  # 3 m per step: no group's robots
    with pytest.raises(swarmnav.ScenarioError) as info:
        swarmnav.parse_scenario({**SCENE, "robot": {"max_speed": 100.0}})
    assert info.value.path == ("world", "dt") and info.value.reason.endswith("(group 'a')")
    assert "use dt < 0.0025 s" in info.value.reason
    assert swarmnav.parse_scenario({**SCENE, "robot": {"rays": 2000}}).robot_table().rays[0] == 2000


def test_a_start_out_of_range_is_the_engines_verdict():
    """The engine takes positions strictly inside ±1e6 m; a grid that puts a robot at exactly
    1e6 m is refused at load (it used to load and then fail when the world was built)."""
    far = {**SCENE, "obstacles": [], "groups": [{"name": "a", "count": 3, "target": [0, 0],
                                                 "start": {"grid": {"center": [999999, 0], "spacing": 1,
                                                                    "columns": 3}}}]}
    with pytest.raises(swarmnav.ScenarioError) as info:
        swarmnav.parse_scenario(far)
    assert info.value.path == ("groups", 0, "start")
    assert info.value.reason.startswith("robot 2 of group 'a' at (1000000.00, 0.00): position")
    assert info.value.reason.endswith("is not finite or beyond ±1e6 m")
