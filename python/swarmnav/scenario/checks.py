"""Cross-field checks a single model cannot make: group names and counts, time step and
recording budget, float32 shapes, targets inside obstacles, overlapping starts."""
from __future__ import annotations

import math

import numpy as np

from . import geometry
from .errors import ScenarioError, xy
from .estimates import check_recording
from .limits import COORDINATE_LIMIT, MAX_STEPS, OVERLAP_TOLERANCE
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


def check_float32_shapes(s: Scenario, specs: list[dict], src: str) -> None:
    """Polygons (boxes, polygons, wall segments) must stay valid once rounded to float32.

    Box2D stores vertices as float32: far from the origin their spacing grows to 0.0625 m
    at 1e6 m, and a small or thin shape out there collapses into a degenerate one, on which
    Box2D's assertions abort the whole process.
    """
    for spec in specs:
        if spec["kind"] == "circle":
            continue
        if spec["kind"] == "polygon":
            pieces = [np.asarray(spec["points"], dtype=np.float64)]
        else:
            pieces = geometry.wall_segment_boxes(spec["points"], spec["thickness"])
        for piece in pieces:
            if not np.all(np.abs(piece) < COORDINATE_LIMIT):
                continue  # the engine refuses these itself: "point ... is beyond ±1e6 m"
            problem = geometry.polygon_problem(np.asarray(piece, dtype=np.float32).astype(np.float64))
            if problem:
                i = spec["index"]
                far = float(np.abs(piece).max())
                raise ScenarioError(
                    src,
                    ("obstacles", i, s.obstacles[i].kind),
                    f"too small or thin for its distance from the origin: the engine stores shapes in "
                    f"float32, whose coordinates are {float(np.spacing(np.float32(far))):g} m apart at {far:.3g} m, "
                    f"and rounded so the shape is degenerate ({problem}); enlarge it or move it closer to the origin",
                )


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
