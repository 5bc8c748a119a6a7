"""Door flow: how many robots crossed each door line of a run, and how fast (docs/outputs.md).

A robot passes a door at the first instant its centre crosses the door's line (the segment
between the jambs), in either direction, found between two recorded frames and placed by linear
interpolation along that step. For N ≥ 2 passages at times t_1 ≤ ... ≤ t_N the flow is the
pedestrian literature's J = (N − 1) / (t_N − t_1) robots per second (the N − 1 gaps between the
passages: the first robot starts the clock) and the specific flow J_s = J / b robots per second
per metre for a door of clear width b. Fewer than two passages, or all at one instant: no flow.

>>> import numpy as np
>>> times = np.array([0.0, 1.0, 2.0])
>>> positions = np.array([[[-1.0, 0.0], [-1.5, 0.2]], [[0.5, 0.0], [-0.5, 0.2]], [[2.0, 0.0], [0.5, 0.2]]])
>>> door_flow(times, positions, [("door", ((0.0, -1.0), (0.0, 1.0)))])[0]["passages"]
2
"""
from __future__ import annotations

from typing import Iterable, Optional

import numpy as np


def crossing_times(times: np.ndarray, positions: np.ndarray, line) -> np.ndarray:
    """Each robot's first crossing time of the segment ``line`` ((x0, y0), (x1, y1)); NaN if never.

    ``positions`` is frames × robots × 2 at ``times``."""
    (ax, ay), (bx, by) = line
    a = np.array([ax, ay])
    d = np.array([bx - ax, by - ay])
    robots = positions.shape[1]
    first = np.full(robots, np.nan)
    if positions.shape[0] < 2:
        return first
    p = positions[:-1]  # every step's start and move, frames-1 × robots × 2
    m = positions[1:] - p
    # p + s·m = a + u·d with 0 ≤ s ≤ 1 (along the step), 0 ≤ u ≤ 1 (along the door).
    denom = m[..., 0] * d[1] - m[..., 1] * d[0]
    w = a - p
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (w[..., 0] * d[1] - w[..., 1] * d[0]) / denom
        u = (w[..., 0] * m[..., 1] - w[..., 1] * m[..., 0]) / denom
    hit = (denom != 0) & (s >= 0) & (s <= 1) & (u >= 0) & (u <= 1)  # a step along the line never crosses it
    steps = np.where(hit.any(axis=0), hit.argmax(axis=0), -1)
    for robot in np.flatnonzero(steps >= 0):
        k = steps[robot]
        first[robot] = times[k] + s[k, robot] * (times[k + 1] - times[k])
    return first


def door_flow(times: np.ndarray, positions: np.ndarray, doors: Iterable[tuple[str, tuple]]) -> list[dict]:
    """One entry per door (name, line): passages, first and last passage time, flow and specific flow."""
    out = []
    for name, line in doors:
        (x0, y0), (x1, y1) = line
        width = float(np.hypot(x1 - x0, y1 - y0))
        passed = np.sort(crossing_times(times, positions, line))
        passed = passed[~np.isnan(passed)]
        span = float(passed[-1] - passed[0]) if passed.size >= 2 else 0.0
        flow: Optional[float] = (passed.size - 1) / span if span > 0 else None
        out.append({"name": name, "width": round(width, 4), "passages": int(passed.size),
                    "first": round(float(passed[0]), 4) if passed.size else None,
                    "last": round(float(passed[-1]), 4) if passed.size else None,
                    "flow": None if flow is None else round(flow, 4),
                    "specific_flow": None if flow is None else round(flow / width, 4)})
    return out
