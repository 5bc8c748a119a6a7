"""A scenario as an engine world: its obstacles, its robots and its controller, in ``swarmnav._core``."""
from __future__ import annotations

from typing import Optional

import numpy as np

from ._engine import core
from .scenario import CONTROLLER_KINDS, Scenario, ScenarioError


def controller_config(scenario: Scenario) -> tuple[str, dict]:
    """Splits the scenario's ``controller:`` section into (kind, parameter overrides). The loader
    checked the kind; the engine checks it again when it builds the controller."""
    params = dict(scenario.controller)
    kind = params.pop("kind", CONTROLLER_KINDS[0])
    return kind, params


def make_controller(scenario: Scenario):
    """The engine controller the scenario asks for; bad parameters raise ScenarioError."""
    kind, params = controller_config(scenario)
    try:
        return core.make_controller(kind, params)
    except ValueError as exc:
        text = str(exc)
        key, _, reason = text.partition(": ")
        path = tuple(key.split(".")) if key.startswith("controller") else ("controller",)
        raise ScenarioError(scenario.source, path, reason or text) from None


def build_world(scenario: Scenario, *, threads: Optional[int] = None, introspection: bool = False,
                record_every: Optional[int] = None, robots: bool = True):
    """An engine world holding the scenario's obstacles and (unless ``robots=False``) its robots.

    ``threads``: None takes ``world.threads`` from the scenario, else all cores.
    """
    w = scenario.world
    nthreads = threads if threads is not None else (w.threads or 0)
    world = core.World(dt=w.dt, threads=nthreads,
                       record_every=record_every if record_every is not None else w.record_every,
                       introspection=introspection, line_of_sight=w.line_of_sight)
    try:
        for spec in scenario.obstacle_specs():
            name = f"obstacles[{spec['index']}] ({spec['kind']})"
            if spec["kind"] == "circle":
                world.add_circle(spec["center"], spec["radius"], name)
            elif spec["kind"] == "polygon":
                world.add_polygon(np.asarray(spec["points"], float), name)
            else:
                world.add_wall(np.asarray(spec["points"], float), spec["thickness"], name)
    except ValueError as exc:
        index = int(str(exc).split("]")[0].split("[")[1]) if str(exc).startswith("obstacles[") else 0
        raise ScenarioError(scenario.source, ("obstacles", index), str(exc).split(": ", 1)[-1]) from None
    if robots:
        t = scenario.robot_table()
        try:
            world.add_robots(t.position, t.radius, t.max_speed, t.vision_radius, t.rays.astype(np.int32),
                             t.group.astype(np.int32), t.target, t.goal_radius)
            world.check_start()
        except ValueError as exc:
            raise ScenarioError(scenario.source, ("groups",), str(exc)) from None
        world.set_controller(make_controller(scenario))
    return world
