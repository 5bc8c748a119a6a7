"""Static pictures of a run (matplotlib, headless-safe): the paper's Fig. 4 and Figs. 5–7.

Every drawing function takes a :class:`swarmnav.Result` and an optional Axes (or Figure), so
a notebook user composes figures; the ``save_*`` functions write PNGs atomically.

>>> import swarmnav, swarmnav.pictures.plot
>>> r = swarmnav.load_run("runs/paper-wall")          # written by `swarmnav run ... --out runs/paper-wall`
>>> ax = swarmnav.pictures.plot.trajectories(r)       # Fig. 4 style
>>> fig = swarmnav.pictures.plot.snapshots(r, 6)      # Figs. 5-7 style
"""
from __future__ import annotations

import io
import math
from typing import Any, Optional, Sequence

import numpy as np

from .cost import check_sight

# Strong, mutually distinct colours, none grey (grey is for obstacles) and none pale (they
# vanish on white): matplotlib's tab10 without its grey, then navy, maroon, magenta, gold,
# teal and black (from Trubetskoy's "distinct colours"), chosen to stay apart from tab10.
_PALETTE = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
    "#17becf", "#000075", "#800000", "#f032e6", "#e6b800", "#469990", "#000000",
)

OBSTACLE_FACE = "0.62"
OBSTACLE_EDGE = "0.15"
GOAL_COLOUR = "#1a9850"
SIGHT_COLOUR = "0.2"
#: How a caller leaves the lines of sight out (said when drawing them would take too long).
NO_SIGHT = "--no-sight (sight=False)"
COLLISION_COLOUR = "red"
# One marker shape per intermediate moment in Fig. 4 (the colour stays the robot's).
SNAPSHOT_MARKERS = ("s", "^", "D", "p", "v", "h", "<", ">")
_MARKER_BOOST = {"^": 1.2, "v": 1.2, "<": 1.2, ">": 1.2, "p": 1.15, "h": 1.1}  # equal visual weight


def _pyplot():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display() -> bool:
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def robot_colours(n: int) -> list:
    """n distinguishable RGBA colours; robot i gets colour i.

    Up to 15 robots every colour is different; beyond that they repeat with a darker or
    lighter shade, so neighbours in index order still differ.
    """
    from matplotlib.colors import to_rgba

    base = [np.array(to_rgba(c)) for c in _PALETTE]
    out = []
    for i in range(n):
        c = base[i % len(base)].copy()
        cycle = i // len(base)
        if cycle:
            amount = (0.45, 0.3, 0.6, 0.2, 0.52, 0.38, 0.15, 0.25)[(cycle - 1) % 8]
            towards_white = cycle % 2 == 1 or c[:3].mean() < 0.25
            c[:3] = c[:3] + amount * ((1.0 if towards_white else 0.0) - c[:3])
        out.append(tuple(float(v) for v in c))
    return out


def group_colours(n: int) -> list:
    """Colours for group targets: green for a single group, else one per group."""
    if n == 1:
        return [GOAL_COLOUR]
    return ["#1a9850", "#542788", "#b35806", "#2166ac", "#c51b7d", "#4d9221"][:n] + [GOAL_COLOUR] * max(0, n - 6)


# --- scene pieces -----------------------------------------------------------------------


def obstacle_patches(scenario) -> list:
    """Polygons (as N×2 arrays) and circles (as (center, radius)) for every obstacle."""
    from ..scenario.geometry import wall_segment_boxes

    shapes: list[tuple[str, Any]] = []
    for spec in scenario.obstacle_specs():
        if spec["kind"] == "circle":
            shapes.append(("circle", (tuple(spec["center"]), float(spec["radius"]))))
        elif spec["kind"] == "polygon":
            shapes.append(("polygon", np.asarray(spec["points"], float)))
        else:
            for corners in wall_segment_boxes(spec["points"], spec["thickness"]):
                shapes.append(("polygon", np.asarray(corners, float)))
    return shapes


def draw_obstacles(ax, scenario, *, zorder: float = 2) -> None:
    """Filled grey shapes with a dark outline for every obstacle (walls as their thick segments)."""
    from matplotlib.patches import Circle, Polygon

    style = dict(facecolor=OBSTACLE_FACE, edgecolor=OBSTACLE_EDGE, linewidth=0.9, zorder=zorder)
    for kind, shape in obstacle_patches(scenario):
        if kind == "circle":
            ax.add_patch(Circle(shape[0], shape[1], **style))
        else:
            ax.add_patch(Polygon(shape, closed=True, **style))


def draw_targets(ax, scenario, *, labels: Optional[bool] = None) -> None:
    """Each group's target (star) and goal circle (dashed); labelled when there are several groups."""
    from matplotlib.patches import Circle

    colours = group_colours(len(scenario.groups))
    if labels is None:
        labels = len(scenario.groups) > 1
    for g, colour in zip(scenario.groups, colours):
        ax.add_patch(Circle(tuple(g.target), g.goal_radius, facecolor=colour, alpha=0.08, edgecolor="none", zorder=1))
        ax.add_patch(Circle(tuple(g.target), g.goal_radius, facecolor="none", edgecolor=colour,
                            linestyle="--", linewidth=1.3, zorder=3))
        ax.plot(*g.target, marker="*", color=colour, markeredgecolor="white", markeredgewidth=0.6,
                markersize=14, zorder=8, linestyle="none")
        if labels:
            ax.annotate(g.name, tuple(g.target), xytext=(0, 9), textcoords="offset points", ha="center",
                        va="bottom", fontsize=8, color=colour, zorder=9)


def draw_robots(ax, positions, radius, colours, *, edge="black", linewidth=0.6, zorder=6, alpha=1.0,
                face=True):
    """Robot disks at their true radius (one EllipseCollection, fast for thousands)."""
    from matplotlib.collections import EllipseCollection

    d = 2 * np.asarray(radius, float)
    coll = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=np.asarray(positions),
                             offset_transform=ax.transData, facecolors=colours if face else "white",
                             edgecolors=edge if face else colours, linewidths=linewidth, zorder=zorder,
                             alpha=alpha)
    ax.add_collection(coll)
    return coll


def sight_segments(positions: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Line-of-sight pairs as a K×2×2 array of segments for a LineCollection."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return np.stack([positions[pairs[:, 0]], positions[pairs[:, 1]]], axis=1) if len(pairs) else np.zeros((0, 2, 2))


def draw_sight(ax, positions, pairs, *, colour=SIGHT_COLOUR, linewidth=0.8, alpha=0.55, zorder=5):
    """Lines between the robots that see each other."""
    from matplotlib.collections import LineCollection

    coll = LineCollection(sight_segments(np.asarray(positions), pairs), colors=colour, linewidths=linewidth,
                          alpha=alpha, zorder=zorder)
    ax.add_collection(coll)
    return coll


def scene_limits(result, frames: Optional[slice] = None, pad: Optional[float] = None):
    """(xlim, ylim) that hold every path, start and target, plus the obstacles near them.

    Obstacles far from where the robots went (a 40 m wall they never reach the end of) are
    cut off rather than shrinking the robots to dots.
    """
    from ..scenario.geometry import obstacle_bounds

    pos = result.positions if frames is None else result.positions[frames]
    pts = pos.reshape(-1, 2)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    for g in result.scenario.groups:
        t = np.asarray(g.target, float)
        lo, hi = np.minimum(lo, t - g.goal_radius), np.maximum(hi, t + g.goal_radius)
    if pad is None:
        pad = max(1.5, 0.5 * float(np.max(result.robots.vision_radius)))
    lo, hi = lo - pad, hi + pad
    reach_lo, reach_hi = lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo)
    for spec in result.scenario.obstacle_specs():
        olo, ohi = obstacle_bounds(spec)
        if np.all(ohi >= reach_lo) and np.all(olo <= reach_hi):
            lo = np.minimum(lo, np.maximum(olo - 0.5, reach_lo))
            hi = np.maximum(hi, np.minimum(ohi + 0.5, reach_hi))
    return (float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1]))


def _style_axes(ax, limits, *, labels=True) -> None:
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_aspect("equal", adjustable="box")
    if labels:
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.25, linewidth=0.6)
    ax.set_axisbelow(True)


def frame_of_step(result, step: int) -> int:
    """The recorded frame at (or just before) a simulation step."""
    every = max(int(result.scenario.world.record_every), 1)
    return int(min(max(int(step) // every, 0), result.positions.shape[0] - 1))


def snapshot_frames(result, count: int, *, include_ends: bool = False) -> list[int]:
    """``count`` frame indices evenly spaced in time (strictly inside the run unless ``include_ends``)."""
    last = result.positions.shape[0] - 1
    if count <= 0 or last <= 0:
        return [] if not include_ends else [0]
    if include_ends:
        points = np.linspace(0, last, count) if count > 1 else np.array([last])
    else:
        points = np.linspace(0, last, count + 2)[1:-1]
    return sorted(set(int(round(p)) for p in points))


def _summary(result) -> str:
    m = result.metrics
    c = m["collisions"]
    n = c["robot_robot"] + c["robot_obstacle"]
    return (f"{m['arrived']}/{m['robots']} arrived, {n} collision{'s' if n != 1 else ''}, "
            f"{m['sim_time']:.1f} s")


def _collision_points(result) -> np.ndarray:
    pts = [result.positions[frame_of_step(result, step), a] for step, _with_obstacle, a, _b in result.collisions]
    return np.asarray(pts, float).reshape(-1, 2)


# --- Fig. 4 -----------------------------------------------------------------------------


def trajectories(result, ax=None, *, title: Optional[str] = None, snapshots: Optional[int] = None,
                 sight: bool = True, labels: Optional[bool] = None, legend: bool = True):
    """The paper's Fig. 4: obstacles, every robot's path in its own colour, the robots at a few
    intermediate times with the lines of sight between robots that see each other, start and
    end positions, target and goal circle, collisions (red crosses).

    ``snapshots``: how many intermediate times (default 4, fewer for big swarms); ``labels``:
    robot numbers beside the start positions (default: up to 30 robots). Returns the Axes.
    """
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(10, 6.5), dpi=110, layout="constrained")
    from matplotlib.lines import Line2D

    scenario = result.scenario
    pos = result.positions
    n = pos.shape[1]
    colours = robot_colours(n)
    radius = result.robots.radius
    if snapshots is None:
        snapshots = 4 if n <= 50 else 2
    if labels is None:
        labels = n <= 30
    draw_obstacles(ax, scenario)
    draw_targets(ax, scenario)
    width = 1.3 if n <= 30 else 0.6
    for i in range(n):
        ax.plot(pos[:, i, 0], pos[:, i, 1], color=colours[i], linewidth=width, alpha=0.9, zorder=4,
                solid_capstyle="round")
    frames = snapshot_frames(result, snapshots)
    if sight:
        check_sight(result, frames, how_to_skip=NO_SIGHT)
    limits = scene_limits(result)
    size = 7.0 if n <= 30 else 4.5
    for k, f in enumerate(frames):
        if sight:
            draw_sight(ax, pos[f], result.sight_pairs(f), linewidth=0.9 if n <= 30 else 0.4)
        marker = SNAPSHOT_MARKERS[k % len(SNAPSHOT_MARKERS)]
        ax.scatter(pos[f, :, 0], pos[f, :, 1], s=(size * _MARKER_BOOST.get(marker, 1.0)) ** 2, marker=marker,
                   c=colours, edgecolors="0.15", linewidths=0.6, zorder=6)
    draw_robots(ax, pos[0], radius, colours, face=False, linewidth=1.0, zorder=6)
    draw_robots(ax, pos[-1], radius, colours, zorder=7, edge="black", linewidth=1.8 if n <= 30 else 0.7)
    for f in list(frames) + [len(pos) - 1]:
        draw_headings(ax, result, f)
    if labels:
        for i in range(n):
            ax.annotate(str(i), tuple(pos[0, i]), xytext=(-5, 0), textcoords="offset points", ha="right",
                        va="center", fontsize=7, color=colours[i], zorder=9)
    hits = _collision_points(result)
    if len(hits):
        ax.plot(hits[:, 0], hits[:, 1], linestyle="none", marker="x", color=COLLISION_COLOUR, markersize=10,
                mew=2.2, zorder=10)
    ax.set_title(title or f"{scenario.name}: {_summary(result)}")
    _style_axes(ax, limits)
    if legend:
        handles = [
            Line2D([], [], color=colours[0], linewidth=1.5, label="path (one colour per robot)"),
            Line2D([], [], linestyle="none", marker="o", markerfacecolor="white", markeredgecolor=colours[0],
                   label="start"),
            *[Line2D([], [], linestyle="none", marker=SNAPSHOT_MARKERS[k % len(SNAPSHOT_MARKERS)], markersize=6,
                     markerfacecolor="0.6", markeredgecolor="0.15", label=f"at t = {result.times[f]:.1f} s")
              for k, f in enumerate(frames)],
            Line2D([], [], linestyle="none", marker="o", markerfacecolor=colours[0], markeredgecolor="black",
                   markeredgewidth=1.8, label="end"),
        ]
        if sight and frames:
            handles.append(Line2D([], [], color=SIGHT_COLOUR, alpha=0.6, label="line of sight"))
        handles.append(Line2D([], [], linestyle="--", marker="*", color=group_colours(1)[0], markersize=10,
                              label="target, goal circle"))
        handles.append(Line2D([], [], linestyle="none", marker="s", markersize=9, markerfacecolor=OBSTACLE_FACE,
                              markeredgecolor=OBSTACLE_EDGE, label="obstacle"))
        if len(hits):
            handles.append(Line2D([], [], linestyle="none", marker="x", color=COLLISION_COLOUR, mew=2,
                                  label=f"collision ({len(hits)})"))
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False,
                  borderaxespad=0.0)
    return ax


# --- Figs. 5–7 --------------------------------------------------------------------------


def _grid_shape(count: int, aspect: float, target: float = 1.7) -> tuple[int, int]:
    """(rows, cols) for ``count`` panels of width/height ``aspect`` closest to a ``target`` page."""
    best = None
    for cols in range(1, count + 1):
        rows = math.ceil(count / cols)
        if rows * cols - count >= cols:
            continue
        score = abs(math.log((cols * aspect) / rows / target))
        if best is None or score < best[0]:
            best = (score, rows, cols)
    assert best is not None  # one row of `count` columns always fits
    return best[1], best[2]


def snapshots(result, count: int = 6, fig=None, *, sight: bool = True, vision: bool = False,
              trail: Optional[float] = None):
    """Consecutive snapshots like the paper's Figs. 5–7: ``count`` panels from start to end,
    each with the robots, their lines of sight and the path since the previous panel.

    ``trail``: seconds of path behind each robot (default: since the previous panel).
    Returns the Figure; its first ``count`` axes are the panels.
    """
    plt = _pyplot()
    if count < 1:
        raise ValueError("snapshots needs at least one panel")
    frames = snapshot_frames(result, count, include_ends=True)
    while len(frames) < count:  # a very short run: repeat the last frame rather than lose panels
        frames.append(frames[-1])
    if sight:
        check_sight(result, frames, how_to_skip=NO_SIGHT)
    limits = scene_limits(result)
    aspect = (limits[0][1] - limits[0][0]) / (limits[1][1] - limits[1][0])
    rows, cols = _grid_shape(count, aspect)
    if fig is None:
        width = 12.0 if cols > 1 else 8.0
        panel_h = width / cols / aspect
        fig = plt.figure(figsize=(width, min(max(rows * panel_h + 0.9, 3.0), 30)), dpi=110, layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False).ravel()
    pos = result.positions
    n = pos.shape[1]
    colours = robot_colours(n)
    radius = result.robots.radius
    dt_frame = (result.times[-1] - result.times[0]) / max(len(result.times) - 1, 1)
    hits = _collision_points(result)
    hit_frames = np.array([frame_of_step(result, s) for s in result.collisions[:, 0]]) if len(hits) else np.zeros(0)
    previous = 0
    for k, (ax, f) in enumerate(zip(axes, frames)):
        draw_obstacles(ax, result.scenario)
        draw_targets(ax, result.scenario, labels=False)
        start = previous if trail is None else max(0, f - int(round(trail / max(dt_frame, 1e-12))))
        for i in range(n):
            ax.plot(pos[start:f + 1, i, 0], pos[start:f + 1, i, 1], color=colours[i], linewidth=1.0, alpha=0.8,
                    zorder=4)
        if sight:
            draw_sight(ax, pos[f], result.sight_pairs(f), linewidth=0.8 if n <= 30 else 0.35)
        if vision:
            from matplotlib.collections import EllipseCollection

            d = 2 * np.asarray(result.robots.vision_radius, float)
            ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=pos[f],
                                                offset_transform=ax.transData, facecolors="none",
                                                edgecolors=colours, linewidths=0.5, linestyles="--", alpha=0.6,
                                                zorder=5))
        draw_robots(ax, pos[f], radius, colours, zorder=6)
        draw_headings(ax, result, f)
        if len(hits):
            mine = hit_frames <= f
            if mine.any():
                ax.plot(hits[mine, 0], hits[mine, 1], linestyle="none", marker="x", color=COLLISION_COLOUR,
                        markersize=8, mew=2, zorder=10)
        arrived = int(((result.arrival_step >= 0) & (frame_of_step_array(result, result.arrival_step) <= f)).sum())
        ax.set_title(f"({chr(ord('a') + k) if k < 26 else k + 1}) t = {result.times[f]:.1f} s, "
                     f"{arrived}/{n} arrived", fontsize=9)
        _style_axes(ax, limits, labels=False)
        ax.tick_params(labelsize=8)
        previous = f
    for ax in axes[len(frames):]:
        ax.set_axis_off()
    for ax in axes[(rows - 1) * cols:]:
        ax.set_xlabel("x [m]", fontsize=9)
    for ax in axes[::cols]:
        ax.set_ylabel("y [m]", fontsize=9)
    fig.suptitle(f"{result.scenario.name}: consecutive snapshots ({_summary(result)})", fontsize=11)
    return fig


def frame_of_step_array(result, steps) -> np.ndarray:
    """Vectorised :func:`frame_of_step` (negative steps give frame 0)."""
    every = max(int(result.scenario.world.record_every), 1)
    return np.clip(np.asarray(steps, np.int64) // every, 0, result.positions.shape[0] - 1)


# --- files ------------------------------------------------------------------------------


def figure_png(fig, *, dpi: Optional[float] = None) -> bytes:
    """The figure as PNG bytes; closes it."""
    plt = _pyplot()
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi or fig.dpi, facecolor="white", bbox_inches="tight", pad_inches=0.08)
    finally:
        plt.close(fig)
    return buf.getvalue()


def save_figure(fig, path, *, dpi: Optional[float] = None) -> None:
    """Writes the figure to ``path`` as PNG, atomically, and closes it."""
    from ..atomic import write_bytes

    write_bytes(path, figure_png(fig, dpi=dpi))


def draw_headings(ax, result, frame: int, *, zorder: int = 8) -> None:
    """A unicycle robot's heading at a frame: a black line from its centre to its rim and a
    little beyond (nothing for runs without recorded headings)."""
    if getattr(result, "headings", None) is None:
        return
    from matplotlib.collections import LineCollection

    ax.add_collection(LineCollection(list(heading_segments(result, frame)), colors="black", linewidths=1.2,
                                     zorder=zorder))


def heading_segments(result, frame: int, reach=None) -> np.ndarray:
    """N×2×2: for each robot a segment from its centre along its recorded heading to ``reach``
    (default 1.4 radii: just past the rim, so it shows on a filled disk)."""
    pos = result.positions[frame]
    h = result.headings[frame]
    if reach is None:
        reach = 1.4 * np.asarray(result.robots.radius, float)
    tips = pos + np.asarray(reach, float)[:, None] * np.stack([np.cos(h), np.sin(h)], axis=1)
    return np.stack([pos, tips], axis=1)


def trajectories_figure(result, **kwargs):
    """A new Figure holding :func:`trajectories`."""
    plt = _pyplot()
    limits = scene_limits(result)
    aspect = (limits[0][1] - limits[0][0]) / (limits[1][1] - limits[1][0])
    height = min(max(8.0 / aspect + 1.0, 4.5), 9.0)
    fig, ax = plt.subplots(figsize=(10.5, height), dpi=110, layout="constrained")
    trajectories(result, ax, **kwargs)
    return fig


def save_trajectories(result, path, **kwargs) -> None:
    """Writes the Fig. 4 picture (:func:`trajectories`) to ``path`` (PNG), atomically."""
    save_figure(trajectories_figure(result, **kwargs), path)


def save_snapshots(result, path, count: int = 6, **kwargs) -> None:
    """Writes the Figs. 5–7 picture (:func:`snapshots`) to ``path`` (PNG), atomically."""
    save_figure(snapshots(result, count, **kwargs), path)


__all__: Sequence[str] = (
    "draw_headings", "draw_obstacles", "draw_robots", "draw_sight", "draw_targets", "heading_segments",
    "robot_colours", "save_figure", "save_snapshots", "save_trajectories", "scene_limits", "snapshot_frames", "snapshots", "trajectories",
    "trajectories_figure",
)
