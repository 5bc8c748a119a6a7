"""A scenario as an engine world: its obstacles, its robots and its controller, in ``swarmnav._core``."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from ._engine import core
from .scenario import DEFAULT_KIND, Scenario, ScenarioError
from .scenario.controller import SAFETY_KEYS, safety_settings
from .scenario.engine_check import add_obstacles, add_robots, scenario_error
from .scenario.limits import MAX_THREADS


def controller_config(scenario: Scenario) -> tuple[str, dict]:
    """Splits the scenario's ``controller:`` section into (kind, parameter overrides). The loader
    checked the kind; the engine checks it again when it builds the controller."""
    params = dict(scenario.controller)
    kind = params.pop("kind", DEFAULT_KIND)
    for key in SAFETY_KEYS:  # the world's, not the kind's (World.set_safety)
        params.pop(key, None)
    return kind, params


def python_controller(scenario: Scenario, controller=None):
    """The engine's PythonController for ``controller`` (an object with decide(batch)) or for the
    scenario's ``controller.class``; a class that cannot be loaded raises ScenarioError."""
    from . import python_controller as pc

    if controller is not None:
        return pc.engine_controller(pc.make(controller))
    section = scenario.controller
    base = Path(scenario.source).parent if scenario.source and not scenario.source.startswith("<") else None
    try:
        obj = pc.make(section["class"], section.get("options") or {}, base=base)
    except ValueError as exc:
        raise ScenarioError(scenario.source, ("controller", "class"), str(exc)) from None
    try:
        return pc.engine_controller(obj)
    except ValueError as exc:
        raise ScenarioError(scenario.source, ("controller", "class"), str(exc)) from None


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
                record_every: Optional[int] = None, robots: bool = True, controller=None):
    """An engine world holding the scenario's obstacles and (unless ``robots=False``) its robots.

    ``threads``: None takes ``world.threads`` from the scenario, else all cores. ``controller``:
    a Python controller object (``decide(batch)``, see swarmnav.python_controller) instead of
    the scenario's controller.
    """
    from . import arguments

    scenario = arguments.scenario("swarmnav.build_world", scenario)
    threads = arguments.integer("swarmnav.build_world", "threads", threads, lo=0, hi=MAX_THREADS, none=True)
    introspection = bool(arguments.flag("swarmnav.build_world", "introspection", introspection))
    w = scenario.world
    nthreads = threads if threads is not None else (w.threads or 0)
    world = core.World(dt=w.dt, threads=nthreads,
                       record_every=record_every if record_every is not None else w.record_every,
                       introspection=introspection, line_of_sight=w.line_of_sight, seed=w.seed)
    try:
        add_obstacles(world, scenario)
    except core.EngineError as exc:  # the engine's checks, at the scenario's key path
        raise scenario_error(scenario, None, exc) from None
    if robots:
        t = scenario._table if scenario._table is not None else scenario.robot_table()  # read, not kept: no copy
        try:
            add_robots(world, scenario, t)
            world.check_start()
        except core.EngineError as exc:
            raise scenario_error(scenario, t, exc) from None
        if controller is not None or scenario.controller.get("kind") == "python":
            world.set_python_controller(python_controller(scenario, controller))
        else:
            world.set_controller(make_controller(scenario))
        enabled, margin = safety_settings(scenario.controller, python_object=controller is not None)
        world.set_safety(enabled, margin)
    return world
