"""Runs a scenario in the engine and composes its metrics: the one place where a run happens.

``build_world`` (a scenario as an engine world) lives in ``swarmnav.world``; it is re-exported here.
"""
from __future__ import annotations

import inspect
import time
from typing import Optional

import numpy as np

from . import arguments
from .door_flow import door_flow
from .python_controller import ControllerError
from .result import Result
from .scenario import Scenario
from .scenario.estimates import check_run, steps_of
from .scenario.limits import MAX_STEPS, MAX_THREADS
from .world import build_world, controller_config, make_controller

__all__ = ["build_world", "compose_metrics", "controller_config", "make_controller", "run", "run_metrics"]


def run(scenario: Scenario, *, threads: Optional[int] = None, introspection: bool = False,
        progress: Optional[bool] = None, stop_when_arrived: bool = True,
        duration: Optional[float] = None, controller=None) -> Result:
    """Runs a scenario to its duration (or until every robot has arrived) and returns the result.

    ``progress``: a progress bar on stderr (None: only when the run lasts more than 2 s).
    ``duration``: seconds to run instead of ``world.duration`` (its budgets are checked again);
    less than one step (0 included) runs zero steps and records the start frame. A wrong type
    of argument is a TypeError, a wrong value (-5 s, NaN) a ValueError.
    ``controller``: a Python controller object to run instead of the scenario's (an object with
    ``decide(batch)``, see swarmnav.python_controller).
    On Ctrl-C the KeyboardInterrupt carries the partial result as ``exc.result``
    (metrics marked ``"interrupted": true``); so does the ControllerError of a Python
    controller that failed.

    >>> import swarmnav
    >>> s = swarmnav.load_scenario("scenarios/open-field.yaml")
    >>> swarmnav.run(s, progress=False).metrics["success"]
    True
    """
    scenario, threads, introspection, progress = _checked(scenario, threads, introspection, progress,
                                                          stop_when_arrived, duration, controller)
    sim_duration = scenario.world.duration if duration is None else float(duration)
    total = steps_of(sim_duration, scenario.world.dt)
    # The loader's budgets again, with this run's duration and introspection, before anything is built.
    check_run(scenario, steps=total, introspection=introspection, duration=duration,
              python_controller=controller is not None)
    world = build_world(scenario, threads=threads, introspection=introspection, controller=controller)
    wall_time = _stepped(scenario, world, total, progress=progress, stop_when_arrived=stop_when_arrived,
                         introspection=introspection)
    return _collect(scenario, world, wall_time, False, introspection)


def run_metrics(scenario: Scenario, world, steps: int) -> dict:
    """The metrics of ``run(scenario, threads=1, progress=False)`` for ``world``, the scenario's
    world as ``build_world(scenario, threads=1)`` gives it, after check_run's budgets for ``steps``
    (the scenario's duration): the run of a sweep, whose row takes the metrics alone (the
    recorded frames are not copied out of the engine)."""
    wall_time = _stepped(scenario, world, steps, progress=False, stop_when_arrived=True, introspection=False)
    return compose_metrics(scenario, world, wall_time, False)


def _stepped(scenario: Scenario, world, total: int, *, progress: Optional[bool], stop_when_arrived: bool,
             introspection: bool) -> float:
    """Steps a built world ``total`` steps (or until every robot has arrived); the loop's wall time.
    On Ctrl-C, or a Python controller's error, the partial result rides on the exception."""
    world.positions  # noqa: B018 - fixes the layout and records the start frame, even for a run of zero steps
    chunk = max(1, min(total // 100 or 1, 500))
    bar = None
    if progress is not False:
        from tqdm import tqdm
        bar = tqdm(total=total, unit="step", desc=scenario.name, leave=False,
                   delay=0 if progress else 2.0, disable=None if progress is None else False)
    started = time.perf_counter()
    done = 0
    try:
        while done < total:
            ran = world.step(min(chunk, total - done))
            done += ran
            if bar is not None:
                bar.update(ran)
            if stop_when_arrived and (world.arrival_steps >= 0).all():
                break
    except (KeyboardInterrupt, ControllerError) as exc:
        # The partial result rides on the interrupt (the CLI saves it).
        setattr(exc, "result", _collect(scenario, world, time.perf_counter() - started, True, introspection))
        raise
    finally:
        if bar is not None:
            bar.close()
    return time.perf_counter() - started


def _checked(scenario, threads, introspection, progress, stop_when_arrived, duration, controller) -> tuple:
    """run()'s arguments checked: a wrong type is a TypeError, a wrong value (-5 s, NaN, a thread
    count beyond the engine's) a ValueError, each naming the argument. A ``duration`` below one
    step (0 included) is a run of zero steps; its budgets are checked with the scenario's."""
    where = "swarmnav.run"
    scenario = arguments.scenario(where, scenario)
    threads = arguments.integer(where, "threads", threads, lo=0, hi=MAX_THREADS, none=True)
    introspection = arguments.flag(where, "introspection", introspection)
    progress = arguments.flag(where, "progress", progress, none=True)
    arguments.flag(where, "stop_when_arrived", stop_when_arrived)
    seconds = arguments.seconds(where, "duration", duration, none=True, zero=True)
    if seconds is not None and seconds / scenario.world.dt > MAX_STEPS:  # before counting: it may be 1e300 s
        raise ValueError(f"{where}: duration={seconds:g} s needs {seconds / scenario.world.dt:.3g} steps of "
                         f"{scenario.world.dt:g} s, more than the engine's {MAX_STEPS:,}")
    if controller is not None and not isinstance(controller, str) and (
            inspect.isclass(controller) or not callable(getattr(controller, "decide", None))):
        hint = "; make an instance" if inspect.isclass(controller) else ""
        raise TypeError(f"{where}: controller must be an object with a decide(batch) method or a 'module:Class' "
                        f"text, got {arguments.shown(controller)}{hint}")
    return scenario, threads, introspection, progress


def _collect(scenario: Scenario, world, wall_time: float, interrupted: bool, introspection: bool) -> Result:
    intro = world.frame_introspection() if introspection else None
    if intro is not None:
        intro["event_names"] = np.array(world.event_names)
        intro["term_names"] = np.array(intro["term_names"], dtype=str)
    velocities = world.frame_velocities()
    headings = world.frame_headings()
    return Result(
        scenario=scenario,
        metrics=compose_metrics(scenario, world, wall_time, interrupted),
        times=world.frame_times(),
        positions=world.frame_positions(),
        velocities=velocities if velocities.size else None,
        arrival_step=world.arrival_steps,
        collisions=world.collisions,
        introspection=intro,
        headings=headings if headings.size else None,
    )


def _rounded(x: Optional[float], digits: int = 4) -> Optional[float]:
    return None if x is None else round(float(x), digits)


def compose_metrics(scenario: Scenario, world, wall_time: float, interrupted: bool) -> dict:
    """The metrics.json dictionary (SPEC section 7 keys, plus per-group counts and run facts)."""
    o = world.outcome
    dt = scenario.world.dt
    arrival = world.arrival_steps
    arrived = arrival >= 0
    times = arrival[arrived] * dt
    robots = world.robot_count
    group_of = scenario._table.group if scenario._table is not None else scenario.robot_table().group  # no copy
    robots_in = np.bincount(group_of, minlength=len(scenario.groups))
    arrived_in = np.bincount(group_of[arrived], minlength=len(scenario.groups))
    groups = [{"name": group.name, "robots": int(robots_in[g]), "arrived": int(arrived_in[g])}
              for g, group in enumerate(scenario.groups)]
    collisions = {"robot_robot": int(o["robot_robot"]), "robot_obstacle": int(o["robot_obstacle"])}
    return {
        "scenario": scenario.name,
        "robots": robots,
        "arrived": int(arrived.sum()),
        "success": bool(arrived.all() and collisions["robot_robot"] == 0 and collisions["robot_obstacle"] == 0),
        "collisions": collisions,
        # np.mean's own sum and division, without its wrapper
        "time_to_goal": {"mean": _rounded(np.add.reduce(times) / times.size) if times.size else None,
                         "max": _rounded(times.max()) if times.size else None},
        "min_clearance": {"robot_robot": _rounded(o["min_clearance_robot_robot"]),
                          "robot_obstacle": _rounded(o["min_clearance_robot_obstacle"])},
        "steps": int(world.step_count),
        "sim_time": _rounded(world.step_count * dt),
        "wall_time": _rounded(wall_time),
        "interrupted": interrupted,
        "seed": scenario.world.seed,
        "threads": world.threads,
        "controller": controller_config(scenario)[0],
        "groups": groups,
        **({"doors": door_flow(world.frame_times(), world.frame_positions(),
                               [(d.name, d.line) for d in scenario.doors])} if scenario.doors else {}),
    }
