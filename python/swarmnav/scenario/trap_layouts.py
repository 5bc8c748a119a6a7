"""Harder random layouts for ``swarmnav.traps``: each builder returns a whole scenario document.

Families: ``long_wall`` (a wall across the way whose ends lie far beyond the vision radius, one
much farther than the other), ``maze`` (a random perfect maze: several turns, dead-end
branches, the target deep inside), ``bay`` (the target at the closed end of a narrow dead-end
bay), ``counterflow`` (two groups pass each other through one corridor), ``crowd`` (200+
robots through a corridor to one goal) and ``slits`` (walls of posts whose slits are narrower
than a robot: rays pass, robots cannot). Local frame: the robots start near the origin and
their target lies towards +x; ``traps.document`` turns the whole layout at random and checks
that a path exists (``swarmnav.scenario.reachability``).
"""
from __future__ import annotations

import math

SPACING = 2.0  # start grid spacing, m


def _wall(points, thickness: float) -> dict:
    return {"wall": {"points": [[round(x, 3), round(y, 3)] for x, y in points], "thickness": round(thickness, 3)}}


def _group(name: str, count: int, center, target, goal_radius: float = 2.0, columns: int = 3,
           spacing: float = SPACING) -> dict:
    return {"name": name, "count": int(count), "target": [round(target[0], 3), round(target[1], 3)],
            "goal_radius": round(goal_radius, 3),
            "start": {"grid": {"center": [round(center[0], 3), round(center[1], 3)], "spacing": spacing,
                               "columns": int(columns)}, "jitter": 0.3}}


def long_wall(rng) -> dict:
    """A straight wall across the way; its near end 20-35 m off the start–target line, its far end 45-70 m."""
    x = rng.uniform(8, 14)
    near, far = rng.uniform(20, 35), rng.uniform(45, 70)
    if rng.random() < 0.5:
        near, far = far, near  # which end is near is random: y = −near … +far
    tilt = math.radians(rng.uniform(-20, 20))
    a = (x - near * math.sin(tilt), -near * math.cos(tilt))
    b = (x + far * math.sin(tilt), far * math.cos(tilt))
    count = int(rng.integers(6, 13))
    target = (x + rng.uniform(6, 14), rng.uniform(-6, 6))
    return {"duration": 420, "obstacles": [_wall([a, b], rng.uniform(0.2, 0.5))],
            "groups": [_group("swarm", count, (0, 0), target, columns=int(rng.integers(2, 4)))]}


def _maze_edges(rng, cols: int, rows: int) -> set:
    """Open edges of a random perfect maze (depth-first, random neighbour order)."""
    seen, stack, open_ = {(0, 0)}, [(0, 0)], set()
    while stack:
        c, r = stack[-1]
        nbrs = [(c + dc, r + dr) for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= c + dc < cols and 0 <= r + dr < rows and (c + dc, r + dr) not in seen]
        if not nbrs:
            stack.pop()
            continue
        nxt = nbrs[int(rng.integers(len(nbrs)))]
        open_.add(frozenset([(c, r), nxt]))
        seen.add(nxt)
        stack.append(nxt)
    return open_


def _maze_cell_distances(open_: set, start) -> dict:
    dist, frontier = {start: 0}, [start]
    while frontier:
        nxt = []
        for c, r in frontier:
            for n in ((c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1)):
                if n not in dist and frozenset([(c, r), n]) in open_:
                    dist[n] = dist[(c, r)] + 1
                    nxt.append(n)
        frontier = nxt
    return dist


def _runs(segments: list) -> list:
    """Merges unit wall pieces on one grid line into maximal straight runs."""
    out = []
    for line in sorted({s[0] for s in segments}):
        ks = sorted(s[1] for s in segments if s[0] == line)
        start = prev = ks[0]
        for k in ks[1:] + [None]:
            if k is not None and k == prev + 1:
                prev = k
                continue
            out.append((line, start, prev + 1))
            if k is not None:
                start = prev = k
    return out


def maze(rng) -> dict:
    """A random perfect maze of 4-6 × 4-6 cells 4.5-6 m wide; entrance on the robots' side, target in the cell farthest from it."""
    cols, rows = int(rng.integers(4, 7)), int(rng.integers(4, 7))
    s = rng.uniform(4.5, 6.0)
    open_ = _maze_edges(rng, cols, rows)
    entry = int(rng.integers(rows))
    x0, y0 = 4.0, -rows * s / 2
    vertical, horizontal = [], []  # (line index, piece index)
    for r in range(rows):
        for c in range(cols + 1):
            outer = c in (0, cols)
            if (outer and not (c == 0 and r == entry)) or (not outer and frozenset([(c - 1, r), (c, r)]) not in open_):
                vertical.append((c, r))
    for c in range(cols):
        for r in range(rows + 1):
            if r in (0, rows) or frozenset([(c, r - 1), (c, r)]) not in open_:
                horizontal.append((r, c))
    t = rng.uniform(0.2, 0.4)
    walls = [_wall([(x0 + c * s, y0 + a * s), (x0 + c * s, y0 + b * s)], t) for c, a, b in _runs(vertical)]
    walls += [_wall([(x0 + a * s, y0 + r * s), (x0 + b * s, y0 + r * s)], t) for r, a, b in _runs(horizontal)]
    dist = _maze_cell_distances(open_, (0, entry))
    far = max(dist.values())
    goal_cells = sorted(c for c, d in dist.items() if d >= far - 1)
    gc, gr = goal_cells[int(rng.integers(len(goal_cells)))]
    target = (x0 + (gc + 0.5) * s, y0 + (gr + 0.5) * s)
    count = int(rng.integers(1, 6))
    start = (x0 - rng.uniform(5, 8), y0 + (entry + 0.5) * s + rng.uniform(-6, 6))
    return {"duration": 600, "obstacles": walls,
            "groups": [_group("swarm", count, start, target, goal_radius=1.5, columns=min(count, 2))]}


def bay(rng) -> dict:
    """A dead-end bay 3.5-5 m clear and 9-16 m deep; the target 1.5 m in front of its back wall.

    The bay's opening faces a random direction (often away from the robots)."""
    w, depth = rng.uniform(3.5, 5.0), rng.uniform(9, 16)
    t = rng.uniform(0.2, 0.4)
    cx = rng.uniform(14, 20)
    turn = rng.uniform(-math.pi, math.pi)  # the bay's axis: from its back wall to its opening
    c, s_ = math.cos(turn), math.sin(turn)
    half = w / 2 + t / 2

    def at(u, v):  # u along the axis from the back wall, v across
        return (cx + c * u - s_ * v, s_ * u + c * v)

    pts = [at(depth, half), at(0, half), at(0, -half), at(depth, -half)]
    goal_radius = 2.0
    target = at(t / 2 + 1.5, 0.0)
    count = int(rng.integers(4, 9))
    return {"duration": 360, "obstacles": [_wall(pts, t)],
            "groups": [_group("swarm", count, (0, 0), target, goal_radius=goal_radius,
                              columns=int(rng.integers(2, 4)))]}


def _barrier_with_corridor(rng, width: float, length: float, span: float, offset: float, t: float) -> list:
    """A barrier along y at x = 0, 2·span long, with one corridor (width × length, centred at y = offset) through it."""
    h = width / 2 + t / 2
    return [_wall([(-length / 2, offset + span), (-length / 2, offset + h), (length / 2, offset + h)], t),
            _wall([(-length / 2, offset - span), (-length / 2, offset - h), (length / 2, offset - h)], t)]


def counterflow(rng) -> dict:
    """Two groups swap sides through one corridor 3-5 m wide and 6-14 m long in a 50-80 m barrier."""
    width, length = rng.uniform(3.0, 5.0), rng.uniform(6, 14)
    offset = rng.uniform(-4, 4)
    t = rng.uniform(0.2, 0.4)
    walls = _barrier_with_corridor(rng, width, length, rng.uniform(25, 40), offset, t)
    gap = length / 2 + rng.uniform(8, 12)
    na, nb = int(rng.integers(4, 11)), int(rng.integers(4, 11))
    ya, yb = offset + rng.uniform(-5, 5), offset + rng.uniform(-5, 5)
    groups = [_group("east", na, (-gap, ya), (gap + rng.uniform(0, 4), yb + rng.uniform(-3, 3)), columns=3),
              _group("west", nb, (gap, yb), (-gap - rng.uniform(0, 4), ya + rng.uniform(-3, 3)), columns=3)]
    return {"duration": 360, "obstacles": walls, "groups": groups}


def crowd(rng) -> dict:
    """200-260 robots through a corridor 4-6 m wide and 6-12 m long to one goal that can hold them."""
    count = int(rng.integers(200, 261))
    width, length = rng.uniform(4.0, 6.0), rng.uniform(6, 12)
    offset = rng.uniform(-4, 4)
    t = rng.uniform(0.2, 0.4)
    walls = _barrier_with_corridor(rng, width, length, rng.uniform(50, 70), offset, t)
    goal_radius = math.sqrt(count * 1.6 / math.pi)  # about 1.6 m² per robot inside the goal
    target = (length / 2 + goal_radius + rng.uniform(3, 6), offset + rng.uniform(-3, 3))
    columns = int(rng.integers(10, 15))  # the start grid's columns run along x, its rows along y
    start = (-length / 2 - 5 - (columns - 1) * SPACING / 2, offset + rng.uniform(-8, 8))
    return {"duration": 600, "obstacles": walls,
            "groups": [_group("crowd", count, start, target, goal_radius=goal_radius, columns=columns)]}


def _slatted(a, b, post: float, slit: float, t: float) -> list:
    """Boxes along the segment a→b, `post` long, separated by slits `slit` wide (narrower than a robot)."""
    ax, ay = a
    bx, by = b
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    n = max(1, int((length + slit) // (post + slit)))
    piece = (length - (n - 1) * slit) / n
    angle = math.degrees(math.atan2(uy, ux))
    out = []
    for k in range(n):
        m = k * (piece + slit) + piece / 2
        out.append({"box": {"center": [round(ax + ux * m, 3), round(ay + uy * m, 3)],
                            "size": [round(piece, 3), round(t, 3)], "angle": round(angle, 3)}})
    return out


def slits(rng) -> dict:
    """A U or a straight barrier built of posts with slits 0.15-0.4 m wide (a robot is 0.5 m across)."""
    post, slit, t = rng.uniform(0.8, 2.0), rng.uniform(0.15, 0.4), rng.uniform(0.3, 0.6)
    x = rng.uniform(8, 12)
    if rng.random() < 0.5:  # a U opening towards the robots
        w, d = rng.uniform(8, 14), rng.uniform(5, 9)
        pieces = [((x, w / 2), (x + d, w / 2)), ((x + d, w / 2 + t / 2), (x + d, -w / 2 - t / 2)),
                  ((x + d, -w / 2), (x, -w / 2))]
        goal_x = x + d + rng.uniform(5, 10)
    else:  # a straight barrier whose ends lie 8-20 m off the line
        lo, hi = rng.uniform(8, 20), rng.uniform(8, 20)
        pieces = [((x, -lo), (x, hi))]
        goal_x = x + rng.uniform(5, 10)
    obstacles = [box for a, b in pieces for box in _slatted(a, b, post, slit, t)]
    count = int(rng.integers(6, 13))
    return {"duration": 300, "obstacles": obstacles,
            "groups": [_group("swarm", count, (0, 0), (goal_x, rng.uniform(-2, 2)), columns=int(rng.integers(2, 4)))]}


BUILDERS = {"long_wall": long_wall, "maze": maze, "bay": bay, "counterflow": counterflow, "crowd": crowd,
            "slits": slits}
