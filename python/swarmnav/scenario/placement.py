"""Start placement: grid, explicit positions, random (rejection sampling), and jitter.

See the package docstring for the rules and the random streams."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import geometry
from .errors import ScenarioError, xy
from .limits import OVERLAP_TOLERANCE
from .schema import Grid, RandomStart, RobotTable, Scenario


def _group_rng(seed: int, group: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, group, stream]))


def _grid_positions(grid: Grid, count: int) -> np.ndarray:
    columns = min(grid.columns, count)
    rows = -(-count // columns)
    k = np.arange(count)
    x = (k % columns - (columns - 1) / 2) * grid.spacing
    y = (k // columns - (rows - 1) / 2) * grid.spacing
    return np.column_stack([x, y]) + np.asarray(grid.center)


def _clearance(points: np.ndarray, specs: list[dict], pad: float) -> np.ndarray:
    """Smallest signed distance from each point to any obstacle (inf with no obstacles).

    Only points within ``pad`` of an obstacle's bounding box are measured against it.
    """
    clear = np.full(len(points), np.inf)
    for spec in specs:
        lo, hi = geometry.obstacle_bounds(spec)
        near = np.flatnonzero(np.all((points >= lo - pad) & (points <= hi + pad), axis=1))
        if near.size:
            clear[near] = np.minimum(clear[near], geometry.signed_distance(spec, points[near]))
    return clear


def _random_positions(
    spec: RandomStart, count: int, radius: float, rng: np.random.Generator, specs: list[dict],
    fixed: np.ndarray, fixed_radius: np.ndarray, src: str, path: tuple,
) -> np.ndarray:
    """Rejection sampling in batches (see the module docstring for the rules).

    ``fixed``/``fixed_radius``: the robots of earlier groups, which the new ones must clear.
    """  # fmt: skip
    center, half = np.asarray(spec.center), np.asarray(spec.size) / 2
    sep = spec.min_separation
    reach = max(sep, radius + (fixed_radius.max() if len(fixed_radius) else 0.0))
    # Earlier robots that could conflict with a point of the rectangle.
    near = np.all(np.abs(fixed - center) <= half + reach, axis=1) if len(fixed) else np.zeros(0, bool)
    fixed, fixed_radius = fixed[near], fixed_radius[near]
    placed = np.empty((0, 2))
    tries, limit = 0, 10000 * count
    # Disjoint disks of diameter sep with centres in the rectangle cannot exceed its area
    # (grown by sep/2 all round): fail at once rather than after 10000 * count tries.
    room = (spec.size[0] + sep) * (spec.size[1] + sep) / (math.pi * sep * sep / 4)
    while len(placed) < count:
        if tries >= limit or count > room:
            what = f"at most {int(room)} fit" if count > room else f"{limit:,} tries placed {len(placed)}"
            raise ScenarioError(
                src,
                path,
                f"cannot place {count} robots of radius {radius:g} in the {spec.size[0]:g} x {spec.size[1]:g} m "
                f"rectangle at {xy(spec.center)}, {sep:g} m apart and clear of obstacles and other robots "
                f"({what}); enlarge size or lower count or min_separation",
            )
        # Batches grow with the tries so far: few batches even when most candidates fail.
        batch = min(limit - tries, max(1024, 4 * (count - len(placed)), tries // 2), 1 << 20)
        tries += batch
        cand = center + rng.uniform(-half, half, size=(batch, 2))
        cand = cand[_clearance(cand, specs, radius) >= radius - OVERLAP_TOLERANCE]
        # Against robots already there: earlier groups by radii, this group by sep.
        old = np.concatenate([fixed, placed])
        need = np.concatenate([radius + fixed_radius, np.full(len(placed), sep)])
        clash = np.zeros(len(cand), bool)
        for q, j in geometry.near_pairs(cand, old, reach):
            clash[q[np.hypot(*(old[j] - cand[q]).T) < need[j] - OVERLAP_TOLERANCE]] = True
        cand = cand[~clash]
        # Among the new candidates: keep the first of each too-close pair (draw order).
        drop = np.zeros(len(cand), bool)
        for i, j in geometry.close_pairs(cand, sep):
            drop[j[np.hypot(*(cand[j] - cand[i]).T) < sep - OVERLAP_TOLERANCE]] = True
        placed = np.concatenate([placed, cand[~drop][: count - len(placed)]])
    return placed


@dataclasses.dataclass(frozen=True)
class Layout:
    """What the placement takes from the groups alone, the same for every seed: each robot's
    settings (the robot table but its positions) and the starts of the groups that draw none
    (grid and positions; None for a random start). A sweep's seeds share it; place_robots copies
    what it hands out."""

    columns: dict  # RobotTable field -> (N,) or (N, 2) array, every field but position
    starts: tuple  # per group: its (count, 2) start before jitter, or None (random)


def layout(s: Scenario) -> Layout:
    starts: list = []
    per_robot: dict[str, list[np.ndarray]] = {k: [] for k in ("radius", "max_speed", "vision_radius", "rays", "group", "target", "goal_radius")}
    for g, group in enumerate(s.groups):
        start, n = group.start, group.count
        if start.grid is not None:  # exactly one of grid, positions, random is set
            starts.append(_grid_positions(start.grid, n))
        elif start.positions is not None:
            starts.append(np.asarray(start.positions, dtype=np.float64).reshape(n, 2))
        else:
            assert start.random is not None
            starts.append(None)
        for key in ("radius", "max_speed", "vision_radius", "goal_radius"):
            per_robot[key].append(np.full(n, getattr(group, key), dtype=np.float64))
        per_robot["rays"].append(np.full(n, group.rays, dtype=np.int64))
        per_robot["group"].append(np.full(n, g, dtype=np.int64))
        per_robot["target"].append(np.tile(np.asarray(group.target, dtype=np.float64), (n, 1)))
    return Layout(columns={k: np.concatenate(v) for k, v in per_robot.items()}, starts=tuple(starts))


def place_robots(s: Scenario, specs: list[dict], src: str, laid: Layout | None = None) -> RobotTable:
    """The robot table for the scenario's seed; ``laid``: ``layout(s)`` when already known."""
    laid = layout(s) if laid is None else laid
    radius = laid.columns["radius"]
    positions: list[np.ndarray] = []
    placed = 0
    for g, group in enumerate(s.groups):
        start, n = group.start, group.count
        pos = laid.starts[g]
        if pos is None:
            assert start.random is not None  # layout() left only a random start to draw
            earlier = np.concatenate(positions) if positions else np.empty((0, 2))
            earlier_radius = radius[:placed].copy() if positions else np.empty(0)
            rng = _group_rng(s.world.seed, g, 0)
            path = ("groups", g, "start", "random")
            pos = _random_positions(start.random, n, group.radius, rng, specs, earlier, earlier_radius, src, path)
        if start.jitter > 0:
            pos = pos + _group_rng(s.world.seed, g, 1).uniform(-start.jitter, start.jitter, size=(n, 2))
        positions.append(pos)  # a shared start is copied by the concatenation below
        placed += n
    return RobotTable(position=np.concatenate(positions), **{k: v.copy() for k, v in laid.columns.items()})


def describe_robot(s: Scenario, table: RobotTable, k: int) -> tuple[tuple, str]:
    """The key path that placed robot ``k``, and how to name it in a message."""
    g = int(table.group[k])
    local = k - int(np.searchsorted(table.group, g))
    path = ("groups", g, "start") + (("positions", local) if s.groups[g].start.kind == "positions" else ())
    return path, f"robot {local} of group {s.groups[g].name!r} at {xy(table.position[k])}"
