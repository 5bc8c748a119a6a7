"""A look inside the controller: event timelines, force terms and swarm curves over time.

The event timeline and the force plots need a run recorded with introspection
(``swarmnav run SCENARIO --out DIR --introspection`` or ``swarmnav.run(s, introspection=True)``);
the swarm curves (arrivals, clearance, line-of-sight groups) work on every run.

>>> import swarmnav, swarmnav.pictures.insight as insight
>>> r = swarmnav.run(swarmnav.load_scenario("scenarios/paper-wall.yaml"), introspection=True, progress=False)
>>> ax = insight.event_timeline(r)
>>> curves = insight.swarm_curves(r)      # dict of numpy arrays
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from .cost import affordable_frames
from .plot import _pyplot, frame_of_step_array, save_figure

# The pictures' colour of each force term (by the names of the controller's term table); a term
# not listed gets a spare.
TERM_COLOURS = {"target": "#1a9850", "group": "#2166ac", "obstacle": "#d73027", "damping": "0.45"}
WEIGHT_SYMBOLS = ("α", "β", "γ", "δ")

# Colours of the priority events; unknown names get a fallback colour.
EVENT_COLOURS = {
    "free": "#d9d9d9",
    "alone": "#fdb863",
    "crowded": "#80cdc1",
    "obstacle_near": "#e66101",
    "trapped": "#b2182b",
    "too_close": "#f781bf",
    "near_goal": "#5e3c99",
    "arrived": "#1a9850",
}
_FALLBACK = ("#8c510a", "#01665e", "#c51b7d", "#4d9221", "#35978f", "#762a83")

NOT_RECORDED = ("introspection was not recorded for this run; record it with "
                "`swarmnav run SCENARIO --out DIR --introspection`")


class NoIntrospection(ValueError):
    """The run has no introspection record (events, weights, force terms)."""

    def __init__(self):
        super().__init__(NOT_RECORDED)


def _intro(result) -> dict:
    if result.introspection is None:
        raise NoIntrospection()
    return result.introspection


def event_names(result) -> list[str]:
    """The priority event names, index = the value stored in ``introspection['event']``."""
    return [str(n) for n in _intro(result)["event_names"]]


def event_colours(names) -> list[str]:
    """A colour for each event name (fixed for the known ones)."""
    spare = iter(_FALLBACK * 4)
    return [EVENT_COLOURS.get(n) or next(spare) for n in names]


def term_names(result) -> list[str]:
    """The controller's force terms, in the order of ``introspection['weights']`` and ``['terms']``."""
    return [str(n) for n in _intro(result)["term_names"]]


def weight_symbols(count: int) -> list[str]:
    """A symbol for the weight of each of ``count`` terms: the paper's α β γ δ, then on."""
    return list(WEIGHT_SYMBOLS[:count]) + [f"w{k + 1}" for k in range(len(WEIGHT_SYMBOLS), count)]


def term_colours(names) -> list[str]:
    """A matplotlib colour for each force term name (fixed for the known ones)."""
    spare = iter(_FALLBACK * 4)
    return [TERM_COLOURS.get(n) or next(spare) for n in names]


def contributions(result) -> np.ndarray:
    """The weighted force terms as they enter the force (F×N×T×2, each with its sign: the paper's
    damping with −1)."""
    intro = _intro(result)
    w = np.asarray(intro["weights"], np.float64)
    terms = np.asarray(intro["terms"], np.float64)
    signs = np.asarray(intro["term_signs"], np.float64)
    return terms * (w * signs)[..., None]


def time_span(result) -> tuple[float, float]:
    """The time axis of a run's curves: its first to its last frame, one step wide for a run of
    zero steps (a single frame), whose start is then drawn rather than an empty axis."""
    t0, t1 = float(result.times[0]), float(result.times[-1])
    return (t0, t1) if t1 > t0 else (t0, t0 + float(result.scenario.world.dt))


def _frame_stride(frames: int, budget: int) -> int:
    return max(1, -(-frames // max(budget, 1)))


# --- data -------------------------------------------------------------------------------


def connected_groups(pairs: np.ndarray, n: int) -> int:
    """Number of connected components of the graph on ``n`` robots with edges ``pairs``."""
    parent = np.arange(n)

    def find(a):
        root = a
        while parent[root] != root:
            root = parent[root]
        while parent[a] != root:
            parent[a], a = root, parent[a]
        return root

    for a, b in np.asarray(pairs, np.int64).reshape(-1, 2):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    return int(sum(1 for i in range(n) if find(i) == i))


def robot_clearance(points: np.ndarray, radius: np.ndarray, cutoff: float) -> float:
    """Smallest surface-to-surface gap between two robots (nan when none is within ``cutoff``)."""
    from ..scenario.geometry import close_pairs

    best = np.inf
    for i, j in close_pairs(points, cutoff + 2 * float(radius.max())):
        if len(i):
            gap = np.linalg.norm(points[i] - points[j], axis=1) - radius[i] - radius[j]
            best = min(best, float(gap.min()))
    return best if np.isfinite(best) else float("nan")


def obstacle_clearance(points: np.ndarray, radius: np.ndarray, specs: list) -> float:
    """Smallest gap between a robot disk and an obstacle surface (nan without obstacles)."""
    from ..scenario.geometry import signed_distance

    if not specs:
        return float("nan")
    d = np.min([signed_distance(spec, points) for spec in specs], axis=0) - radius
    return float(d.min())


def swarm_curves(result, *, max_frames: int = 600) -> dict:
    """Swarm-level curves over time (on at most ``max_frames`` evenly spaced frames).

    Returns ``time``, ``arrived`` (robots arrived by then), ``robot_clearance`` and
    ``obstacle_clearance`` (smallest gaps, m; nan when nothing is near), ``groups`` (connected
    components of the line-of-sight graph, the paper's fragmentation) and ``frames``.
    """
    pos = result.positions
    frames_total, n = pos.shape[:2]
    frames = np.arange(0, frames_total, _frame_stride(frames_total, max_frames))
    if frames[-1] != frames_total - 1:
        frames = np.append(frames, frames_total - 1)
    frames = affordable_frames(result, frames)  # a huge vision radius: N^2/2 pairs a frame
    table = result.robots
    radius = np.asarray(table.radius, float)
    cutoff = float(np.max(table.vision_radius))
    specs = result.scenario.obstacle_specs()
    arrival_frame = np.where(result.arrival_step >= 0, frame_of_step_array(result, result.arrival_step), -1)
    arrived = np.array([int(((arrival_frame >= 0) & (arrival_frame <= f)).sum()) for f in frames])
    rr = np.array([robot_clearance(pos[f], radius, cutoff) for f in frames]) if n > 1 else np.full(len(frames), np.nan)
    ro = np.array([obstacle_clearance(pos[f], radius, specs) for f in frames])
    groups = np.array([connected_groups(result.sight_pairs(int(f)), n) for f in frames])
    return {"frames": frames, "time": result.times[frames], "arrived": arrived, "robot_clearance": rr,
            "obstacle_clearance": ro, "groups": groups}


# --- pictures ---------------------------------------------------------------------------


def _new_axes(ax, figsize):
    if ax is not None:
        return ax
    plt = _pyplot()
    _, ax = plt.subplots(figsize=figsize, dpi=110, layout="constrained")
    return ax


def event_timeline(result, ax=None):
    """Per-robot timeline of the active priority event: one row per robot, colour = event."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    intro = _intro(result)
    names = event_names(result)
    n = result.positions.shape[1]
    ax = _new_axes(ax, (10, max(2.6, 0.8 + 0.22 * min(n, 60))))
    events = np.asarray(intro["event"]).T  # robots × frames
    stride = _frame_stride(events.shape[1], 2000)
    events = events[:, ::stride]
    colours = event_colours(names)
    cmap = ListedColormap(colours)
    norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    t0, t1 = time_span(result)
    ax.imshow(events, aspect="auto", interpolation="nearest", cmap=cmap, norm=norm, origin="upper",
              extent=(t0, t1, n - 0.5, -0.5))
    for i, step in enumerate(result.arrival_step):
        if step >= 0 and n <= 60:
            ax.plot(step * result.scenario.world.dt, i, marker="|", color="black", markersize=8, mew=1.5)
    present = sorted(set(np.unique(events).tolist()))
    handles = [Patch(facecolor=colours[k], edgecolor="0.4", linewidth=0.5, label=names[k].replace("_", " "))
               for k in present if k < len(names)]
    if n <= 60:
        from matplotlib.lines import Line2D

        handles.append(Line2D([], [], linestyle="none", marker="|", color="black", markersize=8, mew=1.5,
                              label="arrival"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False,
              borderaxespad=0.0, title="active event", title_fontsize=8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("robot")
    if n <= 30:
        ax.set_yticks(range(n))
        ax.tick_params(axis="y", labelsize=7)
    ax.set_title("Active priority event per robot")
    return ax


def _bands(values: np.ndarray, active: np.ndarray):
    """Mean and 10–90 % band over the robots still moving (nan where none is)."""
    v = np.where(active, values, np.nan)
    with np.errstate(all="ignore"):
        counts = active.sum(axis=1)
        mean = np.where(counts > 0, np.nansum(v, axis=1) / np.maximum(counts, 1), np.nan)
        lo = np.full(len(v), np.nan)
        hi = np.full(len(v), np.nan)
        some = counts > 0
        if some.any():
            lo[some] = np.nanpercentile(v[some], 10, axis=1)
            hi[some] = np.nanpercentile(v[some], 90, axis=1)
    return mean, lo, hi


def _moving_mask(result, frames: np.ndarray) -> np.ndarray:
    """frames × robots: True while the robot has not arrived yet (all True if none arrives)."""
    arrival_frame = np.where(result.arrival_step >= 0, frame_of_step_array(result, result.arrival_step),
                             np.iinfo(np.int64).max)
    return frames[:, None] < arrival_frame[None, :]


def force_terms(result, ax=None, *, max_frames: int = 1500):
    """Magnitudes of the weighted force terms of eq. 1 over time (mean over the robots not yet
    arrived, with the 10–90 % band), and of the total force."""
    ax = _new_axes(ax, (10, 3.6))
    c = contributions(result)
    frames = np.arange(0, c.shape[0], _frame_stride(c.shape[0], max_frames))
    mags = np.linalg.norm(c[frames], axis=-1)  # frames × N × T
    active = _moving_mask(result, frames)
    t = result.times[frames]
    names = term_names(result)
    symbols = weight_symbols(len(names))
    for k, (name, colour) in enumerate(zip(names, term_colours(names))):
        mean, lo, hi = _bands(mags[:, :, k], active)
        ax.fill_between(t, lo, hi, color=colour, alpha=0.15, linewidth=0)
        ax.plot(t, mean, color=colour, linewidth=1.5, label=f"{symbols[k]}·{name}")
    total = np.linalg.norm(np.asarray(_intro(result)["force"], np.float64)[frames], axis=-1)
    mean, _, _ = _bands(total, active)
    ax.plot(t, mean, color="black", linewidth=1.0, linestyle="--", label="total |u|")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [m/s²]")
    ax.set_xlim(*time_span(result))
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False, borderaxespad=0.0)
    ax.set_title("Weighted force terms (mean over robots not yet arrived, band: 10–90 %)")
    return ax


def weights(result, ax=None, *, max_frames: int = 1500):
    """Mean priority weights α β γ δ over the robots not yet arrived, over time."""
    ax = _new_axes(ax, (10, 3.0))
    w = np.asarray(_intro(result)["weights"], np.float64)
    frames = np.arange(0, w.shape[0], _frame_stride(w.shape[0], max_frames))
    active = _moving_mask(result, frames)
    t = result.times[frames]
    names = term_names(result)
    symbols = weight_symbols(len(names))
    for k, (name, colour) in enumerate(zip(names, term_colours(names))):
        mean, _, _ = _bands(w[frames, :, k], active)
        ax.plot(t, mean, color=colour, linewidth=1.5, label=f"{symbols[k]} ({name})")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("weight")
    ax.set_xlim(*time_span(result))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False, borderaxespad=0.0)
    ax.set_title("Priority weights (mean over robots not yet arrived)")
    return ax


def plot_swarm_curves(result, axes=None, *, curves: Optional[dict] = None):
    """Three stacked panels over time: robots arrived, smallest clearance, line-of-sight groups.

    ``axes``: three Axes to draw into (default: a new figure). Returns the three Axes.
    """
    plt = _pyplot()
    if axes is None:
        fig, axes = plt.subplots(3, 1, figsize=(10, 6.2), dpi=110, sharex=True, layout="constrained")
    c = curves if curves is not None else swarm_curves(result)
    t = c["time"]
    n = result.positions.shape[1]
    a0, a1, a2 = axes
    a0.step(t, c["arrived"], where="post", color="#1a9850", linewidth=1.6)
    a0.set_ylim(-0.3, n + 0.5)
    a0.set_ylabel("arrived")
    a0.set_title("Swarm over time")
    a1.plot(t, c["robot_clearance"], color="#2166ac", linewidth=1.3, label="robot–robot")
    if np.isfinite(c["obstacle_clearance"]).any():
        a1.plot(t, c["obstacle_clearance"], color="#d73027", linewidth=1.3, label="robot–obstacle")
    a1.axhline(0.0, color="black", linewidth=0.8)
    a1.set_ylabel("smallest gap [m]")
    a1.set_ylim(bottom=min(0.0, float(np.nanmin(np.r_[c["robot_clearance"], c["obstacle_clearance"], 0.0]))) - 0.1)
    a1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False, borderaxespad=0.0)
    hits = result.collisions
    if len(hits):
        times = hits[:, 0] * result.scenario.world.dt
        a1.plot(times, np.zeros(len(times)), linestyle="none", marker="x", color="red", mew=2, label="collision")
        a1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False, borderaxespad=0.0)
    a2.step(t, c["groups"], where="post", color="#762a83", linewidth=1.6)
    a2.set_ylabel("sight groups")
    a2.set_ylim(0.5, max(2, int(np.max(c["groups"]))) + 0.5)
    from matplotlib.ticker import MaxNLocator

    for ax in (a0, a2):
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    a2.set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.set_xlim(*time_span(result))
    return axes


def insight_figure(result, *, curves: Optional[dict] = None):
    """One figure with everything: event timeline, force terms, weights and swarm curves
    (the first three only when the run has introspection)."""
    plt = _pyplot()
    n = result.positions.shape[1]
    has = result.introspection is not None
    timeline_h = max(2.6, 0.8 + 0.22 * min(n, 60))
    ratios = ([timeline_h, 3.2, 2.4] if has else []) + [1.7, 1.7, 1.7]
    fig = plt.figure(figsize=(10.5, sum(ratios) + 0.6), dpi=110, layout="constrained")
    axes = fig.subplots(len(ratios), 1, gridspec_kw={"height_ratios": ratios}, sharex=True)
    if has:
        event_timeline(result, axes[0])
        force_terms(result, axes[1])
        weights(result, axes[2])
        for ax in axes[:3]:
            ax.set_xlabel("")
        rest = axes[3:]
    else:
        rest = axes
    plot_swarm_curves(result, rest, curves=curves)
    title = result.scenario.name + ("" if has else f" (no introspection: {NOT_RECORDED})")
    fig.suptitle(title, fontsize=11 if has else 9)
    return fig


def save_insight(result, path, **kwargs) -> None:
    """Writes :func:`insight_figure` to ``path`` (PNG), atomically."""
    save_figure(insight_figure(result, **kwargs), path)
