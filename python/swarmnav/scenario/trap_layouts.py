"""Harder random layouts for ``swarmnav.traps``: each builder returns a whole scenario document.

Families: ``long_wall`` (a wall across the way whose ends lie far beyond the vision radius, one
much farther than the other), ``maze`` (a random perfect maze: several turns, dead-end
branches, the target deep inside), ``bay`` (the target at the closed end of a narrow dead-end
bay), ``counterflow`` (two groups pass each other through one corridor), ``crowd`` (200+
robots through a corridor to one goal), ``slits`` (walls of posts whose slits are narrower
than a robot: rays pass, robots cannot), ``dead_end`` (30-60 robots packed into a closed bay
whose far end holds the goal), ``evacuation`` (40-100 robots leave a closed room by its one
door), ``office`` (groups in 3-6 rooms off one corridor head for the lobby at its end) and
``rows`` (parallel rows of shelves, tables or crops with aisles 2-3 robot diameters wide
between the robots and their goal). Local frame: the robots start near the origin and
their target lies towards +x; ``traps.document`` turns the whole layout at random and checks
that a path exists (``swarmnav.scenario.reachability``).
"""
from __future__ import annotations

import math

SPACING = 2.0  # start grid spacing, m
ROBOT_RADIUS = 0.25  # the documents set no robot radius: the schema's default
CROWDED_SPACING = 1.25  # start grid spacing in rooms: two radii plus twice the 0.3 m jitter, and a little
# A start grid point keeps this far from every wall face: the reachability clearance (0.35), the
# jitter's reach (0.3·√2) and half a reachability cell's diagonal (0.14), so the start cell is free.
START_MARGIN = 1.0


def _wall(points, thickness: float) -> dict:
    return {"wall": {"points": [[round(x, 3), round(y, 3)] for x, y in points], "thickness": round(thickness, 3)}}


def _group(name: str, count: int, center, target, goal_radius: float = 2.0, columns: int = 3,
           spacing: float = SPACING) -> dict:
    return {"name": name, "count": int(count), "target": [round(target[0], 3), round(target[1], 3)],
            "goal_radius": round(goal_radius, 3),
            "start": {"grid": {"center": [round(center[0], 3), round(center[1], 3)], "spacing": spacing,
                               "columns": int(columns)}, "jitter": 0.3}}


def _box(center, size, angle: float = 0.0) -> dict:
    return {"box": {"center": [round(center[0], 3), round(center[1], 3)], "size": [round(size[0], 3), round(size[1], 3)],
                    "angle": round(angle, 3)}}


def _goal_radius_holding(count: int, factor: float) -> float:
    """The radius of a goal disc whose area is `factor` times the robots' total disc area."""
    return ROBOT_RADIUS * math.sqrt(factor * count)


def _room_with_door(center, half, t: float, side: int, offset: float, door: float) -> tuple[dict, list]:
    """A closed rectangular room as one wall whose two ends are the jambs of its only door, and the
    door's line (its clear opening on the wall's centre line, for the door-flow metric).

    `half`: the clear half sizes (to the walls' inner faces); `side`: 0 east, 1 north, 2 west,
    3 south; `offset`: the door's centre from the side's middle; `door`: its clear width."""
    cx, cy = center
    x, y = half[0] + t / 2, half[1] + t / 2  # the walls' centre lines
    corners = [(cx + x, cy - y), (cx + x, cy + y), (cx - x, cy + y), (cx - x, cy - y)]  # anticlockwise
    a, b = corners[side], corners[(side + 1) % 4]
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
    mx, my = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
    jamb = door / 2 + t / 2  # a wall's square cap reaches t/2 past its end point

    def along(d):
        return (mx + ux * (offset + d), my + uy * (offset + d))

    ring = [corners[(side + k) % 4] for k in range(1, 5)]  # from the door round the room back to it
    line = [[round(float(c), 3) for c in along(d)] for d in (-door / 2, door / 2)]
    return _wall([along(jamb)] + ring + [along(-jamb)], t), line


def _door(name: str, line: list) -> dict:
    return {"name": name, "line": line}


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
    """Boxes along the segment a→b, `post` long, separated by slits `slit` wide (in ``slits``, narrower than a robot)."""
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


def dead_end(rng) -> dict:
    """30-60 robots into a closed bay (±30° off their way), 0.6-2 m wider, 4-10 m deeper than its goal disc (2.5-3.5× their area)."""
    count = int(rng.integers(30, 61))
    goal_radius = _goal_radius_holding(count, rng.uniform(2.5, 3.5))
    width = 2 * goal_radius + rng.uniform(0.6, 2.0)  # clear, between the side walls' inner faces
    depth = 2 * goal_radius + 0.3 + rng.uniform(4, 10)  # clear, from the opening to the back wall
    t = rng.uniform(0.2, 0.4)
    spacing, columns = rng.uniform(1.3, 2.0), int(rng.integers(5, 9))
    opening = (columns - 1) * spacing / 2 + START_MARGIN + rng.uniform(4, 8)
    tilt = math.radians(rng.uniform(-30, 30))
    c, s_ = math.cos(tilt), math.sin(tilt)

    def at(u, v):  # u from the opening into the bay, v across
        return (opening + c * u - s_ * v, s_ * u + c * v)

    half, back = width / 2 + t / 2, depth + t / 2
    walls = [_wall([at(0, half), at(back, half), at(back, -half), at(0, -half)], t)]
    target = at(depth - 0.3 - goal_radius, 0.0)  # 0.3 m clear of the back wall
    return {"duration": 600, "obstacles": walls,
            "groups": [_group("swarm", count, (0, 0), target, goal_radius=goal_radius, columns=columns,
                              spacing=spacing)]}


def evacuation(rng) -> dict:
    """40-100 robots leave a closed room by its one door (1.2-2.5 m, on any side) for a goal 3-8 m outside it."""
    count = int(rng.integers(40, 101))
    spacing = rng.uniform(CROWDED_SPACING, 1.6)
    columns = int(round(math.sqrt(count))) + int(rng.integers(-1, 2))
    grid_rows = -(-count // columns)
    half = ((columns - 1) * spacing / 2 + START_MARGIN + rng.uniform(0.3, 2.0),
            (grid_rows - 1) * spacing / 2 + START_MARGIN + rng.uniform(0.3, 2.0))
    t = rng.uniform(0.2, 0.4)
    door, side = rng.uniform(1.2, 2.5), int(rng.integers(4))
    along = half[1] if side in (0, 2) else half[0]  # the door's side, half its clear length
    offset = rng.uniform(-1, 1) * (along - door / 2 - 0.3)
    goal_radius = _goal_radius_holding(count, rng.uniform(3.0, 4.0))
    target = (half[0] + t + rng.uniform(3, 8) + goal_radius, rng.uniform(-0.5, 0.5) * half[1])
    room, line = _room_with_door((0, 0), half, t, side, offset, door)
    return {"duration": 900, "obstacles": [room], "doors": [_door("exit", line)],
            "groups": [_group("occupants", count, (0, 0), target, goal_radius=goal_radius, columns=columns,
                              spacing=spacing)]}


def _office_rooms(rng, rooms: int, corridor: float, t: float) -> tuple[list, list, list, list]:
    """The rooms off the corridor (along +x from x = 0, each side from its west end): their walls,
    their clear centres, where each side's row of rooms ends (its last east wall's centre line), and
    their doors."""
    walls: list = []
    doors: list = []
    centres: list = []
    ends = [0.0, 0.0]  # north, south
    for _ in range(rooms):
        north = int(rng.integers(2))  # 1: north of the corridor (its door on its south side)
        width, depth = rng.uniform(4.6, 6.0), rng.uniform(4.0, 6.0)  # clear
        door = rng.uniform(1.2, 1.6)
        k = 0 if north else 1
        x0 = ends[k] + t if ends[k] > 0 else 0.0  # the west wall's centre line: touching the last room's east wall
        cx = x0 + t / 2 + width / 2
        cy = (corridor / 2 + t + depth / 2) * (1 if north else -1)  # its corridor wall is the corridor's
        offset = rng.uniform(-1, 1) * (width / 2 - door / 2 - 0.3)
        room, line = _room_with_door((cx, cy), (width / 2, depth / 2), t, 3 if north else 1, offset, door)
        walls.append(room)
        doors.append(_door(f"room{len(centres)}", line))
        centres.append((cx, cy))
        ends[k] = x0 + t + width
    return walls, centres, ends, doors


def office(rng) -> dict:
    """3-6 rooms (4.6-6 × 4-6 m, doors 1.2-1.6 m) off a 2-3 m corridor; groups of 2-6 in 2+ rooms head for its end's lobby."""
    rooms, corridor, t = int(rng.integers(3, 7)), rng.uniform(2.0, 3.0), rng.uniform(0.15, 0.3)
    walls, centres, ends, doors = _office_rooms(rng, rooms, corridor, t)
    lobby_x = max(ends) + rng.uniform(2, 5)  # the lobby's west wall, a bare stretch of corridor before it
    wall_y = corridor / 2 + t / 2
    walls.append(_wall([(0, -wall_y), (0, wall_y)], t))  # the corridor's closed west end
    for end, y in zip(ends, (wall_y, -wall_y)):  # the corridor's sides past the rooms (a side may have none)
        walls.append(_wall([(end, y), (lobby_x, y)], t))
    occupied = sorted(int(k) for k in rng.choice(rooms, size=int(rng.integers(2, rooms + 1)), replace=False))
    counts = [int(rng.integers(2, 7)) for _ in occupied]
    goal_radius = max(1.5, _goal_radius_holding(sum(counts), rng.uniform(3.0, 4.0)))
    lobby = (goal_radius + rng.uniform(1, 3), max(goal_radius + rng.uniform(1, 3), corridor / 2 + t + 1.0))
    target = (lobby_x + t / 2 + lobby[0], 0.0)
    lobby_room, lobby_door = _room_with_door(target, lobby, t, 2, 0.0, corridor)  # its door is the corridor's end
    walls.append(lobby_room)
    groups = [_group(f"room{k}", n, centres[k], target, goal_radius=goal_radius, columns=min(n, 3),
                     spacing=CROWDED_SPACING) for k, n in zip(occupied, counts)]
    doors = [doors[k] for k in occupied] + [_door("lobby", lobby_door)]
    return {"duration": 600, "obstacles": walls, "doors": doors, "groups": groups}


ROW_STYLES = {"shelves": (0.5, 1.0), "tables": (0.8, 1.6), "crops": (0.3, 0.6)}  # a row's depth across, m


def _furniture_row(style: str, x0: float, x1: float, y: float, depth: float, aisle: float, rng) -> list:
    """One row along x from x0 to x1 at y: a shelf (one box), tables (boxes with cross aisles) or crops (a thick wall)."""
    if style == "shelves":
        return [_box(((x0 + x1) / 2, y), (x1 - x0, depth))]
    if style == "tables":
        return _slatted((x0, y), (x1, y), rng.uniform(1.5, 3.0), aisle, depth)
    return [_wall([(x0 + depth / 2, y), (x1 - depth / 2, y)], depth)]  # its square caps reach x0 and x1


def rows(rng) -> dict:
    """3-7 rows 8-20 m long (shelves, tables, crops) across a closed room, aisles 1.1-1.6 m; 6-20 robots cross to a goal past them."""
    count, row_count, row_length = int(rng.integers(6, 21)), int(rng.integers(3, 8)), rng.uniform(8, 20)
    style = list(ROW_STYLES)[int(rng.integers(len(ROW_STYLES)))]
    depth = rng.uniform(*ROW_STYLES[style])
    aisle = rng.uniform(2, 3) * 2 * ROBOT_RADIUS + 0.1  # 2-3 diameters; 0.1 m so a turned grid still finds the way
    width = row_count * depth + (row_count + 1) * aisle  # clear; the outer rows leave an aisle along each side wall
    spacing = rng.uniform(CROWDED_SPACING, 1.6)
    grid_rows = int((width - 2 * START_MARGIN) // spacing) + 1
    columns = -(-count // grid_rows)
    front = (columns - 1) * spacing / 2 + START_MARGIN  # the start block's half length plus its margin
    west, rows_x = -front - rng.uniform(0, 1), front + rng.uniform(1.5, 4)
    goal_radius = _goal_radius_holding(count, rng.uniform(2.5, 3.5))
    target = (rows_x + row_length + rng.uniform(1.5, 3) + goal_radius,
              rng.uniform(-1, 1) * (width / 2 - goal_radius - 0.3))
    east = target[0] + goal_radius + rng.uniform(0.5, 2)
    t = rng.uniform(0.2, 0.4)
    x0, x1, y = west - t / 2, east + t / 2, width / 2 + t / 2
    obstacles = [_wall([(x0, -y), (x1, -y), (x1, y), (x0, y), (x0, -y)], t)]
    for j in range(row_count):
        yj = -width / 2 + aisle + depth / 2 + j * (depth + aisle)
        obstacles += _furniture_row(style, rows_x, rows_x + row_length, yj, depth, aisle, rng)
    return {"duration": 600, "obstacles": obstacles,
            "groups": [_group("swarm", count, (0, 0), target, goal_radius=goal_radius, columns=columns,
                              spacing=spacing)]}


BUILDERS = {"long_wall": long_wall, "maze": maze, "bay": bay, "counterflow": counterflow, "crowd": crowd,
            "slits": slits, "dead_end": dead_end, "evacuation": evacuation, "office": office, "rows": rows}
