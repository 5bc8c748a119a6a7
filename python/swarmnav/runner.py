"""Builds an engine world from a scenario and runs it: the one place where Python meets the engine."""
from __future__ import annotations

import math
import time
from typing import Optional

import numpy as np

from ._engine import core
from .result import Result, compose_metrics
from .scenario import CONTROLLER_KINDS, Scenario, ScenarioError


def controller_config(scenario: Scenario) -> tuple[str, dict]:
    """Splits the scenario's ``controller:`` section into (kind, parameter overrides)."""
    params = dict(scenario.controller)
    kind = params.pop("kind", "paper")
    if kind not in CONTROLLER_KINDS:
        raise ScenarioError(scenario.source, ("controller", "kind"),
                            f"must be one of {', '.join(CONTROLLER_KINDS)} (got {kind!r})")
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


def run(scenario: Scenario, *, threads: Optional[int] = None, introspection: bool = False,
        progress: Optional[bool] = None, stop_when_arrived: bool = True,
        duration: Optional[float] = None) -> Result:
    """Runs a scenario to its duration (or until every robot has arrived) and returns the result.

    ``progress``: a progress bar on stderr (None: only when the run lasts more than 2 s).
    On Ctrl-C the KeyboardInterrupt carries the partial result as ``exc.result``
    (metrics marked ``"interrupted": true``).

    >>> import swarmnav
    >>> s = swarmnav.load_scenario("scenarios/open-field.yaml")       # doctest: +SKIP
    >>> swarmnav.run(s).metrics["success"]                              # doctest: +SKIP
    True
    """
    world = build_world(scenario, threads=threads, introspection=introspection)
    sim_duration = scenario.world.duration if duration is None else duration
    total = int(math.floor(sim_duration / scenario.world.dt + 1e-9))
    chunk = max(1, min(total // 100 or 1, 500))
    bar = None
    if progress is not False:
        from tqdm import tqdm
        bar = tqdm(total=total, unit="step", desc=scenario.name, leave=False,
                   delay=0 if progress else 2.0, disable=None if progress is None else False)
    started = time.perf_counter()
    done = 0
    interrupted = False
    try:
        while done < total:
            ran = world.step(min(chunk, total - done))
            done += ran
            if bar is not None:
                bar.update(ran)
            if stop_when_arrived and (world.arrival_steps >= 0).all():
                break
    except KeyboardInterrupt as exc:
        interrupted = True
        exc.result = _collect(scenario, world, time.perf_counter() - started, interrupted, introspection)
        raise
    finally:
        if bar is not None:
            bar.close()
    return _collect(scenario, world, time.perf_counter() - started, interrupted, introspection)


def _collect(scenario: Scenario, world, wall_time: float, interrupted: bool, introspection: bool) -> Result:
    intro = world.frame_introspection() if introspection else None
    if intro is not None:
        intro["event_names"] = np.array(world.event_names)
    velocities = world.frame_velocities()
    return Result(
        scenario=scenario,
        metrics=compose_metrics(scenario, world, wall_time, interrupted),
        times=world.frame_times(),
        positions=world.frame_positions(),
        velocities=velocities if velocities.size else None,
        arrival_step=world.arrival_steps,
        collisions=world.collisions,
        introspection=intro,
    )
