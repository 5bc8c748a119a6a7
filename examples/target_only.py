"""The target-only baseline as a Python controller: u = sat(q_target − q, u_max) − δ·p (eq. 2 with damping).

The same force law as the engine's ``target_only`` kind, for every robot in one numpy
expression, in the same floating-point operations (so the trajectories agree bit for bit).

    swarmnav run scenarios/open-field.yaml --out runs/py-target \\
        --set controller.kind=python --set controller.class=examples/target_only.py:TargetOnly
"""
from __future__ import annotations

import numpy as np


def saturate(v: np.ndarray, limit: float) -> np.ndarray:
    """Each row of v with its norm clamped to ``limit`` (the engine's clampNorm, row by row)."""
    norm = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1])
    scale = np.where(norm > limit, limit / np.where(norm > limit, norm, 1.0), 1.0)
    return np.where((norm > limit)[:, None], v * scale[:, None], v)


class TargetOnly:
    """Attraction to the own target, saturated at u_max, with damping; sees nothing else."""

    def __init__(self, u_max: float = 10.0, damping: float = 0.5):
        self.u_max = float(u_max)
        self.damping = float(damping)

    def decide(self, batch) -> np.ndarray:
        return saturate(batch.target - batch.position, self.u_max) - self.damping * batch.velocity
