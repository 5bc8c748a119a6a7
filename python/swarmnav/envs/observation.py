"""The fixed-size observation of one robot, built for all robots at once from a perception batch.

Layout of the vector (float32), all in the robot's own frame of reference (world axes, origin
at the robot):

====================  =======  ===========================================================
goal offset           2        q_target − q_i, its norm clamped to ``goal_range`` (m)
own velocity          2        p_i (m/s)
neighbours            4 × K    the K nearest seen neighbours, nearest first: q_j − q_i (m),
                               p_j − p_i (m/s); zeros past the neighbours seen
rays                  R        distance to the hit along each ray / vision radius; 1: no hit
====================  =======  ===========================================================

Only the robot's own perception goes in (the locality rule), so one policy can drive every
robot from its own row.
"""
from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class ObservationLayout:
    """Sizes and bounds of the observation vector; ``build`` fills it for every robot."""

    neighbours: int
    rays: int
    goal_range: float
    vision: float
    max_speed: float

    @property
    def size(self) -> int:
        return 4 + 4 * self.neighbours + self.rays

    def bounds(self) -> tuple:
        """(low, high) float32 arrays of the vector's size."""
        high = np.concatenate([np.full(2, self.goal_range), np.full(2, self.max_speed),
                               np.tile([self.vision, self.vision, 2 * self.max_speed, 2 * self.max_speed],
                                       self.neighbours),
                               np.ones(self.rays)]).astype(np.float32)
        low = -high
        low[4 + 4 * self.neighbours:] = 0.0
        return low, high

    def build(self, batch) -> np.ndarray:
        """N × size float32: row i from robot i's perception only."""
        n = len(batch.position)
        out = np.zeros((n, self.size), dtype=np.float64)
        goal = batch.target - batch.position
        norm = np.sqrt((goal * goal).sum(axis=1))
        scale = np.where(norm > self.goal_range, self.goal_range / np.maximum(norm, 1e-300), 1.0)
        out[:, 0:2] = goal * scale[:, None]
        out[:, 2:4] = batch.velocity
        k = min(self.neighbours, batch.neighbour_distance.shape[1])
        if k:
            dist = batch.neighbour_distance
            seen = np.arange(dist.shape[1])[None, :] < batch.neighbour_count[:, None]
            order = np.argsort(np.where(seen, dist, np.inf), axis=1, kind="stable")[:, :k]
            rows = np.arange(n)[:, None]
            near = np.concatenate([batch.neighbour_offset[rows, order], batch.neighbour_velocity[rows, order]],
                                  axis=2)  # n × k × 4
            near = np.where(seen[rows, order][..., None], near, 0.0)
            out[:, 4:4 + 4 * k] = near.reshape(n, 4 * k)
        r = min(self.rays, batch.ray_distance.shape[1])
        rays = np.minimum(batch.ray_distance[:, :r] / batch.vision_radius[:, None], 1.0)
        out[:, 4 + 4 * self.neighbours:4 + 4 * self.neighbours + r] = rays
        out[:, 4 + 4 * self.neighbours + r:] = 1.0  # robots with fewer rays: the missing ones see nothing
        low, high = self.bounds()
        return np.clip(out.astype(np.float32), low, high)
