"""What drawing the lines of sight will cost, estimated before a picture is started.

A robot with a huge vision radius sees every other robot: the lines of sight of one frame are
then N(N-1)/2 segments, each across the whole scene, and Agg draws them for minutes to hours
(measured: about 5 us per segment and 0.25 us per pixel of line). Before drawing, the pairs of
each frame are estimated from a sample of robots (``estimates.sample_neighbours``: how many
others each sees, how far away); a picture whose lines would take longer than
``MAX_PICTURE_SECONDS`` is refused with one line that says how much and how to leave them out.
The engine's ``sight_pairs`` (a ray cast per pair, in C++, without a pause for signals) is the
phase Ctrl-C cannot interrupt: the budget bounds each call to a fraction of a second; Agg's
drawing of the lines itself stops on Ctrl-C at once.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..scenario.estimates import sample_neighbours

SECONDS_PER_SEGMENT = 5e-6
SECONDS_PER_PIXEL = 2.5e-7
#: Pixels across the scene in the pictures (the Fig. 4 figure is 1,100 px wide).
SCENE_PIXELS = 1100
#: The most a picture's lines of sight may take to draw (estimated), and an animation's frame.
MAX_PICTURE_SECONDS = 10.0
MAX_FRAME_SECONDS = 0.5
#: Frames of a long animation on which its lines of sight are estimated.
SAMPLE_FRAMES = 24
#: Seconds per pair of robots that see each other in a frame of the swarm curves (the engine's
#: ray cast, the sight groups' union-find in Python, the clearance).
SECONDS_PER_CURVE_PAIR = 1.5e-6


class PictureTooCostly(ValueError):
    """Drawing a picture as asked would take far too long; the message says how to leave the costly part out."""


def scene_span(result) -> float:
    """The larger side of the scene the pictures show (m), from their own axis limits."""
    from .plot import scene_limits

    (x0, x1), (y0, y1) = scene_limits(result)
    return float(max(x1 - x0, y1 - y0))


def frame_pairs(result, frame: int) -> tuple[float, float]:
    """(estimated pairs of robots that see each other at ``frame``, their mean distance)."""
    pos = np.asarray(result.positions[frame], float)
    seen, length = sample_neighbours(pos, np.asarray(result.robots.vision_radius, float))
    return len(pos) * seen / 2, length


def sight_seconds(result, frames: Sequence[int]) -> tuple[float, float, list[float]]:
    """(estimated pairs over ``frames``, seconds to draw them, seconds per frame)."""
    px_per_m = SCENE_PIXELS / max(scene_span(result), 1e-9)
    pairs, each = 0.0, []
    for f in frames:
        k, length = frame_pairs(result, int(f))
        pairs += k
        each.append(k * (SECONDS_PER_SEGMENT + SECONDS_PER_PIXEL * length * px_per_m))
    return pairs, float(sum(each)), each


def check_sight(result, frames: Sequence[int], *, how_to_skip: str, per_frame: bool = False) -> None:
    """PictureTooCostly when the lines of sight at ``frames`` would take too long to draw.
    ``per_frame``: also refuse when one frame alone takes longer than MAX_FRAME_SECONDS (an
    animation draws each frame in one go)."""
    frames = list(frames)
    if not frames or result.positions.shape[1] < 2:
        return
    # A long film: estimate on SAMPLE_FRAMES frames spread over it, scaled to all of them.
    sample = [frames[k] for k in np.unique(np.linspace(0, len(frames) - 1, min(len(frames), SAMPLE_FRAMES)).astype(int))]
    pairs, seconds, each = sight_seconds(result, sample)
    pairs, seconds = pairs * len(frames) / len(sample), seconds * len(frames) / len(sample)
    slow_frame = per_frame and max(each) > MAX_FRAME_SECONDS
    if seconds <= MAX_PICTURE_SECONDS and not slow_frame:
        return
    n = result.positions.shape[1]
    vision = float(np.max(result.robots.vision_radius))
    limit = (f"more than the {MAX_FRAME_SECONDS:g} s a frame may take" if slow_frame and seconds <= MAX_PICTURE_SECONDS
             else f"more than the {MAX_PICTURE_SECONDS:g} s a picture may take")
    raise PictureTooCostly(
        f"lines of sight: about {pairs:,.0f} in {len(frames)} frame(s) ({n:,} robots, each seeing about "
        f"{2 * pairs / n / len(frames):,.0f} others; vision_radius up to {vision:g} m) would take about "
        f"{seconds:,.0f} s to draw, {limit}; leave them out with {how_to_skip}")


def affordable_frames(result, frames: np.ndarray) -> np.ndarray:
    """``frames`` thinned (first and last kept) so that the swarm curves' per-pair work (line of
    sight, sight groups, clearance: SECONDS_PER_CURVE_PAIR) stays within MAX_PICTURE_SECONDS;
    PictureTooCostly when even the first and the last frame would not."""
    if len(frames) < 2 or result.positions.shape[1] < 2:
        return frames
    sample = frames[np.unique(np.linspace(0, len(frames) - 1, min(len(frames), SAMPLE_FRAMES)).astype(int))]
    per_frame = float(np.mean([frame_pairs(result, int(f))[0] for f in sample])) * SECONDS_PER_CURVE_PAIR
    keep = len(frames) if per_frame <= 0 else int(MAX_PICTURE_SECONDS // per_frame)
    if keep >= len(frames):
        return frames
    if keep < 2:
        n = result.positions.shape[1]
        raise PictureTooCostly(
            f"swarm curves: about {per_frame / SECONDS_PER_CURVE_PAIR:,.0f} pairs of robots see each other in a frame "
            f"({n:,} robots, vision_radius up to {float(np.max(result.robots.vision_radius)):g} m), about "
            f"{2 * per_frame:,.0f} s for the first and last frame alone, more than the {MAX_PICTURE_SECONDS:g} s a "
            "picture may take; leave them out with --no-sight (sight=False)")
    return frames[np.unique(np.linspace(0, len(frames) - 1, keep).astype(int))]


__all__ = ["MAX_PICTURE_SECONDS", "PictureTooCostly", "affordable_frames", "check_sight", "frame_pairs",
           "sight_seconds"]
