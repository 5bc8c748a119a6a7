"""The checks the engine makes itself, asked of it once instead of written again here: each robot
setting and model (radius, speeds, rays, ``max_speed * dt`` against the radius, ...), the time
step, obstacle shapes as Box2D stores them (float32), and the start overlaps (robot against
obstacle and robot against robot). The loader asks a small engine world that is never stepped;
``world.py`` builds the real one with the same mapping. An engine error
(``swarmnav._core.EngineError``: what, index, field, reason, other_what, other_index) becomes a
``ScenarioError`` at the scenario's key path. Without the engine (not built yet) these checks wait
for the engine at the start of the run."""
from __future__ import annotations

import math
from types import ModuleType
from typing import Any, Optional

import numpy as np

from .errors import ScenarioError
from .placement import describe_robot
from .robot_models import robot_models
from .schema import ROBOT_KEYS, RobotTable, Scenario


def engine() -> Optional[ModuleType]:
    """The compiled engine, or None when it is not built (the loader then leaves its checks to the run)."""
    try:
        from swarmnav import _core
    except ImportError:
        return None
    return _core if hasattr(_core, "EngineError") else None  # not a stand-in listing kinds alone


def add_obstacles(world: Any, scenario: Scenario) -> None:
    """Adds the scenario's obstacles to an engine world, each named by its key path."""
    for spec in scenario.obstacle_specs():
        name = f"obstacles[{spec['index']}] ({spec['kind']})"
        if spec["kind"] == "circle":
            world.add_circle(spec["center"], spec["radius"], name)
        elif spec["kind"] == "polygon":
            world.add_polygon(np.asarray(spec["points"], float), name)
        else:
            world.add_wall(np.asarray(spec["points"], float), spec["thickness"], name)


def _add_obstacles_as_written(world: Any, scenario: Scenario) -> None:
    """Adds the obstacles to the check world as the file gives them: a box as a box (the engine's
    own size check), a polygon's points in the file's order (so that the engine's ``points[i]`` is
    the file's), the angle in radians. The run's world (add_obstacles) takes the same shapes in the
    normalised form (boxes as corner polygons, counter-clockwise); check_starts asks that one."""
    for index, obstacle in enumerate(scenario.obstacles):
        name, shape = f"obstacles[{index}] ({obstacle.kind})", obstacle.shape
        if obstacle.kind == "circle":
            world.add_circle(shape.center, shape.radius, name)
        elif obstacle.kind == "box":
            world.add_box(shape.center, shape.size, math.radians(shape.angle), name)
        else:  # an empty list too: the engine counts its points
            points = np.asarray(shape.points, float).reshape(-1, 2)
            if obstacle.kind == "polygon":
                world.add_polygon(points, name)
            else:
                world.add_wall(points, shape.thickness, name)


def add_robots(world: Any, scenario: Scenario, t: RobotTable) -> None:
    """Adds the robots of table ``t`` (their models from the scenario's groups) to an engine world."""
    world.add_robots(t.position, t.radius, t.max_speed, t.vision_radius, t.rays.astype(np.int32),
                     t.group.astype(np.int32), t.target, t.goal_radius, models=robot_models(scenario, t.group))


def _group_key(scenario: Scenario, g: int, key: str) -> tuple:
    """groups[g].key, or robot.key when the group takes the value from the ``robot:`` defaults."""
    groups = (scenario._doc or {}).get("groups")
    own = groups[g] if isinstance(groups, list) and g < len(groups) and isinstance(groups[g], dict) else None
    if key in ROBOT_KEYS and own is not None and key not in own:
        return ("robot", key)
    return ("groups", g, *key.split("."))


def key_path(scenario: Scenario, table: Optional[RobotTable], exc: Any) -> tuple:
    """The scenario key path of an engine error: an obstacle's entry (and the field, when it is one
    of that entry's keys), a robot's group (its start, for the start position), a world setting."""
    what, index, field = exc.what, int(exc.index), str(exc.field)
    if what == "obstacle" and 0 <= index < len(scenario.obstacles):
        kind = scenario.obstacles[index].kind
        shape = getattr(scenario.obstacles[index], kind, None)
        keys = set(type(shape).model_fields) if shape is not None else set()
        return ("obstacles", index, kind) + ((field,) if field in keys else ())
    if what == "robot" and table is not None and 0 <= index < len(table.group):
        if field in ("", "position"):
            return describe_robot(scenario, table, index)[0]
        if field == "dt":
            return ("world", "dt")
        return _group_key(scenario, int(table.group[index]), field)
    if what == "world" and field:
        return ("world", field)
    return ()


def _reason(scenario: Scenario, table: Optional[RobotTable], exc: Any) -> str:
    """The engine's reason; a start overlap in the scenario's words (robot k of group 'name')."""
    reason = str(exc.reason)
    index, other, other_what = int(exc.index), int(getattr(exc, "other_index", -1)), getattr(exc, "other_what", "")
    if table is None or exc.what != "robot" or not 0 <= index < len(table.group):
        return reason
    if other_what == "robot" and 0 <= other < len(table.group):
        who, them = describe_robot(scenario, table, index)[1], describe_robot(scenario, table, other)[1]
        gap = float(np.hypot(*(table.position[index] - table.position[other])))
        reach = float(table.radius[index] + table.radius[other])
        return f"{who} overlaps {them} (centres {gap:.3g} m apart, radii sum {reach:.3g} m)"
    if other_what == "obstacle" and 0 <= other < len(scenario.obstacles):
        who = describe_robot(scenario, table, index)[1]
        return f"{who} overlaps obstacles[{other}] ({scenario.obstacles[other].kind})"
    if exc.field == "dt":  # world.dt names no group: say whose robots it is too large for
        return f"{reason} (group {scenario.groups[int(table.group[index])].name!r})"
    if exc.field == "position":  # a start the layout put out of range: which robot
        return f"{describe_robot(scenario, table, index)[1]}: {reason}"
    return reason


def scenario_error(scenario: Scenario, table: Optional[RobotTable], exc: Any) -> ScenarioError:
    """The engine's error as a ScenarioError at its key path (the engine's one-line reason)."""
    return ScenarioError(scenario.source, key_path(scenario, table, exc), _reason(scenario, table, exc))


def _group_table(scenario: Scenario) -> RobotTable:
    """One robot per group, at the origin, with the group's settings (for the settings' checks)."""
    gs = scenario.groups
    return RobotTable(position=np.zeros((len(gs), 2)), radius=np.array([g.radius for g in gs], float),
                      max_speed=np.array([g.max_speed for g in gs], float),
                      vision_radius=np.array([g.vision_radius for g in gs], float),
                      rays=np.array([g.rays for g in gs], np.int64), group=np.arange(len(gs), dtype=np.int64),
                      target=np.array([g.target for g in gs], float),
                      goal_radius=np.array([g.goal_radius for g in gs], float))


def check_settings(scenario: Scenario) -> None:
    """The time step, every group's robot settings and models, every obstacle (its shape: a
    circle's radius, a box's size, a polygon's 3 to 8 convex points, a wall's points and thickness,
    and the same shape in float32), the ``robot:`` defaults: as the engine takes them, before any
    robot is placed. The schema checks the obstacles' types alone: the loader asks this before any
    other check reads the shapes."""
    core = engine()
    if core is None:
        return
    table = _group_table(scenario)
    try:
        world = core.World(dt=scenario.world.dt, threads=1, record_every=0)
        _add_obstacles_as_written(world, scenario)
        add_robots(world, scenario, table)
    except core.EngineError as exc:
        raise scenario_error(scenario, table, exc) from None
    r = scenario.robot  # the robot: defaults too, when every group sets its own
    try:
        world.add_robot((0.0, 0.0), (0.0, 0.0), radius=r.radius, max_speed=r.max_speed,
                        vision_radius=r.vision_radius, rays=r.rays)
    except core.EngineError as exc:
        if exc.field != "dt":  # a step too long for defaults no group takes harms no robot
            raise ScenarioError(scenario.source, ("robot", str(exc.field)), str(exc.reason)) from None


def check_starts(scenario: Scenario, table: RobotTable) -> None:
    """The placed robots as the engine takes them: in range, and apart from the obstacles and from
    each other at the start (World.check_start; nothing is stepped)."""
    core = engine()
    if core is None:
        return
    try:
        world = core.World(dt=scenario.world.dt, threads=1, record_every=0)
        add_obstacles(world, scenario)
        add_robots(world, scenario, table)
        world.check_start()
    except core.EngineError as exc:
        raise scenario_error(scenario, table, exc) from None


__all__ = ["add_obstacles", "add_robots", "check_settings", "check_starts", "engine", "key_path", "scenario_error"]
