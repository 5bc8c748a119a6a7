"""Static pictures of a run (matplotlib, headless-safe)."""
from __future__ import annotations

from typing import Optional

import numpy as np


def _pyplot():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display() -> bool:
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def robot_colours(n: int):
    """n distinguishable colours (tab20 cycled), robot i gets colour i."""
    import matplotlib

    cmap = matplotlib.colormaps["tab20" if n > 10 else "tab10"]
    return [cmap(i % cmap.N) for i in range(n)]


def draw_obstacles(ax, scenario) -> None:
    """Filled grey shapes for every obstacle (walls as their thick segments)."""
    from matplotlib.patches import Circle, Polygon

    from .geometry import wall_segment_boxes

    style = dict(facecolor="0.55", edgecolor="0.2", linewidth=0.8, zorder=2)
    for spec in scenario.obstacle_specs():
        if spec["kind"] == "circle":
            ax.add_patch(Circle(spec["center"], spec["radius"], **style))
        elif spec["kind"] == "polygon":
            ax.add_patch(Polygon(np.asarray(spec["points"]), closed=True, **style))
        else:
            for corners in wall_segment_boxes(spec["points"], spec["thickness"]):
                ax.add_patch(Polygon(np.asarray(corners), closed=True, **style))


def draw_targets(ax, scenario) -> None:
    from matplotlib.patches import Circle

    for g in scenario.groups:
        ax.add_patch(Circle(tuple(g.target), g.goal_radius, facecolor="none", edgecolor="tab:green",
                            linestyle="--", linewidth=1.2, zorder=3))
        ax.plot(*g.target, marker="*", color="tab:green", markersize=12, zorder=4)


def trajectories(result, ax=None, *, title: Optional[str] = None):
    """Obstacles, every robot's path in its own colour, start and end positions, targets.

    Returns the matplotlib Axes.
    """
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 6), dpi=110)
    scenario = result.scenario
    draw_obstacles(ax, scenario)
    draw_targets(ax, scenario)
    pos = result.positions
    colours = robot_colours(pos.shape[1])
    radius = result.robots.radius
    from matplotlib.patches import Circle

    for i in range(pos.shape[1]):
        ax.plot(pos[:, i, 0], pos[:, i, 1], color=colours[i], linewidth=1.0, zorder=5)
        ax.add_patch(Circle(pos[0, i], radius[i], facecolor="white", edgecolor=colours[i], zorder=6))
        ax.add_patch(Circle(pos[-1, i], radius[i], facecolor=colours[i], edgecolor="black", linewidth=0.5, zorder=6))
    for step, with_obstacle, a, _b in result.collisions:
        frame = min(int(step) // max(scenario.world.record_every, 1), pos.shape[0] - 1)
        ax.plot(*pos[frame, a], marker="x", color="red", markersize=9, mew=2, zorder=7)
    m = result.metrics
    ax.set_title(title or f"{scenario.name}: {m['arrived']}/{m['robots']} arrived, "
                 f"{m['collisions']['robot_robot'] + m['collisions']['robot_obstacle']} collisions, "
                 f"{m['sim_time']:.1f} s")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.autoscale_view()
    return ax


def save_trajectories(result, path) -> None:
    """Writes the trajectory picture to ``path`` (PNG), atomically."""
    import io

    from .atomic import write_bytes

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 6), dpi=110)
    trajectories(result, ax)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_bytes(path, buf.getvalue())
