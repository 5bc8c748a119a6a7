"""Cross-field checks a single model cannot make and the engine does not know: group names and
position counts, the run's length in steps (with the latency) and its recording budget, targets
inside obstacles. What the engine checks (robot settings, ``max_speed * dt`` against the radius,
obstacle shapes in float32, overlapping starts) it is asked: engine_check.py."""
from __future__ import annotations

import math

from . import geometry
from .errors import ScenarioError, xy
from .estimates import check_recording
from .limits import MAX_STEPS
from .robot_models import check_latency
from .schema import Scenario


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
