"""Is there a path? A grid search over a scenario's free space, used to draw only solvable layouts.

The world is rasterised into square cells; a cell is free when its centre is farther than
``clearance`` from every obstacle (the obstacles grown by a disc of that radius, the
configuration space of a round robot). Distances are computed by a wavefront over the
8-connected grid (steps of 1 and √2 cells), so a path length is exact up to the grid's
octile error (at most 8 % longer than the Euclidean shortest path in the free cells).

>>> from swarmnav.scenario import reachability, traps
>>> s = traps.scenario("maze", seed=1)                          # doctest: +SKIP
>>> reachability.path_lengths(s, clearance=0.35)               # doctest: +SKIP
array([31.2, 33.0, ...])                                        # one per robot, inf if cut off
"""
from __future__ import annotations

import heapq
import math

import numpy as np

from . import geometry

SQRT2 = math.sqrt(2.0)


def free_grid(specs: list[dict], lo, hi, cell: float, clearance: float) -> tuple[np.ndarray, np.ndarray]:
    """Free cells of the box [lo, hi]: ``(free[ny, nx], origin)`` with cell centres origin + (i+½)·cell."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    nx, ny = (int(math.ceil(v)) for v in (hi - lo) / cell)
    xs = lo[0] + (np.arange(nx) + 0.5) * cell
    ys = lo[1] + (np.arange(ny) + 0.5) * cell
    gx, gy = np.meshgrid(xs, ys)
    points = np.column_stack([gx.ravel(), gy.ravel()])
    clear = np.full(len(points), np.inf)
    for spec in specs:
        blo, bhi = geometry.obstacle_bounds(spec)
        near = np.all((points >= blo - clearance - cell) & (points <= bhi + clearance + cell), axis=1)
        if near.any():
            clear[near] = np.minimum(clear[near], geometry.signed_distance(spec, points[near]))
    return (clear > clearance).reshape(ny, nx), lo


def distance_field(free: np.ndarray, sources: np.ndarray, stop=None) -> np.ndarray:
    """Octile path length (in cells) from the nearest source cell to every free cell; inf elsewhere.

    Dijkstra over the 8-connected free cells; a diagonal step may not cut a blocked corner.
    ``stop``: cells whose values are wanted; the search ends once all of them are settled.
    """
    ny, nx = free.shape
    flat = free.ravel().tolist()
    dist = [math.inf] * (nx * ny)
    heap = []
    for k in np.flatnonzero((sources & free).ravel()).tolist():
        dist[k] = 0.0
        heap.append((0.0, k))
    heapq.heapify(heap)
    pending = set(np.flatnonzero(stop.ravel()).tolist()) if stop is not None else None
    steps = [(dy, dx, SQRT2 if dy and dx else 1.0) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]
    while heap:
        d, k = heapq.heappop(heap)
        if d > dist[k]:
            continue
        if pending is not None:
            pending.discard(k)
            if not pending:
                break
        y, x = divmod(k, nx)
        for dy, dx, w in steps:
            yy, xx = y + dy, x + dx
            if not (0 <= yy < ny and 0 <= xx < nx):
                continue
            j = yy * nx + xx
            if not flat[j] or (dy and dx and not (flat[yy * nx + x] and flat[y * nx + xx])):
                continue
            nd = d + w
            if nd < dist[j]:
                dist[j] = nd
                heapq.heappush(heap, (nd, j))
    return np.asarray(dist).reshape(ny, nx)


def path_lengths(scenario, clearance: float | None = None, cell: float = 0.2, margin: float = 6.0) -> np.ndarray:
    """Length of the shortest free path, in metres, from each robot's start into its goal disc.

    ``clearance``: how far a path keeps from every obstacle (default: each robot's own radius,
    the body only). ``inf`` for a robot with no path. The search area is the box around the
    obstacles, starts and targets, grown by ``margin`` (paths may go round the outside).
    """
    table = scenario.robot_table()
    specs = scenario.obstacle_specs()
    points = [table.position, table.target]
    for spec in specs:
        points += list(geometry.obstacle_bounds(spec))
    allp = np.vstack([np.atleast_2d(p) for p in points])
    lo, hi = allp.min(axis=0) - margin, allp.max(axis=0) + margin
    out = np.full(len(table), np.inf)
    clear = table.radius if clearance is None else np.full(len(table), float(clearance))
    keys = sorted({(float(clear[i]), float(table.target[i][0]), float(table.target[i][1]), float(table.goal_radius[i]))
                   for i in range(len(table))})
    for c, tx, ty, gr in keys:
        members = [i for i in range(len(table))
                   if (float(clear[i]), float(table.target[i][0]), float(table.target[i][1]), float(table.goal_radius[i]))
                   == (c, tx, ty, gr)]
        free, origin = free_grid(specs, lo, hi, cell, c)
        ny, nx = free.shape
        gy, gx = np.mgrid[0:ny, 0:nx]
        goal = np.hypot(origin[0] + (gx + 0.5) * cell - tx, origin[1] + (gy + 0.5) * cell - ty) <= gr
        cells = np.floor((table.position[members] - origin) / cell).astype(int)
        stop = np.zeros_like(free)
        stop[cells[:, 1], cells[:, 0]] = free[cells[:, 1], cells[:, 0]]
        field = distance_field(free, goal, stop if stop.any() else None)
        for i, (ix, iy) in zip(members, cells):
            # the start is within half a cell of its cell centre
            out[i] = field[iy, ix] * cell + cell * SQRT2 / 2 if free[iy, ix] else np.inf
    return out


def solvable(scenario, clearance: float | None = None, cell: float = 0.2) -> bool:
    """True when every robot has a free path (at ``clearance`` from the obstacles) into its goal disc."""
    return bool(np.all(np.isfinite(path_lengths(scenario, clearance, cell))))
