"""Random trap scenarios: concave obstacles that catch the straight line to the target.

Families (each drawn with random size, depth, wall thickness, orientation and robot count):
``u`` (a U opening towards the robots), ``v`` (a wedge), ``nested`` (a U inside a larger U),
``room`` (robots start in a room whose door faces away from the target), ``comb`` (a wall with
pockets), ``spiral`` (a U whose inner arm curls back). They exist to test the controller on
traps it was never tuned on: ``swarmnav.traps.scenario(family, seed)`` returns a validated
Scenario.

>>> from swarmnav import traps
>>> s = traps.scenario("u", seed=3)
>>> s.name
'trap-u-3'
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .loading import parse_scenario
from .schema import Scenario

FAMILIES = ("u", "v", "nested", "room", "comb", "spiral")


def _rot(points, angle: float, about=(0.0, 0.0)) -> list[list[float]]:
    c, s = math.cos(angle), math.sin(angle)
    ax, ay = about
    return [[round(ax + c * (x - ax) - s * (y - ay), 3), round(ay + s * (x - ax) + c * (y - ay), 3)]
            for x, y in points]


def _u(rng, x0: float, width: float, depth: float) -> list[list[float]]:
    """A U whose open side faces −x, back wall at x0 + depth."""
    return [[x0, width / 2], [x0 + depth, width / 2], [x0 + depth, -width / 2], [x0, -width / 2]]


def _family_u(rng):
    w, d = rng.uniform(6, 14), rng.uniform(4, 10)
    x0 = rng.uniform(7, 12)
    return [("wall", _u(rng, x0, w, d))], x0 + d + rng.uniform(5, 12), 0.0


def _family_v(rng):
    half = math.radians(rng.uniform(20, 60))
    arm = rng.uniform(6, 12)
    apex = rng.uniform(14, 20)
    a = [apex - arm * math.cos(half), arm * math.sin(half)]
    b = [apex - arm * math.cos(half), -arm * math.sin(half)]
    return [("wall", [a, [apex, 0.0], b])], apex + rng.uniform(5, 10), 0.0


def _family_nested(rng):
    w, d = rng.uniform(12, 16), rng.uniform(8, 11)
    x0 = rng.uniform(8, 11)
    inner_w, inner_d = w * rng.uniform(0.35, 0.5), d * rng.uniform(0.35, 0.55)
    inner_x0 = x0 + d - 1.5 - inner_d
    return ([("wall", _u(rng, x0, w, d)), ("wall", _u(rng, inner_x0, inner_w, inner_d))],
            x0 + d + rng.uniform(5, 10), 0.0)


def _family_room(rng):
    # The robots start at the origin inside a room; its door faces −x, the target lies at +x.
    half = rng.uniform(6, 8)
    door = rng.uniform(3, 4.5)
    back = half + rng.uniform(0, 3)
    walls = [("wall", [[-half, door / 2], [-half, half], [back, half], [back, -half], [-half, -half],
                       [-half, -door / 2]])]
    return walls, back + rng.uniform(6, 12), 0.0


def _family_comb(rng):
    x = rng.uniform(10, 14)
    span = rng.uniform(14, 20)
    teeth = int(rng.integers(3, 6))
    tooth = rng.uniform(2.5, 4.5)
    walls = [("wall", [[x, -span / 2], [x, span / 2]])]
    for k in range(teeth):
        y = -span / 2 + span * (k + 0.5) / teeth
        walls.append(("wall", [[x, y], [x - tooth, y]]))
    return walls, x + rng.uniform(5, 10), 0.0


def _family_spiral(rng):
    w, d = rng.uniform(9, 13), rng.uniform(7, 10)
    x0 = rng.uniform(8, 11)
    curl = rng.uniform(2.5, 4)
    pts = [[x0 + curl, -w / 2 + curl], [x0, -w / 2 + curl], [x0, -w / 2], [x0 + d, -w / 2],
           [x0 + d, w / 2], [x0, w / 2]]
    return [("wall", pts)], x0 + d + rng.uniform(5, 10), 0.0


_BUILDERS: dict[str, Callable] = {"u": _family_u, "v": _family_v, "nested": _family_nested,
                                  "room": _family_room, "comb": _family_comb, "spiral": _family_spiral}


def document(family: str, seed: int) -> dict:
    """The scenario document (a dict in the file format) of one random trap."""
    if family not in _BUILDERS:
        raise ValueError(f"unknown trap family {family!r}; known: {', '.join(FAMILIES)}")
    rng = np.random.default_rng([seed, FAMILIES.index(family)])
    walls, target_x, target_y = _BUILDERS[family](rng)
    heading = rng.uniform(-math.pi, math.pi)  # the whole layout is turned at random
    count = int(rng.integers(6, 17))
    columns = int(rng.integers(2, 5))
    thickness = round(float(rng.uniform(0.2, 0.5)), 3)
    obstacles = [{"wall": {"points": _rot(p, heading), "thickness": thickness}} for _, p in walls]
    target = _rot([[target_x, target_y]], heading)[0]
    center = [0.0, 0.0]
    return {
        "name": f"trap-{family}-{seed}",
        "description": f"random {family} trap (seed {seed})",
        "world": {"dt": 0.03, "duration": 240, "seed": seed},
        "groups": [{"name": "swarm", "count": count, "target": target, "goal_radius": 2.0,
                    "start": {"grid": {"center": center, "spacing": 1.6 if family == "room" else 2.0,
                                       "columns": columns}, "jitter": 0.3}}],
        "obstacles": obstacles,
    }


def scenario(family: str, seed: int) -> Scenario:
    """A validated random trap scenario."""
    return parse_scenario(document(family, seed), source=f"<trap {family} {seed}>")
