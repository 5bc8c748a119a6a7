"""The paper's target and group terms in numpy, for all robots at once, and a controller built on them.

``target_term`` is eq. 2 (the offset to the target, its norm clamped to u_max) and
``group_term`` eq. 3 with φ of eq. 4 under the project's default signed reading (SPEC 4.2):
Σ_j [ sign(n)·φ(n)·n̂_ij + c1·(p_j − p_i) ], n = ‖q_j − q_i‖ − d_formation, summed over each
robot's own neighbour rows. Both match the engine's C++ terms to 1e-12 on recorded perceptions
(tests/python/control/test_python_controller.py).

``TargetGroup`` weighs them as u = α·u_target + β·u_group − δ·p with the weights of the paper
controller's free-path event and no obstacle term (use it where there are no obstacles). Without
the priority system's near-goal and arrived events the group settles in a ring round the goal
(SPEC 4.5): in open-field 3 of 9 robots get inside the goal radius, the rest wait within 4.1 m.

    swarmnav run scenarios/open-field.yaml --out runs/py-paper \\
        --set controller.kind=python --set controller.class=examples/paper_terms.py:TargetGroup
"""
from __future__ import annotations

import numpy as np

try:  # run as a file (swarmnav's loader) or imported as examples.paper_terms
    from target_only import saturate
except ImportError:  # pragma: no cover
    from examples.target_only import saturate


def phi(n: np.ndarray, a: float = 3.0, b: float = 45.0, c: float = 1.807) -> np.ndarray:
    """φ(n) = (a+b)/2·(√(1+(n+c)²) − √(1+c²)) + (a−b)/2·n   (eq. 4)"""
    return (a + b) / 2 * (np.sqrt(1 + (n + c) * (n + c)) - np.sqrt(1 + c * c)) + (a - b) / 2 * n


def target_term(batch, u_max: float = 10.0) -> np.ndarray:
    """sat(q_target − q_i, u_max) for every robot   (eq. 2)"""
    return saturate(batch.target - batch.position, u_max)


def group_term(batch, d_formation: float = 4.0, c1: float = 0.3, a: float = 3.0, b: float = 45.0,
               c: float = 1.807) -> np.ndarray:
    """Σ_j [ sign(n)·φ(n)·n̂_ij + c1·(p_j − p_i) ] over each robot's neighbours   (eq. 3, signed φ)

    The padding rows past each robot's neighbour count have distance 0; like the engine, a
    neighbour at distance 0 adds nothing (the engine never reports one: robots at the same
    point do not see each other), so the padding needs no mask.
    """
    dist = batch.neighbour_distance                      # N × K
    n = dist - d_formation
    ph = phi(n, a, b, c)                                 # φ(0) = 0: the sign of n = 0 does not matter
    seen = dist > 0
    # sign(n)·φ(n)/‖q_j − q_i‖: the magnitude with n̂_ij's division folded in, 0 in the padding
    scale = np.divide(np.where(n > 0, ph, -ph), dist, out=np.zeros_like(dist), where=seen)
    # Sums over each robot's own neighbour axis as batched (1 × K)·(K × 2) products (numpy's
    # sum over a middle axis is several times slower).
    ones = seen.astype(np.float64)
    return (np.matmul(scale[:, None, :], batch.neighbour_offset)[:, 0]
            + c1 * np.matmul(ones[:, None, :], batch.neighbour_velocity)[:, 0])


class TargetGroup:
    """u = α·u_target + β·u_group − δ·p with fixed weights (the free-path event's by default)."""

    def __init__(self, alpha: float = 1.0, beta: float = 1.0, delta: float = 0.5, u_max: float = 10.0,
                 d_formation: float = 4.0, c1: float = 0.3):
        self.alpha, self.beta, self.delta = float(alpha), float(beta), float(delta)
        self.u_max, self.d_formation, self.c1 = float(u_max), float(d_formation), float(c1)

    def decide(self, batch) -> np.ndarray:
        return (self.alpha * target_term(batch, self.u_max)
                + self.beta * group_term(batch, self.d_formation, self.c1)
                - self.delta * batch.velocity)
