"""A self-contained HTML replay of a run: one file, no network, the data embedded as JSON.

The page plays the run on a canvas (play/pause, scrub, speed, zoom and pan, toggles for
trails, lines of sight, vision circles and force arrows; unicycle robots show their heading
as a tick); hovering or clicking a robot shows
its active priority event, its weights α β γ δ and its force terms at that moment, when the
run was recorded with introspection.

Big runs are thinned so the file stays small: positions are rounded to centimetres, frames
are subsampled to at most ``max_robot_frames`` robot-frames (introspection to
``max_intro_robot_frames``) and lines of sight are computed on at most
``max_sight_robot_frames`` robot-frames and kept to ``max_sight_pairs`` pairs (the page
then shows the latest computed ones).

>>> import swarmnav, swarmnav.pictures.replay
>>> swarmnav.pictures.replay.write_replay(swarmnav.load_run("runs/paper-wall"), "wall.html")
PosixPath('wall.html')
"""
from __future__ import annotations

import html
import json
from importlib import resources
from pathlib import Path
from typing import Optional

import numpy as np

from . import plot as P
from .cost import sight_seconds

TEMPLATE = "replay.html"
DATA_MARK = "__SWARMNAV_DATA__"
TITLE_MARK = "__SWARMNAV_TITLE__"


def _hex(c) -> str:
    from matplotlib.colors import to_hex

    return to_hex(c)


def _ints(a, scale: float) -> list:
    """A flat list of ints: ``a * scale`` rounded (JSON-compact fixed point)."""
    return np.rint(np.asarray(a, np.float64) * scale).astype(np.int64).ravel().tolist()


def _stride(total: int, per: int, budget: int) -> int:
    return max(1, -(-(total * per) // max(budget, 1)))


def replay_data(result, *, max_robot_frames: int = 300_000, max_intro_robot_frames: int = 40_000,
                max_sight_robot_frames: int = 200_000, max_sight_pairs: int = 250_000) -> dict:
    """The JSON-ready dictionary the replay page reads (see the template for its use)."""
    from .insight import term_colours, term_names, weight_symbols

    terms = term_names(result) if result.introspection is not None else []
    pos = result.positions
    frames_total, n = pos.shape[:2]
    stride = _stride(frames_total, n, max_robot_frames)
    frames = np.arange(0, frames_total, stride)
    if frames[-1] != frames_total - 1:
        frames = np.append(frames, frames_total - 1)
    table = result.robots
    scenario = result.scenario
    colours = [_hex(c) for c in P.robot_colours(n)]
    dt = float(scenario.world.dt)
    arrival = [None if s < 0 else round(float(s) * dt, 3) for s in result.arrival_step]
    (x0, x1), (y0, y1) = P.scene_limits(result)
    obstacles = []
    for kind, shape in P.obstacle_patches(scenario):
        if kind == "circle":
            obstacles.append({"kind": "circle", "c": [round(shape[0][0], 3), round(shape[0][1], 3)],
                              "r": round(shape[1], 3)})
        else:
            obstacles.append({"kind": "polygon", "p": np.round(shape, 3).tolist()})
    group_colours = P.group_colours(len(scenario.groups))
    data = {
        "format": 1,
        "scenario": {"name": scenario.name, "description": scenario.description or ""},
        "metrics": _page_metrics(result.metrics),
        "n": int(n),
        "frames": int(len(frames)),
        "recorded_frames": int(frames_total),
        "frame_stride": int(stride),
        "times": np.round(result.times[frames], 3).tolist(),
        "pos": _ints(pos[frames], 100),  # cm, frame-major: frames × N × 2
        # mrad, frames × N, wrapped to (-π, π]; null for runs without recorded headings
        "heading": (None if getattr(result, "headings", None) is None
                    else _ints(np.arctan2(np.sin(h := result.headings[frames]), np.cos(h)), 1000)),
        "robots": {"radius": np.round(table.radius, 3).tolist(), "vision": np.round(table.vision_radius, 3).tolist(),
                   "group": table.group.astype(int).tolist(), "colour": colours, "arrival": arrival},
        "groups": [{"name": g.name, "target": [float(g.target[0]), float(g.target[1])],
                    "goal_radius": float(g.goal_radius), "colour": _hex(c)}
                   for g, c in zip(scenario.groups, group_colours)],
        "obstacles": obstacles,
        "bounds": [x0, x1, y0, y1],
        "collisions": [[round(float(s) * dt, 3), int(w), int(a), int(b),
                        round(float(pos[P.frame_of_step(result, s), a, 0]), 2),
                        round(float(pos[P.frame_of_step(result, s), a, 1]), 2)]
                       for s, w, a, b in result.collisions],
        "sight": _sight(result, frames, n, max_sight_robot_frames, max_sight_pairs),
        "intro": _introspection(result, frames, n, max_intro_robot_frames),
        "terms": terms,
        "term_colours": [_hex(c) for c in term_colours(terms)],
        "weight_symbols": weight_symbols(len(terms)),
    }
    return data


def _page_metrics(m: dict) -> dict:
    """The metrics the page shows, as plain numbers and booleans (never text from the file)."""
    def count(v):
        return int(v) if isinstance(v, (int, np.integer)) and not isinstance(v, bool) else None

    raw = m.get("collisions")
    c = raw if isinstance(raw, dict) else {}
    sim_time = m.get("sim_time")
    return {"arrived": count(m.get("arrived")), "robots": count(m.get("robots")), "success": m.get("success") is True,
            "collisions": {"robot_robot": count(c.get("robot_robot")), "robot_obstacle": count(c.get("robot_obstacle"))},
            "sim_time": float(sim_time) if isinstance(sim_time, (int, float)) and not isinstance(sim_time, bool)
            and np.isfinite(sim_time) else None}


def _sight(result, frames: np.ndarray, n: int, budget: int, max_pairs: int) -> dict:
    """Lines of sight on every ``every``-th embedded frame (as flat i, j lists).

    At most ``budget`` robot-frames are ray-cast; if the crowd then has more than
    ``max_pairs`` pairs in all, every m-th of the computed frames is kept.
    """
    every = _stride(len(frames), n, budget)
    chosen = list(range(0, len(frames), every))
    # Estimated first (a huge vision radius: every robot sees every other, N^2/2 pairs a frame):
    # never ray-cast over a million pairs or four times what the page keeps, and none when one
    # frame alone is more than it keeps.
    per_frame, _, _ = sight_seconds(result, [int(frames[k]) for k in chosen[:: max(1, len(chosen) // 24)]])
    per_frame /= len(chosen[:: max(1, len(chosen) // 24)])
    if per_frame > max_pairs:
        return {"every": int(len(frames) + 1), "frames": [], "pairs": [], "left_out": round(per_frame)}
    ahead = max(1, int(per_frame * len(chosen) // max(4 * max_pairs, 1_000_000)))
    if ahead > 1:
        chosen, every = chosen[::ahead], every * ahead
    pairs = [np.asarray(result.sight_pairs(int(frames[k])), np.int64).ravel() for k in chosen]
    total = sum(len(p) // 2 for p in pairs)
    thin = max(1, -(-total // max(max_pairs, 1)))
    if thin > 1:
        chosen, pairs, every = chosen[::thin], pairs[::thin], every * thin
    return {"every": int(every), "frames": chosen, "pairs": [p.tolist() for p in pairs]}


def _introspection(result, frames: np.ndarray, n: int, budget: int) -> Optional[dict]:
    intro = result.introspection
    if intro is None:
        return None
    from .insight import event_colours

    every = _stride(len(frames), n, budget)
    chosen = np.arange(0, len(frames), every)
    f = frames[chosen]
    names = [str(x) for x in intro["event_names"]]
    return {
        "every": int(every),  # introspection of embedded frame k is entry k // every
        "event_names": names,
        "event_colours": [_hex(c) for c in event_colours(names)],
        "event": np.asarray(intro["event"])[f].astype(int).ravel().tolist(),
        "weights": _ints(np.asarray(intro["weights"])[f], 1000),  # × 1000
        "terms": _ints(np.asarray(intro["terms"])[f], 100),  # × 100, unweighted, F × N × T × 2
        "force": _ints(np.asarray(intro["force"])[f], 100),  # × 100
        "signs": [float(s) for s in intro["term_signs"]],  # u = Σ sign·weight·term (the paper's damping: −1)
    }


def template_text() -> str:
    """The HTML/JS template (package data)."""
    return resources.files("swarmnav.pictures").joinpath("templates").joinpath(TEMPLATE).read_text(encoding="utf-8")


def replay_html(result, **kwargs) -> str:
    """The whole replay page as a string."""
    data = replay_data(result, **kwargs)
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")
    page = template_text()
    title = html.escape(f"swarmnav replay: {result.scenario.name}")
    return page.replace(TITLE_MARK, title).replace(DATA_MARK, payload)


def write_replay(result, path, **kwargs) -> Path:
    """Writes the replay page to ``path`` atomically and returns the path."""
    from ..atomic import write_bytes

    path = Path(path)
    write_bytes(path, replay_html(result, **kwargs).encode("utf-8"))
    return path
