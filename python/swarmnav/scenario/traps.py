"""Random trap scenarios: concave obstacles that catch the straight line to the target.

Families (each drawn with random size, depth, wall thickness, orientation and robot count):
``u`` (a U opening towards the robots), ``v`` (a wedge), ``nested`` (a U inside a larger U),
``room`` (robots start in a room whose door faces away from the target), ``comb`` (a wall with
pockets), ``spiral`` (a U whose inner arm curls back). Harder families, whole layouts drawn in
``swarmnav.scenario.trap_layouts``: ``long_wall``, ``maze``, ``bay``, ``counterflow``, ``crowd``,
``slits``, ``dead_end``, ``evacuation``, ``office``, ``rows``; each is redrawn until its starts are
clear of its walls and a grid search finds a path for every robot (a layout is always solvable). They exist to test the controller on
traps it was never tuned on: ``swarmnav.traps.scenario(family, seed)`` returns a validated Scenario.

>>> from swarmnav import traps
>>> s = traps.scenario("u", seed=3)
>>> s.name
'trap-u-3'
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from . import reachability, trap_layouts
from .errors import ScenarioError
from .loading import parse_scenario
from .schema import Scenario

CLASSIC = ("u", "v", "nested", "room", "comb", "spiral")
HARDER = tuple(trap_layouts.BUILDERS)
FAMILIES = CLASSIC + HARDER
PATH_CLEARANCE = 0.35  # a drawn layout leaves a path this far from every obstacle (a robot is 0.25 m; grid 0.2 m)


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


def _turned(doc: dict, heading: float) -> dict:
    """The layout turned by `heading` about the origin (obstacles, doors, starts and targets)."""
    for item in doc["obstacles"]:
        kind, shape = next(iter(item.items()))
        if kind == "wall":
            shape["points"] = _rot(shape["points"], heading)
        else:  # box
            shape["center"] = _rot([shape["center"]], heading)[0]
            shape["angle"] = round(shape["angle"] + math.degrees(heading), 3)
    for door in doc.get("doors", []):
        door["line"] = _rot(door["line"], heading)
    for g in doc["groups"]:
        g["target"] = _rot([g["target"]], heading)[0]
        grid = g["start"].pop("grid")  # the block turns with the layout: explicit positions
        count, columns, sp = g["count"], min(grid["columns"], g["count"]), grid["spacing"]
        rows = -(-count // columns)
        cx, cy = grid["center"]
        local = [[cx + (k % columns - (columns - 1) / 2) * sp, cy + (k // columns - (rows - 1) / 2) * sp]
                 for k in range(count)]
        g["start"]["positions"] = _rot(local, heading)
    return doc


def _harder(family: str, seed: int) -> dict:
    index = FAMILIES.index(family)
    for attempt in range(50):  # redraw until every robot has a path
        rng = np.random.default_rng([seed, index, attempt])
        layout = trap_layouts.BUILDERS[family](rng)
        doc = _turned({"obstacles": layout["obstacles"], "groups": layout["groups"],
                       **({"doors": layout["doors"]} if "doors" in layout else {})}, rng.uniform(-math.pi, math.pi))
        doc = {"name": f"trap-{family}-{seed}", "description": f"random {family} layout (seed {seed})",
               "world": {"dt": 0.03, "duration": layout["duration"], "seed": seed}, **doc}
        try:
            drawn = parse_scenario(doc, source=f"<trap {family} {seed}>")
        except ScenarioError:  # a start drawn onto a wall of this layout (a bay turned back over the robots)
            continue
        if reachability.solvable(drawn, PATH_CLEARANCE, cell=0.2):
            return doc
    raise RuntimeError(f"trap family {family!r} seed {seed}: no solvable layout in 50 draws")


def document(family: str, seed: int) -> dict:
    """The scenario document (a dict in the file format) of one random trap."""
    if family not in FAMILIES:
        raise ValueError(f"unknown trap family {family!r}; known: {', '.join(FAMILIES)}")
    if family in HARDER:
        return _harder(family, seed)
    for attempt in range(50):  # redraw (rarely) until no start lies on a wall; the first draw is kept as it was
        key = [seed, FAMILIES.index(family)] + ([attempt] if attempt else [])
        doc = _classic(family, seed, np.random.default_rng(key))
        try:
            parse_scenario(doc, source=f"<trap {family} {seed}>")
        except ScenarioError:
            continue
        return doc
    raise RuntimeError(f"trap family {family!r} seed {seed}: no layout with clear starts in 50 draws")


def _classic(family: str, seed: int, rng) -> dict:
    """One draw of a classic family's layout, turned at random, with its group."""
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
