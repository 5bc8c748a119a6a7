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

#: Box2D's linear slop (m): it welds polygon vertices closer than about half of this,
#: and asserts (aborting the process) on the degenerate polygon that results.
MIN_VERTEX_DISTANCE = 0.005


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
    t = np.clip(np.sum(ap * e, axis=2) / np.sum(e * e, axis=2), 0.0, 1.0)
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
    u = d / length
    n = np.array([-u[1], u[0]])
    rel = p - (a + b) / 2
    qx = np.abs(rel @ u) - (length / 2 + thickness / 2)
    qy = np.abs(rel @ n) - thickness / 2
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    return outside + np.minimum(np.maximum(qx, qy), 0.0)


def signed_distance_wall(points, wall_points, thickness: float) -> np.ndarray:
    """Signed distance to a thick polyline: the minimum over its segments."""
    w = _as_points(wall_points)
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
    # A square cap reaches at most thickness/2 * sqrt(2) from a wall's end point.
    pad = spec["thickness"] if spec["kind"] == "wall" else 0.0
    return p.min(axis=0) - pad, p.max(axis=0) + pad


# --- polygon and polyline checks --------------------------------------------------------


def _segments_intersect(p1, p2, q1, q2) -> bool:
    """Closed segments p1p2 and q1q2 share a point (touching and collinear overlap count)."""

    def orient(a, b, c):
        return float(cross2(b - a, c - a))

    def on_segment(a, b, c):  # c collinear with ab: is it within the segment's box?
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(
            a[1], b[1]
        )

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    if ((d1 > 0) != (d2 > 0)) and d1 != 0 and d2 != 0 and ((d3 > 0) != (d4 > 0)) and d3 != 0 and d4 != 0:
        return True
    return (
        (d1 == 0 and on_segment(q1, q2, p1))
        or (d2 == 0 and on_segment(q1, q2, p2))
        or (d3 == 0 and on_segment(p1, p2, q1))
        or (d4 == 0 and on_segment(p1, p2, q2))
    )


def close_vertices(vertices, min_distance: float = MIN_VERTEX_DISTANCE) -> tuple[int, int] | None:
    """The first pair of vertex indices closer than ``min_distance``, or None."""
    v = _as_points(vertices)
    for i in range(len(v)):
        for j in range(i + 1, len(v)):
            if np.hypot(*(v[j] - v[i])) < min_distance:
                return i, j
    return None


def collinear_vertex(vertices, tolerance: float = MIN_VERTEX_DISTANCE) -> int | None:
    """The first vertex lying (within ``tolerance`` m) on the line through its neighbours."""
    v = _as_points(vertices)
    k = len(v)
    for i in range(k):
        prev, cur, nxt = v[i - 1], v[i], v[(i + 1) % k]
        chord = nxt - prev
        length = float(np.hypot(*chord))
        offset = abs(float(cross2(chord, cur - prev)))
        if length == 0.0 or offset / length < tolerance:
            return i
    return None


def self_intersection(vertices) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges (edge i runs from vertex i to i+1) that meet."""
    v = _as_points(vertices)
    k = len(v)
    for i in range(k):
        for j in range(i + 2, k):
            if i == 0 and j == k - 1:  # the closing edge is adjacent to edge 0
                continue
            if _segments_intersect(v[i], v[(i + 1) % k], v[j], v[(j + 1) % k]):
                return i, j
    return None


def nonconvex_vertex(vertices) -> int | None:
    """The first vertex where a simple polygon turns against its overall orientation."""
    v = _as_points(vertices)
    turns = cross2(v - np.roll(v, 1, axis=0), np.roll(v, -1, axis=0) - v)
    bad = np.flatnonzero(np.sign(turns) != np.sign(signed_area(v)))
    return int(bad[0]) if bad.size else None


def polygon_problem(vertices) -> str | None:
    """Why Box2D could not take these vertices as a convex polygon, or None if it can.

    Checks, in this order: vertices closer than 5 mm, collinear consecutive vertices,
    crossing edges, a reflex vertex. Either orientation is accepted.
    """
    v = _as_points(vertices)
    pair = close_vertices(v)
    if pair is not None:
        i, j = pair
        gap = float(np.hypot(*(v[j] - v[i])))
        return (
            f"points[{i}] and points[{j}] are {gap:.4g} m apart: vertices closer than "
            f"{MIN_VERTEX_DISTANCE} m count as duplicates"
        )
    c = collinear_vertex(v)
    if c is not None:
        k = len(v)
        return (
            f"points[{c}] {_fmt(v[c])} is collinear with its neighbours points[{(c - 1) % k}] "
            f"and points[{(c + 1) % k}]: remove it"
        )
    edges = self_intersection(v)
    if edges is not None:
        i, j = edges
        return f"the polygon is self-intersecting: edge {i} crosses edge {j}"
    bend = nonconvex_vertex(v)
    if bend is not None:
        i = bend
        return (
            f"the polygon is not convex (it turns the other way at points[{i}] {_fmt(v[i])}): "
            "split it into convex polygons"
        )
    return None


def _fmt(p) -> str:
    return f"({p[0]:.3g}, {p[1]:.3g})"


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
