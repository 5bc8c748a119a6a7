"""Cross-field checks a single model cannot make: group names and counts, time step and
recording budget, targets inside obstacles, overlapping starts. (The obstacles' shapes in
float32 are the engine's to check: engine_check.py.)"""
from __future__ import annotations

import math

import numpy as np

from . import geometry
from .errors import ScenarioError, xy
from .estimates import check_recording
from .limits import MAX_STEPS, OVERLAP_TOLERANCE
from .placement import describe_robot
from .robot_models import check_latency
from .schema import RobotTable, Scenario


def check_groups(s: Scenario, src: str) -> None:
    seen: dict[str, int] = {}
    for g, group in enumerate(s.groups):
        if group.name in seen:
            reason = f"duplicate group name {group.name!r} (also groups[{seen[group.name]}])"
            raise ScenarioError(src, ("groups", g, "name"), reason)
        seen[group.name] = g
        start = group.start
        if start.positions is not None and len(start.positions) != group.count:
            raise ScenarioError(
                src,
                ("groups", g, "start", "positions"),
                f"has {len(start.positions)} positions but the group's count is {group.count}",
            )
        if start.random is not None and start.random.min_separation < 2 * group.radius:
            raise ScenarioError(
                src,
                ("groups", g, "start", "random", "min_separation"),
                f"must be at least twice the robot radius ({2 * group.radius:g}) so robots "
                f"do not start overlapping (got {start.random.min_separation:g})",
            )



def check_time(s: Scenario, src: str) -> None:
    w = s.world
    # Relative slack so that 120 / 0.03 = 3999.9999999999995 counts as 4000 steps.
    ratio = w.duration / w.dt * (1 + 1e-9)
    if ratio < 1:
        raise ScenarioError(src, ("world", "duration"), f"{w.duration:g} s is shorter than one step (dt = {w.dt:g} s)")
    if ratio > MAX_STEPS:  # before floor(): the ratio may even be inf
        reason = f"needs {ratio:.3g} steps of {w.dt:g} s, more than the engine's {MAX_STEPS:,}"
        raise ScenarioError(src, ("world", "duration"), reason)
    steps = math.floor(ratio)
    check_latency(s, src, steps)
    for g, group in enumerate(s.groups):
        if group.max_speed * w.dt >= group.radius:
            raise ScenarioError(
                src,
                ("world", "dt"),
                f"too large: at max_speed {group.max_speed:g} m/s a robot of group {group.name!r} moves "
                f"{group.max_speed * w.dt:g} m per step, not less than its radius {group.radius:g} m; "
                f"use dt < {group.radius / group.max_speed:g} s",
            )
    check_recording(s, src, steps)


def check_targets(s: Scenario, specs: list[dict], src: str) -> None:
    for g, group in enumerate(s.groups):
        for spec, obstacle in zip(specs, s.obstacles):
            if geometry.signed_distance(spec, [group.target])[0] < 0:
                raise ScenarioError(
                    src,
                    ("groups", g, "target"),
                    f"target {xy(group.target)} of group {group.name!r} is inside "
                    f"obstacles[{spec['index']}] ({obstacle.kind})",
                )



def check_start_overlaps(s: Scenario, table: RobotTable, specs: list[dict], src: str) -> None:
    pos, rad = table.position, table.radius
    # Robot against obstacle: report the first robot that overlaps any obstacle.
    worst: tuple[int, int] | None = None
    for spec in specs:
        lo, hi = geometry.obstacle_bounds(spec)
        near = np.flatnonzero(np.all((pos >= lo - rad[:, None]) & (pos <= hi + rad[:, None]), axis=1))
        if near.size:
            bad = near[geometry.signed_distance(spec, pos[near]) < rad[near] - OVERLAP_TOLERANCE]
            if bad.size and (worst is None or bad[0] < worst[0]):
                worst = (int(bad[0]), spec["index"])
    if worst is not None:
        k, o = worst
        path, who = describe_robot(s, table, k)
        raise ScenarioError(src, path, f"{who} overlaps obstacles[{o}] ({s.obstacles[o].kind})")
    # Robot against robot: cell hashing, chunked, so 1e5 robots take well under a second.
    for i, j in geometry.close_pairs(pos, 2 * float(rad.max())):
        gap = np.hypot(*(pos[j] - pos[i]).T)
        bad = np.flatnonzero(gap < rad[i] + rad[j] - OVERLAP_TOLERANCE)
        if bad.size:
            pick = bad[np.lexsort((j[bad], i[bad]))[0]]
            a, b = sorted((int(i[pick]), int(j[pick])))
            path, who = describe_robot(s, table, b)
            _, other = describe_robot(s, table, a)
            raise ScenarioError(
                src,
                path,
                f"{who} overlaps {other} (centres {gap[pick]:.3g} m apart, radii sum {rad[a] + rad[b]:.3g} m)",
            )
