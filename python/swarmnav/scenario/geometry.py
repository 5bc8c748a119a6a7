"""Small 2-D geometry helpers for validating scenarios (numpy only, no shapely).

Conventions: points are ``(N, 2)`` float arrays; polygons are ``(K, 2)`` vertex arrays;
a *signed distance* is negative inside a shape, zero on its boundary, positive outside.
Walls are polylines of thick segments; each segment is an oriented box whose ends are
extended by ``thickness / 2`` (square caps), so consecutive segments close their corners.
The functions on normalised obstacle specs (``signed_distance``, ``obstacle_bounds``)
take the dicts produced by ``Scenario.obstacle_specs()``.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

def _as_points(points) -> np.ndarray:
    return np.asarray(points, dtype=np.float64).reshape(-1, 2)


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z-component of the cross product of 2-D vectors (broadcasting on the last axis)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def signed_area(vertices) -> float:
    """Shoelace area of a closed polygon: positive when counter-clockwise."""
    v = _as_points(vertices)
    return 0.5 * float(np.sum(cross2(v, np.roll(v, -1, axis=0))))


def make_ccw(vertices) -> np.ndarray:
    """The vertices in counter-clockwise order (reversed if they were clockwise)."""
    v = _as_points(vertices)
    return v[::-1].copy() if signed_area(v) < 0 else v.copy()


def box_corners(center, size, angle_deg: float = 0.0) -> np.ndarray:
    """The 4 corners, counter-clockwise, of a ``size = (w, h)`` box rotated by degrees."""
    hw, hh = 0.5 * float(size[0]), 0.5 * float(size[1])
    local = np.array([[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]])
    a = np.radians(angle_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return local @ rot.T + np.asarray(center, dtype=np.float64)


def wall_segment_boxes(points, thickness: float) -> list[np.ndarray]:
    """Each segment of a thick polyline as an oriented box (4 corners, counter-clockwise).

    The box is ``thickness`` wide and extends ``thickness / 2`` past both end points, so
    the boxes of consecutive segments overlap at the joint and leave no notch.
    """
    p = _as_points(points)
    boxes = []
    for a, b in zip(p[:-1], p[1:]):
        d = b - a
        length = float(np.hypot(*d))
        angle = np.degrees(np.arctan2(d[1], d[0]))
        boxes.append(box_corners((a + b) / 2, (length + thickness, thickness), angle))
    return boxes


# --- signed distances ------------------------------------------------------------------


def signed_distance_circle(points, center, radius: float) -> np.ndarray:
    """Signed distance from each point to a circle's disk."""
    p = _as_points(points)
    return np.hypot(*(p - np.asarray(center, dtype=np.float64)).T) - radius


def signed_distance_polygon(points, vertices) -> np.ndarray:
    """Signed distance from each point to a convex polygon (either orientation)."""
    p = _as_points(points)
    v = make_ccw(vertices)
    a = v[None, :, :]  # (1, K, 2): edge starts
    e = (np.roll(v, -1, axis=0) - v)[None, :, :]  # edge vectors
    ap = p[:, None, :] - a  # (N, K, 2)
    ee = np.sum(e * e, axis=2)
    # ee > 0 on every edge of a shape the engine takes; a repeated point (refused by the engine,
    # which a loader without the engine has not asked yet) measures from that point instead of 0/0.
    t = np.clip(np.divide(np.sum(ap * e, axis=2), ee, out=np.zeros(ap.shape[:2]), where=ee > 0), 0.0, 1.0)
    nearest = np.min(np.hypot(*np.moveaxis(ap - t[..., None] * e, 2, 0)), axis=1)
    # Convex and counter-clockwise: inside means left of (or on) every edge.
    inside = np.all(cross2(e, ap) >= 0.0, axis=1)
    return np.where(inside, -nearest, nearest)


def signed_distance_segment_box(points, a, b, thickness: float) -> np.ndarray:
    """Signed distance to one thick wall segment (oriented box with square caps)."""
    p = _as_points(points)
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d = b - a
    length = float(np.hypot(*d))
    # A zero-length segment (a repeated wall point, refused by the engine; see signed_distance_polygon)
    # is a square of side thickness around its point.
    u = d / length if length > 0 else np.array([1.0, 0.0])
    n = np.array([-u[1], u[0]])
    rel = p - (a + b) / 2
    qx = np.abs(rel @ u) - (length / 2 + thickness / 2)
    qy = np.abs(rel @ n) - thickness / 2
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    return outside + np.minimum(np.maximum(qx, qy), 0.0)


def signed_distance_wall(points, wall_points, thickness: float) -> np.ndarray:
    """Signed distance to a thick polyline: the minimum over its segments."""
    w = _as_points(wall_points)
    if len(w) < 2:  # a wall the engine refuses (fewer than 2 points): its one point, or nothing
        return signed_distance_segment_box(points, w[0], w[0], thickness) if len(w) else np.full(len(_as_points(points)), np.inf)
    return np.min(
        [signed_distance_segment_box(points, a, b, thickness) for a, b in zip(w[:-1], w[1:])],
        axis=0,
    )


def signed_distance(spec: dict, points) -> np.ndarray:
    """Signed distance from each point to a normalised obstacle spec (circle/polygon/wall)."""
    kind = spec["kind"]
    if kind == "circle":
        return signed_distance_circle(points, spec["center"], spec["radius"])
    if kind == "polygon":
        return signed_distance_polygon(points, spec["points"])
    if kind == "wall":
        return signed_distance_wall(points, spec["points"], spec["thickness"])
    raise ValueError(f"unknown obstacle kind {kind!r}")


def obstacle_bounds(spec: dict) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounding box ``(lo, hi)`` of a normalised obstacle spec."""
    if spec["kind"] == "circle":
        c = np.asarray(spec["center"], dtype=np.float64)
        return c - spec["radius"], c + spec["radius"]
    p = _as_points(spec["points"])
    if not len(p):  # a polygon or wall of no points (the engine refuses it): bounds that hold nothing
        return np.full(2, np.inf), np.full(2, -np.inf)
    # A square cap reaches at most thickness/2 * sqrt(2) from a wall's end point.
    pad = spec["thickness"] if spec["kind"] == "wall" else 0.0
    return p.min(axis=0) - pad, p.max(axis=0) + pad


# --- neighbour search -------------------------------------------------------------------


def close_pairs(points, cutoff: float, *, chunk: int = 1 << 21) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Yield index arrays ``(i, j)``, ``i < j``, of all point pairs closer than ``cutoff``.

    Uniform-grid cell hashing in numpy: O(N log N) for well-separated points. Pairs come
    in chunks of at most about ``chunk`` candidates, ordered by ``i``, so a caller looking
    for the first bad pair can stop early even when many points coincide.
    """
    for i, j in _grid_pairs(points, None, cutoff, chunk):
        keep = j > i
        yield i[keep], j[keep]


def near_pairs(queries, points, cutoff: float, *, chunk: int = 1 << 21) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Yield ``(q, j)``: query ``q`` is closer than ``cutoff`` to ``points[j]`` (chunks by ``q``)."""
    yield from _grid_pairs(points, queries, cutoff, chunk)


def _grid_pairs(points, queries, cutoff: float, chunk: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    p = _as_points(points)
    q = p if queries is None else _as_points(queries)
    if len(p) == 0 or len(q) == 0:
        return
    both = np.concatenate([p, q]) if queries is not None else p
    lo = both.min(axis=0)
    span = float(np.max(both.max(axis=0) - lo))
    # Cells at least `cutoff` wide make the 3x3 block around a point cover its disk;
    # wider cells (huge spans, tiny cutoffs) stay correct and keep keys inside int64.
    h = max(float(cutoff), span / 2.0**30, np.finfo(np.float64).tiny)
    width = int(np.floor(span / h)) + 3

    def keys(x):
        cells = np.floor((x - lo) / h).astype(np.int64) + 1
        return cells[:, 0] * width + cells[:, 1]

    order = np.argsort(keys(p), kind="stable")
    sorted_key = keys(p)[order]
    offsets = np.array([dx * width + dy for dx in (-1, 0, 1) for dy in (-1, 0, 1)])
    query = keys(q)[:, None] + offsets[None, :]  # (len(q), 9)
    first = np.searchsorted(sorted_key, query, side="left")
    count = np.searchsorted(sorted_key, query, side="right") - first
    per_query = count.sum(axis=1)
    n = len(q)
    bounds = np.searchsorted(np.cumsum(per_query), np.arange(chunk, per_query.sum() + chunk, chunk))
    start = 0
    for stop in np.unique(np.minimum(bounds + 1, n)):
        c = count[start:stop].ravel()
        i = np.repeat(np.repeat(np.arange(start, stop), 9), c)
        within = np.arange(int(c.sum())) - np.repeat(np.cumsum(c) - c, c)
        j = order[np.repeat(first[start:stop].ravel(), c) + within]
        d = p[j] - q[i]
        near = np.einsum("ij,ij->i", d, d) < cutoff * cutoff
        yield i[near], j[near]
        start = stop
