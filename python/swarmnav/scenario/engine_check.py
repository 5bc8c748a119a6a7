"""The checks the engine makes itself, asked of it once instead of written again here: obstacle
shapes as Box2D stores them (float32). An engine error (``swarmnav._core.EngineError``: what,
index, field, reason) becomes a ``ScenarioError`` at the scenario's key path; ``world.py`` maps
the errors of the robots and the world settings the same way when it builds the world.
Without the engine (not built yet) these checks wait for the engine at the start of the run."""
from __future__ import annotations

from typing import Any, Optional

import numpy as np

from .errors import ScenarioError
from .placement import describe_robot
from .schema import RobotTable, Scenario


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
        return ("groups", int(table.group[index]), *field.split("."))
    if what == "world" and field:
        return ("world", field)
    return ()


def scenario_error(scenario: Scenario, table: Optional[RobotTable], exc: Any) -> ScenarioError:
    """The engine's error as a ScenarioError at its key path (the engine's one-line reason)."""
    return ScenarioError(scenario.source, key_path(scenario, table, exc), str(exc.reason))


def check_obstacles(scenario: Scenario) -> None:
    """Every obstacle as the engine takes it (shapes, and the same shapes in float32)."""
    try:
        from swarmnav import _core
    except ImportError:
        return
    error = getattr(_core, "EngineError", None)
    if error is None:
        return
    world = _core.World(threads=1, record_every=0)
    try:
        add_obstacles(world, scenario)
    except error as exc:
        raise scenario_error(scenario, None, exc) from None


__all__ = ["add_obstacles", "check_obstacles", "key_path", "scenario_error"]
