"""Random dense scenes for the safety layer's proof by test (docs/controller.md, "The safety layer").

``document(index, seed)`` draws scene ``index`` of a set: its kind cycles through ``KINDS``
(crowds converging on a goal, dead-end bays, counterflow through a corridor, evacuation through
one door, aisles between rows, and every trap family of ``swarmnav.traps``); each draws robot
radii and speeds, holonomic or unicycle kinematics, an acceleration limit of 1-3 m/s² or none,
and a controller kind (mostly the paper's). Starts never overlap (grid spacing beyond the jitter).
Scenes are short (``duration``): they test contacts where the robots meet, not arrival.

>>> from swarmnav.scenario import dense_scenes, parse_scenario
>>> doc = dense_scenes.document(4, seed=0)
>>> doc["controller"]["safety"], doc["name"]
(True, 'dense-4-aisles')
>>> len(parse_scenario(doc).robot_table()) > 0
True
"""
from __future__ import annotations

import math

import numpy as np

from . import traps

#: The scene kinds, in the order scene indices cycle through them.
KINDS = ("goal_crowd", "bay", "counterflow", "evacuation", "aisles") + tuple(f"trap:{f}" for f in traps.FAMILIES)
#: Controller kinds and how often each is drawn (the paper's by default; the others with the layer on).
CONTROLLER_KINDS = (("paper", 0.7), ("orca", 0.08), ("social_force", 0.08), ("potential_field", 0.07),
                    ("target_only", 0.07))


def _robot(rng) -> dict:
    """Radius 0.1-0.4 m, speed 0.5-2.5 m/s, dt within the engine's one-step rule, a kinematics."""
    radius = float(rng.uniform(0.1, 0.4))
    speed = float(rng.uniform(0.5, 2.5))
    robot: dict = {"radius": round(radius, 3), "max_speed": round(speed, 3)}
    if rng.random() < 0.3:
        robot.update(kinematics="unicycle", max_angular_speed=round(float(rng.uniform(2.0, 6.0)), 2))
    return robot


def _dt(robot: dict) -> float:
    return round(min(0.03, 0.8 * robot["radius"] / robot["max_speed"]), 4)


def _spacing(robot: dict, rng) -> tuple[float, float]:
    """Grid spacing and a jitter that can never make two starts overlap."""
    spacing = 2 * robot["radius"] * float(rng.uniform(1.3, 2.2)) + 0.05
    jitter = max(0.0, (spacing - 2 * robot["radius"]) / 2 - 0.02)
    return round(spacing, 3), round(min(jitter, 0.3), 3)


def _group(name: str, count: int, center, target, robot: dict, rng, columns: int, goal_radius: float,
           grid: tuple[float, float] | None = None) -> dict:
    spacing, jitter = grid or _spacing(robot, rng)
    return {"name": name, "count": int(count), "target": [round(float(t), 3) for t in target],
            "goal_radius": round(goal_radius, 3),
            "start": {"grid": {"center": [round(float(c), 3) for c in center], "spacing": spacing,
                               "columns": int(columns)}, "jitter": jitter}}


def _wall(points, thickness: float = 0.2) -> dict:
    return {"wall": {"points": [[round(float(x), 3), round(float(y), 3)] for x, y in points],
                     "thickness": round(thickness, 3)}}


def _goal_crowd(rng, robot):
    """Four groups from four sides onto one small goal."""
    count = int(rng.integers(4, 11))
    far = 4.0 + 12 * robot["radius"]
    groups = [_group(f"g{k}", count, (far * math.cos(a), far * math.sin(a)), (0, 0), robot, rng, 3,
                     float(rng.uniform(0.5, 1.5)))
              for k, a in enumerate(np.linspace(0, 2 * math.pi, 4, endpoint=False))]
    return groups, []


def _bay(rng, robot):
    """A dead-end bay 2.5-5 m wide, the goal at its closed end."""
    width, depth = float(rng.uniform(2.5, 5.0)), float(rng.uniform(6, 10))
    x0 = 3.0 + 6 * robot["radius"]
    walls = [_wall([(x0, -width / 2), (x0 + depth, -width / 2), (x0 + depth, width / 2), (x0, width / 2)])]
    group = _group("swarm", int(rng.integers(10, 31)), (0, 0), (x0 + depth - 1.0, 0), robot, rng, 4, 1.0)
    return [group], walls


def _counterflow(rng, robot):
    """Two groups swap ends through one corridor 1.2-3 m wide."""
    width, length = float(rng.uniform(1.2, 3.0)), float(rng.uniform(3, 8))
    span = 8.0
    walls = [_wall([(-length / 2, width / 2), (length / 2, width / 2), (length / 2, span)]),
             _wall([(-length / 2, span), (-length / 2, width / 2)]),
             _wall([(-length / 2, -width / 2), (length / 2, -width / 2), (length / 2, -span)]),
             _wall([(-length / 2, -span), (-length / 2, -width / 2)])]
    count = int(rng.integers(4, 13))
    off = length / 2 + 3.0 + 4 * robot["radius"]
    return [_group("west", count, (-off - 1, 0), (off + 2, 0), robot, rng, 2, 1.5),
            _group("east", count, (off + 1, 0), (-off - 2, 0), robot, rng, 2, 1.5)], walls


def _evacuation(rng, robot):
    """A closed room with one door 1.2-2.5 m wide; the goal outside."""
    count = int(rng.integers(20, 51))
    grid = _spacing(robot, rng)
    spacing = grid[0]
    columns = int(math.ceil(math.sqrt(count)))
    side = columns * spacing + 2.0
    door = float(rng.uniform(1.2, 2.5))
    h = side / 2
    walls = [_wall([(h, door / 2), (h, h), (-h, h), (-h, -h), (h, -h), (h, -door / 2)])]
    return [_group("crowd", count, (0, 0), (h + 4.0, 0), robot, rng, columns, 2.0, grid)], walls


def _aisles(rng, robot):
    """Rows of shelves with aisles of 2-3 robot diameters; the goal beyond them."""
    aisle = 2 * robot["radius"] * float(rng.uniform(2.0, 3.0))
    rows, length, depth = int(rng.integers(3, 7)), float(rng.uniform(4, 8)), 0.6
    x0 = 2.0 + 6 * robot["radius"]
    obstacles = []
    pitch = depth + aisle
    for k in range(rows):
        y = (k - (rows - 1) / 2) * pitch
        obstacles.append({"box": {"center": [round(x0 + length / 2, 3), round(y, 3)],
                                  "size": [round(length, 3), depth], "angle": 0.0}})
    group = _group("swarm", int(rng.integers(8, 25)), (0, 0), (x0 + length + 4, 0), robot, rng, 3, 1.5)
    return [group], obstacles


_BUILDERS = {"goal_crowd": _goal_crowd, "bay": _bay, "counterflow": _counterflow, "evacuation": _evacuation,
             "aisles": _aisles}


def _trap(family: str, rng, robot, seed: int):
    """A trap of the family with this scene's robots (the layout is drawn for 0.25 m robots: only
    radii up to that keep its starts apart)."""
    doc = traps.document(family, seed)
    robot["radius"] = min(robot["radius"], 0.25)
    groups = doc["groups"]
    for g in groups:  # fewer robots, so that the short scene stays small
        g["count"] = min(int(g["count"]), 40)
        if "positions" in g["start"]:
            g["start"]["positions"] = g["start"]["positions"][:g["count"]]
    return groups, doc["obstacles"]


def document(index: int, seed: int = 0, duration: float = 8.0) -> dict:
    """Scene ``index`` of the set drawn with ``seed``: a whole scenario document."""
    kind = KINDS[index % len(KINDS)]
    rng = np.random.default_rng([seed, index])
    robot = _robot(rng)
    scene_seed = seed * 100003 + index  # each scene its own start jitter (a trap's: the one it was checked with)
    if kind.startswith("trap:"):
        groups, obstacles = _trap(kind[5:], rng, robot, scene_seed)
    else:
        groups, obstacles = _BUILDERS[kind](rng, robot)
    names = [name for name, _ in CONTROLLER_KINDS]
    weights = np.array([weight for _, weight in CONTROLLER_KINDS])
    controller = {"kind": str(rng.choice(names, p=weights / weights.sum())), "safety": True}
    doc: dict = {"name": f"dense-{index}-{kind.replace(':', '-').replace('_', '-')}",
                 "world": {"dt": _dt(robot), "duration": duration, "seed": scene_seed},
                 "robot": robot, "groups": groups, "obstacles": obstacles, "controller": controller}
    if rng.random() < 0.6:
        doc["actuation"] = {"max_acceleration": round(float(rng.uniform(1.0, 3.0)), 3)}
    return doc
