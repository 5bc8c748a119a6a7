"""Tests for the scenario loader (swarmnav.scenario) and its geometry helpers.

No engine needed: where the loader would ask ``swarmnav._core`` for the controller's
parameters, the tests put a stand-in module in its place (or make the import fail).
"""

from __future__ import annotations

import json
import math
import pickle
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from swarmnav.scenario import geometry
from swarmnav import scenario as scenario_module
from swarmnav.scenario import ScenarioError, load_scenario, parse_scenario

from support.scenario_documents import DELETE, base_doc, edited

REPO = Path(__file__).resolve().parents[3]

# --- the examples of SPEC section 6 -----------------------------------------------------

# Verbatim (comments trimmed). As one document it is not valid: the polygon example
# [[0, 0], [2, 0], [1, 2]] sits on the grid's robots; see test_spec_document_as_written.
SPEC_DOCUMENT = """
name: paper-wall                # required
description: free text          # optional
world:
  dt: 0.03                      # s, > 0
  duration: 120                 # s, time limit for the run
  seed: 0                       # every random choice derives from it
robot:                          # defaults shared by all groups; a group may override any
  radius: 0.25
  max_speed: 2.0
  vision_radius: 4.0
  rays: 32
groups:                         # one or more; each group has its own target
  - name: swarm
    count: 9
    target: [35, 0]
    goal_radius: 2.0
    start:                      # exactly one of: grid, positions, random
      grid: {center: [0, 0], spacing: 2.0, columns: 3}
      jitter: 0.3
obstacles:                      # any number, each one of:
  - circle: {center: [24, 4], radius: 1.5}
  - box: {center: [15, 0], size: [0.5, 12], angle: 0}          # angle in degrees
  - polygon: {points: [[0, 0], [2, 0], [1, 2]]}                 # convex, <= 8 vertices
  - wall: {points: [[-7, 5], [-13, 5], [-13, -5], [-7, -5]], thickness: 0.4}  # polyline
controller:                     # overrides of controller parameters, by documented name
  d_formation: 4.0
"""

SPEC_STARTS = {
    "grid": "grid: {center: [0, 0], spacing: 2.0, columns: 3}",
    "positions": "positions: [[0, 0], [2, 0]]",
    "random": "random: {center: [0, 0], size: [8, 8], min_separation: 1.0}",
}


def spec_doc_with_start(start_line: str, count: int) -> str:
    """The SPEC example with another start line, and without the obstacles that would
    sit on the start positions (the obstacles are tested on their own)."""
    text = SPEC_DOCUMENT.replace("grid: {center: [0, 0], spacing: 2.0, columns: 3}", start_line)
    text = text.replace("count: 9", f"count: {count}")
    return text.split("obstacles:")[0] + "controller:\n  d_formation: 4.0\n"


def test_spec_start_examples_are_accepted(no_engine):
    for kind, count in (("grid", 9), ("positions", 2), ("random", 9)):
        s = parse_scenario(yaml.safe_load(spec_doc_with_start(SPEC_STARTS[kind], count)))
        assert s.groups[0].start.kind == kind
        assert len(s.robot_table()) == count
        assert s.controller == {"d_formation": 4.0}


def test_spec_obstacle_examples_are_accepted(no_engine):
    s = parse_scenario(yaml.safe_load(SPEC_DOCUMENT), overrides=["groups[0].start.grid.center=[-30, 0]"])
    assert [o.kind for o in s.obstacles] == ["circle", "box", "polygon", "wall"]
    assert [spec["kind"] for spec in s.obstacle_specs()] == ["circle", "polygon", "polygon", "wall"]
    assert s.name == "paper-wall" and s.description == "free text"
    assert s.world.dt == 0.03 and s.world.duration == 120 and s.world.seed == 0


def test_spec_document_as_written():
    # The example's polygon covers the grid's corner robot at (0, 0): the engine's start check
    # rejects it (asked by the loader, nothing stepped), naming the robot by its group.
    with pytest.raises(ScenarioError) as info:
        parse_scenario(yaml.safe_load(SPEC_DOCUMENT))
    assert info.value.path == ("groups", 0, "start")
    assert "of group 'swarm'" in info.value.reason and "overlaps obstacles[2] (polygon)" in info.value.reason


# --- a small valid document, and bad variants of it ---------------------------------------


def test_defaults():
    s = parse_scenario({"name": "d", "groups": [{"name": "g", "count": 1, "target": [5, 0],
                                                 "start": {"positions": [[0, 0]]}}]})  # fmt: skip
    assert s.world.model_dump() == {
        "dt": 0.03, "duration": 120.0, "seed": 0, "threads": None, "record_every": 1,
        "line_of_sight": True, "max_record_bytes": 4 * 2**30, "max_memory_bytes": None,
    }  # fmt: skip
    assert s.robot.model_dump() == {"radius": 0.25, "max_speed": 2.0, "vision_radius": 4.0, "rays": 32,
                                    "kinematics": "holonomic", "max_angular_speed": 6.0, "wheel_base": 0.0,
                                    "lookahead": 0.0}  # fmt: skip
    assert s.sensing.model_dump()["field_of_view"] == 360.0 and not any(
        v for k, v in s.sensing.model_dump().items() if k != "field_of_view")  # every sensor model off
    assert not any(s.actuation.model_dump().values())
    group = s.groups[0]
    assert (group.goal_radius, group.start.jitter) == (2.0, 0.0)
    assert (group.radius, group.max_speed, group.vision_radius, group.rays) == (0.25, 2.0, 4.0, 32)
    assert s.obstacles == [] and s.controller == {} and s.version == 1 and s.description is None
    assert s.source == "<dict>"


Y = yaml.safe_load  # YAML's own reading of a value: Y("1e3") is the text "1e3"
GRID = {"grid": {"center": [0, 0], "spacing": 2, "columns": 3}}
FAR = [[30, 10], [32, 10], [32, 12], [30, 12]]  # a square well away from robots and target
NINE_GON = [[31 + math.cos(a), 11 + math.sin(a)] for a in np.linspace(0, 2 * math.pi, 9, endpoint=False)]

BAD_DOCUMENTS = [
    # (id, edits, key path, reason substring)
    ("unknown-top-key", {("obstacle",): []}, "obstacle", "unknown key 'obstacle' (did you mean 'obstacles'?)"),
    ("misspelt-group-key", {("groups", 0, "strat"): GRID, ("groups", 0, "start"): DELETE},
     "groups[0].strat", "did you mean 'start'?"),
    ("misspelt-world-key", {("world", "sede"): 3}, "world.sede", "did you mean 'seed'?"),
    ("missing-name", {("name",): DELETE}, "name", "required key is missing"),
    ("missing-target", {("groups", 0, "target"): DELETE}, "groups[0].target", "missing"),
    ("name-not-text", {("name",): 123}, "name", "expected text, got the number 123"),
    ("name-empty", {("name",): " "}, "name", "must not be empty"),
    ("count-text", {("groups", 0, "count"): "nine"}, "groups[0].count", "expected an integer"),
    ("dt-1e3", {("world", "dt"): Y("1e3")}, "world.dt", "write 1.0e+3 or 1000"),
    ("dt-1.0e3", {("world", "dt"): Y("1.0e3")}, "world.dt", "write 1.0e+3 or 1000"),
    ("dt-5e-3", {("world", "dt"): Y("5e-3")}, "world.dt", "write 5.0e-3 or 0.005"),
    ("max-speed-no", {("robot",): {"max_speed": Y("no")}}, "robot.max_speed", "got the boolean false"),
    ("count-yes", {("groups", 0, "count"): Y("yes")}, "groups[0].count", "boolean true"),
    ("dt-nan", {("world", "dt"): Y(".nan")}, "world.dt", "must be a finite number (got .nan)"),
    ("radius-inf", {("robot",): {"radius": Y(".inf")}}, "robot.radius", "finite number (got .inf)"),
    ("target-nan", {("groups", 0, "target"): [Y(".nan"), 0]}, "groups[0].target[0]", "finite"),
    ("radius-zero", {("robot",): {"radius": 0}}, "robot.radius", "radius must be >= 0.01 m (got 0)"),
    ("group-radius-negative", {("groups", 0, "radius"): -0.5}, "groups[0].radius",
     "radius must be >= 0.01 m (got -0.5)"),
    ("speed-zero", {("robot",): {"max_speed": 0}}, "robot.max_speed", "max_speed must be > 0 (got 0)"),
    ("vision-negative", {("groups", 0, "vision_radius"): -4}, "groups[0].vision_radius", "must be > 0 (got -4)"),
    ("rays-too-few", {("robot",): {"rays": 2}}, "robot.rays", "rays must be 3 to 4096 (got 2)"),
    ("rays-too-many", {("robot",): {"rays": 5000}}, "robot.rays", "rays must be 3 to 4096 (got 5000)"),
    ("rays-beyond-int32", {("robot",): {"rays": 2**40}}, "robot.rays", "must be <= 2.14748e+09 (got 1099511627776)"),
    ("rays-float", {("robot",): {"rays": 32.0}}, "robot.rays", "expected an integer, got the number 32.0: write 32"),
    ("dt-zero", {("world", "dt"): 0}, "world.dt", "must be > 0 (got 0)"),
    ("duration-negative", {("world", "duration"): -1}, "world.duration", "must be > 0 (got -1)"),
    ("duration-below-a-step", {("world", "duration"): 0.01}, "world.duration", "shorter than one step"),
    ("goal-radius-zero", {("groups", 0, "goal_radius"): 0}, "groups[0].goal_radius", "must be > 0 (got 0)"),
    ("count-zero", {("groups", 0, "count"): 0}, "groups[0].count", "must be >= 1 (got 0)"),
    ("spacing-negative", {("groups", 0, "start", "grid", "spacing"): -1},
     "groups[0].start.grid.spacing", "must be > 0 (got -1)"),
    ("columns-zero", {("groups", 0, "start", "grid", "columns"): 0}, "groups[0].start.grid.columns", ">= 1"),
    ("jitter-negative", {("groups", 0, "start", "jitter"): -0.1}, "groups[0].start.jitter", "must be >= 0"),
    ("target-three-numbers", {("groups", 0, "target"): [1, 2, 3]}, "groups[0].target",
     "expected a point [x, y], got 3 items"),
    ("target-far-away", {("groups", 0, "target"): [1e7, 0]}, "groups[0].target[0]", "within ±1e6 m"),
    ("start-two-kinds", {("groups", 0, "start", "positions"): [[0, 0]]}, "groups[0].start",
     "exactly one of grid, positions, random (got grid, positions)"),
    ("start-no-kind", {("groups", 0, "start"): {"jitter": 0.1}}, "groups[0].start", "(got none)"),
    ("positions-length", {("groups", 0, "start"): {"positions": [[0, 0], [2, 0]]}},
     "groups[0].start.positions", "has 2 positions but the group's count is 9"),
    ("random-separation-below-diameter",
     {("groups", 0, "start"): {"random": {"center": [0, 0], "size": [20, 20], "min_separation": 0.3}}},
     "groups[0].start.random.min_separation", "at least twice the robot radius"),
    ("random-no-room",
     {("groups", 0, "start"): {"random": {"center": [0, 0], "size": [2, 2], "min_separation": 1.0}}},
     "groups[0].start.random", "cannot place 9 robots"),
    ("polygon-2-points", {("obstacles",): [{"polygon": {"points": FAR[:2]}}]},
     "obstacles[0].polygon.points", "3 to 8 points (got 2)"),
    ("polygon-9-points", {("obstacles",): [{"polygon": {"points": NINE_GON}}]},
     "obstacles[0].polygon.points",
     "a polygon needs 3 to 8 points (got 9); Box2D allows at most 8, split larger shapes into several polygons"),
    ("polygon-collinear", {("obstacles",): [{"polygon": {"points": [[30, 10], [31, 10], [32, 10], [31, 12]]}}]},
     "obstacles[0].polygon.points", "points[1] (31, 10) is collinear"),
    ("polygon-duplicate", {("obstacles",): [{"polygon": {"points": [[30, 10], [32, 10], [32.002, 10.002], [31, 12]]}}]},
     "obstacles[0].polygon.points", "count as duplicates"),
    ("polygon-non-convex",
     {("obstacles",): [{"polygon": {"points": [[30, 10], [34, 10], [32, 11], [34, 12], [30, 12]]}}]},
     "obstacles[0].polygon.points", "not convex"),
    ("polygon-self-intersecting", {("obstacles",): [{"polygon": {"points": [[30, 10], [32, 12], [32, 10], [30, 12]]}}]},
     "obstacles[0].polygon.points", "the polygon is self-intersecting: edge 0 crosses edge 2"),
    ("wall-one-point", {("obstacles",): [{"wall": {"points": [[30, 10]]}}]},
     "obstacles[0].wall.points", "at least 2 points (got 1)"),
    ("wall-points-too-close", {("obstacles",): [{"wall": {"points": [[30, 10], [30.001, 10]]}}]},
     "obstacles[0].wall.points",
     "points[0] and points[1] are 0.001 m apart; consecutive wall points must be at least 0.005 m apart"),
    # the shapes' thresholds are the engine's: 1 cm for a box side and a wall's thickness, 5 mm for a radius
    ("wall-thickness-below-1cm", {("obstacles",): [{"wall": {"points": FAR, "thickness": 0.007}}]},
     "obstacles[0].wall.thickness", "thickness must be finite and at least 0.01 m (got 0.007)"),
    ("box-side-below-1cm", {("obstacles",): [{"box": {"center": [30, 10], "size": [0.007, 1]}}]},
     "obstacles[0].box.size", "size must be at least 0.01 m on each side (got 0.007 x 1)"),
    ("circle-radius-below-5mm", {("obstacles",): [{"circle": {"center": [30, 10], "radius": 0.004}}]},
     "obstacles[0].circle.radius", "radius must be finite and at least 0.005 m (got 0.004)"),
    # a concave pentagon: the notch (32, 11) turns right between (34, 10) and (34, 12)
    ("polygon-reflex-point",
     {("obstacles",): [{"polygon": {"points": [[30, 10], [34, 10], [32, 11], [34, 12], [30, 12]]}}]},
     "obstacles[0].polygon.points",
     "the polygon is not convex (it turns the other way at points[2] (32, 11)): split it into convex polygons"),
    # the same notch written clockwise: the engine names the file's index (3), not the reversed one (1)
    ("polygon-reflex-point-clockwise",
     {("obstacles",): [{"polygon": {"points": [[30, 10], [30, 12], [34, 12], [32, 11], [34, 10]]}}]},
     "obstacles[0].polygon.points", "turns the other way at points[3] (32, 11)"),
    # the second obstacle's problem names the second obstacle
    ("polygon-second-obstacle",
     {("obstacles",): [{"circle": {"center": [30, -10], "radius": 1}},
                       {"polygon": {"points": [[30, 10], [31, 10], [32, 10], [31, 12]]}}]},
     "obstacles[1].polygon.points",
     "points[1] (31, 10) is collinear with its neighbours points[0] and points[2]: remove it"),
    ("wall-thickness-zero", {("obstacles",): [{"wall": {"points": FAR, "thickness": 0}}]},
     "obstacles[0].wall.thickness", "thickness must be finite and at least 0.01 m (got 0)"),
    ("box-size-zero", {("obstacles",): [{"box": {"center": [30, 10], "size": [0, 1]}}]},
     "obstacles[0].box.size", "size must be at least 0.01 m on each side (got 0 x 1)"),
    ("circle-radius-negative", {("obstacles",): [{"circle": {"center": [30, 10], "radius": -1}}]},
     "obstacles[0].circle.radius", "radius must be finite and at least 0.005 m (got -1)"),
    ("obstacle-two-kinds",
     {("obstacles",): [{"circle": {"center": [30, 10], "radius": 1}, "box": {"center": [30, -10], "size": [1, 1]}}]},
     "obstacles[0]", "exactly one of circle, box, polygon, wall (got circle, box)"),
    ("obstacle-unknown-kind", {("obstacles",): [{"sphere": {"center": [30, 10]}}]},
     "obstacles[0].sphere", "allowed here: circle, box, polygon, wall"),
    ("obstacles-not-a-list", {("obstacles",): {"circle": {"center": [30, 10], "radius": 1}}},
     "obstacles", "expected a list, got a mapping"),
    ("robots-overlap", {("groups", 0, "start", "grid", "spacing"): 0.4}, "groups[0].start",
     "robot 1 of group 'swarm' at (0.00, -0.40) overlaps robot 0 of group 'swarm' at (-0.40, -0.40)"),
    ("robots-overlap-positions", {("groups", 0, "count"): 2, ("groups", 0, "start"): {"positions": [[0, 0], [0.3, 0]]}},
     "groups[0].start.positions[1]", "overlaps robot 0"),
    ("robot-inside-obstacle", {("obstacles",): [{"circle": {"center": [0, 0], "radius": 0.5}}]}, "groups[0].start",
     "robot 4 of group 'swarm' at (0.00, 0.00) overlaps obstacles[0] (circle)"),
    ("robot-touches-wall", {("obstacles",): [{"wall": {"points": [[-5, 2.3], [5, 2.3]], "thickness": 0.2}}]},
     "groups[0].start", "robot 6 of group 'swarm' at (-2.00, 2.00) overlaps obstacles[0] (wall)"),
    ("target-inside-obstacle", {("obstacles",): [{"box": {"center": [20, 0], "size": [1, 1]}}]},
     "groups[0].target", "target (20.00, 0.00) of group 'swarm' is inside obstacles[0] (box)"),
    ("empty-groups", {("groups",): []}, "groups", "needs at least one group"),
    ("groups-not-a-list", {("groups",): {"name": "swarm"}}, "groups", "expected a list, got a mapping"),
    ("group-not-a-mapping", {("groups",): ["swarm"]}, "groups[0]", "expected a mapping"),
    ("duplicate-group-name", {("groups", 1): {"name": "swarm", "count": 1, "target": [20, 0],
                                              "start": {"positions": [[10, 10]]}}},
     "groups[1].name", "duplicate group name 'swarm' (also groups[0])"),
    ("seed-negative", {("world", "seed"): -1}, "world.seed", "must be >= 0 (got -1)"),
    ("seed-float", {("world", "seed"): 4.5}, "world.seed", "expected an integer, got the number 4.5"),
    ("threads-zero", {("world", "threads"): 0}, "world.threads", "must be >= 1"),
    ("record-every-zero", {("world", "record_every"): 0}, "world.record_every", "must be >= 1"),
    ("line-of-sight-number", {("world", "line_of_sight"): 1}, "world.line_of_sight", "expected true or false"),
    ("world-not-a-mapping", {("world",): 5}, "world", "expected a mapping (key: value), got the number 5"),
    ("dt-too-large", {("world", "dt"): 0.2}, "world.dt", "moves 0.4 m per step, not less than its radius 0.25 m"),
    ("dt-too-large-for-a-group", {("groups", 0, "max_speed"): 10}, "world.dt", "use dt < 0.025 s"),
    ("recording-too-large", {("world", "duration"): 1e6, ("world", "max_record_bytes"): 10**9},
     "world.record_every", "set world.record_every to at least 10"),
    ("version-2", {("version",): 2}, "version", "unsupported schema version 2"),
    ("controller-nan", {("controller",): {"d_formation": Y(".nan")}}, "controller.d_formation", "finite"),
    ("controller-1e3", {("controller",): {"d_formation": Y("4e0")}}, "controller.d_formation", "write 4.0e+0 or 4"),
    ("controller-list", {("controller",): {"d_formation": [4]}}, "controller.d_formation", "got a list"),
]  # fmt: skip


#: The documents only the engine refuses (the loader asks it: scenario/engine_check.py, and it
#: counts the recording's bytes): without the engine they load, and the run refuses them.
ENGINE_CHECKED = {"robots-overlap", "robots-overlap-positions", "robot-inside-obstacle", "robot-touches-wall",
                  "dt-too-large", "dt-too-large-for-a-group", "recording-too-large", "radius-zero",
                  "group-radius-negative", "speed-zero", "vision-negative", "rays-too-few", "rays-too-many",
                  "goal-radius-zero", "polygon-2-points", "polygon-9-points", "polygon-collinear", "polygon-duplicate",
                  "polygon-non-convex", "polygon-self-intersecting", "wall-one-point", "wall-points-too-close",
                  "wall-thickness-zero", "box-size-zero", "circle-radius-negative", "wall-thickness-below-1cm",
                  "box-side-below-1cm", "circle-radius-below-5mm", "polygon-reflex-point",
                  "polygon-reflex-point-clockwise", "polygon-second-obstacle"}


def _bad(engine_checked):
    cases = [c for c in BAD_DOCUMENTS if (c[0] in ENGINE_CHECKED) == engine_checked]
    return pytest.mark.parametrize(("edits", "path", "reason"), [c[1:] for c in cases], ids=[c[0] for c in cases])


def _refused(edits, path, reason):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(edited(edits), source="bad.yaml")
    err = info.value
    assert str(err).startswith(f"bad.yaml: {path}: "), str(err)
    assert reason in err.reason, str(err)
    assert err.source == "bad.yaml" and scenario_module.format_path(err.path) == path


@_bad(engine_checked=False)
def test_bad_document(no_engine, edits, path, reason):
    _refused(edits, path, reason)


@_bad(engine_checked=True)
def test_bad_document_the_engine_refuses(edits, path, reason):
    _refused(edits, path, reason)


@_bad(engine_checked=True)
def test_engine_checks_wait_for_the_engine(no_engine, edits, path, reason):
    parse_scenario(edited(edits), source="bad.yaml")  # loads: World.check_start and the rest come with the run


def test_there_are_enough_bad_documents():
    assert len(BAD_DOCUMENTS) >= 25


def test_yaml_spellings_through_a_file(tmp_path, no_engine):
    f = tmp_path / "s.yaml"
    rest = yaml.safe_dump({k: v for k, v in base_doc().items() if k != "world"})
    for snippet, path, reason in [
        ("world: {dt: 1e3}", "world.dt", "write 1.0e+3 or 1000"),
        ("robot: {max_speed: no}", "robot.max_speed", "boolean false"),
        ("robot: {radius: .nan}", "robot.radius", "finite"),
        ("robot: {vision_radius: .inf}", "robot.vision_radius", "finite"),
    ]:
        f.write_text(rest + snippet + "\n")
        with pytest.raises(ScenarioError) as info:
            load_scenario(f)
        assert str(info.value).startswith(f"{f}: {path}: ") and reason in info.value.reason
    f.write_text(rest + "world: {dt: 1.0e-2}\n")
    assert load_scenario(f).world.dt == 0.01  # the YAML 1.1 spelling of an exponent works


def test_ints_are_accepted_as_floats_but_not_bools():
    s = parse_scenario(edited({("world", "duration"): 60, ("robot",): {"radius": 1, "max_speed": 2}}))
    assert isinstance(s.world.duration, float) and isinstance(s.robot.radius, float)
    with pytest.raises(ScenarioError, match="boolean true"):
        parse_scenario(edited({("robot",): {"radius": True}}))


def test_several_problems_are_listed():
    with pytest.raises(ScenarioError) as info:
        parse_scenario(edited({("world", "dt"): 0, ("world", "seed"): -1}), source="x.yaml")
    assert str(info.value).splitlines() == [
        "x.yaml: world.dt: must be > 0 (got 0)",
        "  also world.seed: must be >= 0 (got -1)",
    ]


def test_error_is_a_picklable_value_error():
    err = ScenarioError("a.yaml", ("groups", 0, "start", "grid", "spacing"), "must be > 0 (got -1)")
    assert isinstance(err, ValueError)
    assert str(err) == "a.yaml: groups[0].start.grid.spacing: must be > 0 (got -1)"
    again = pickle.loads(pickle.dumps(err))
    assert (again.source, again.path, again.reason, str(again)) == (err.source, err.path, err.reason, str(err))


# --- file-level errors --------------------------------------------------------------------


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match=r"nope\.yaml: cannot read the scenario file: No such file"):
        load_scenario(tmp_path / "nope.yaml")


def test_directory_and_binary_file(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path)
    (tmp_path / "bin.yaml").write_bytes(b"name: \xff\xfe\n")
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "bin.yaml")


def test_yaml_syntax_error_names_the_line(tmp_path):
    f = tmp_path / "broken.yaml"
    f.write_text("name: x\ngroups:\n  - name: a\n    count: [1, 2\n    target: [0, 0]\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    assert info.value.source == str(f) and info.value.path == ()
    assert info.value.reason.startswith("YAML syntax error at line 5, column 11")


def test_duplicate_key_is_an_error(tmp_path):
    f = tmp_path / "dup.yaml"
    f.write_text("name: x\nworld:\n  dt: 0.03\n  dt: 0.05\n")
    with pytest.raises(ScenarioError, match=r"the key 'dt' is given twice \(first at line 3\)"):
        load_scenario(f)


@pytest.mark.parametrize(
    ("text", "got"), [("- a\n- b\n", "a list"), ("just text\n", "the text"), ("", "an empty document")]
)
def test_top_level_not_a_mapping(tmp_path, text, got):
    f = tmp_path / "top.yaml"
    f.write_text(text)
    with pytest.raises(ScenarioError, match=f"top level must be a mapping .*got {got}"):
        load_scenario(f)


def test_parse_rejects_non_mapping():
    with pytest.raises(ScenarioError, match="^<dict>: the top level must be a mapping"):
        parse_scenario(["name"])


# --- the scenario object ------------------------------------------------------------------


def two_group_doc() -> dict:
    return edited({
        ("groups", 0, "radius"): 0.3,
        ("groups", 1): {"name": "blue", "count": 2, "target": [-10, 5], "goal_radius": 1.0, "rays": 16,
                        "max_speed": 1.5, "start": {"positions": [[10, 10], [12, 10]]}},
        ("obstacles",): [{"circle": {"center": [6, 6], "radius": 1}},
                         {"box": {"center": [6, -6], "size": [2, 4], "angle": 90}},
                         {"polygon": {"points": [[-6, -6], [-6, -4], [-4, -4], [-4, -6]]}},  # clockwise
                         {"wall": {"points": [[-8, 8], [-8, 10], [-6, 10]], "thickness": 0.3}}],
        ("controller",): {"d_formation": 4},
    })  # fmt: skip


def test_robot_table(no_engine):
    t = parse_scenario(two_group_doc()).robot_table()
    assert len(t) == 11
    assert t.position.shape == (11, 2) and t.position.dtype == np.float64
    assert t.target.shape == (11, 2) and t.rays.dtype.kind == "i" and t.group.dtype.kind == "i"
    assert t.group.tolist() == [0] * 9 + [1] * 2
    assert t.radius.tolist() == [0.3] * 9 + [0.25] * 2
    assert t.max_speed.tolist() == [2.0] * 9 + [1.5] * 2
    assert t.vision_radius.tolist() == [4.0] * 11
    assert t.rays.tolist() == [32] * 9 + [16] * 2
    assert t.goal_radius.tolist() == [2.0] * 9 + [1.0] * 2
    assert t.target.tolist() == [[20, 0]] * 9 + [[-10, 5]] * 2
    assert t.position[9:].tolist() == [[10, 10], [12, 10]]


def test_robot_table_is_a_fresh_copy():
    s = parse_scenario(base_doc())
    s.robot_table().position[:] = 99
    assert s.robot_table().position.max() == 2


def test_obstacle_specs(no_engine):
    specs = parse_scenario(two_group_doc()).obstacle_specs()
    assert [spec["index"] for spec in specs] == [0, 1, 2, 3]
    assert specs[0] == {"kind": "circle", "center": (6.0, 6.0), "radius": 1.0, "index": 0}
    box = specs[1]
    assert box["kind"] == "polygon" and len(box["points"]) == 4
    np.testing.assert_allclose(box["points"], [[8, -7], [8, -5], [4, -5], [4, -7]], atol=1e-12)
    polygon = specs[2]
    assert polygon["points"] == [(-4.0, -6.0), (-4.0, -4.0), (-6.0, -4.0), (-6.0, -6.0)]
    for spec in specs[1:3]:
        assert geometry.signed_area(spec["points"]) > 0  # counter-clockwise
        assert all(isinstance(c, float) for p in spec["points"] for c in p)
    wall = {"kind": "wall", "points": [(-8.0, 8.0), (-8.0, 10.0), (-6.0, 10.0)], "thickness": 0.3, "index": 3}
    assert specs[3] == wall


def test_to_dict_round_trips(no_engine):
    s = parse_scenario(two_group_doc(), source="two.yaml")
    d = s.to_dict()
    assert json.loads(json.dumps(d)) == d
    again = parse_scenario(d)
    assert again == s and again.to_dict() == d
    np.testing.assert_array_equal(again.robot_table().position, s.robot_table().position)
    # Fully defaulted: every group carries its resolved robot keys; only the chosen start
    # and obstacle kinds appear.
    assert d["groups"][0]["radius"] == 0.3 and d["groups"][1]["vision_radius"] == 4.0
    assert d["groups"][1]["start"] == {"positions": [[10.0, 10.0], [12.0, 10.0]], "jitter": 0.0}
    assert [list(o) for o in d["obstacles"]] == [["circle"], ["box"], ["polygon"], ["wall"]]
    assert d["world"]["max_record_bytes"] == 4 * 2**30 and d["version"] == 1


def test_scenario_is_frozen():
    s = parse_scenario(base_doc())
    with pytest.raises(Exception):
        s.name = "other"
    with pytest.raises(Exception):
        s.world.dt = 1.0


def test_large_crowd_validates_quickly():
    n = 100_000
    doc = {"name": "crowd", "world": {"duration": 10, "record_every": 10},
           "groups": [{"name": "g", "count": n, "target": [400, 0], "start":
                       {"grid": {"center": [0, 0], "spacing": 0.6, "columns": 400}, "jitter": 0.04}}],
           "obstacles": [{"circle": {"center": [300, 0], "radius": 3}},
                         {"wall": {"points": [[200, -50], [200, 50]]}}]}  # fmt: skip
    t0 = time.perf_counter()
    assert len(parse_scenario(doc).robot_table()) == n
    doc["groups"][0]["start"]["grid"]["spacing"] = 0.51  # jitter now makes some overlap
    with pytest.raises(ScenarioError, match="overlaps robot"):
        parse_scenario(doc)
    assert time.perf_counter() - t0 < 10
