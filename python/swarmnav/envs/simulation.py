"""One scenario as a step-by-step simulation driven from outside: actions in, observations and
rewards out. Both environments (PettingZoo and Gymnasium) are thin layers over it.

Reward of robot i for one step (documented in docs/envs.md), while it has not arrived:

    r_i = progress · (d_before − d_after)       d: distance to its target, m
        − collision · (collision onsets of robot i in this step, with robots or obstacles)
        − time · dt
        + arrival   on the step it comes within its goal radius

Robots that have arrived (their agents are done) are driven by a fixed rule: towards the goal
centre at low speed, damped, so they clear the way into the goal instead of parking on its rim.
"""
from __future__ import annotations

import dataclasses
from typing import Any, Optional

import numpy as np

from ..python_controller import engine_controller
from ..scenario import Scenario, parse_scenario
from .observation import ObservationLayout

ACTIONS = ("force", "velocity")


@dataclasses.dataclass(frozen=True)
class Rewards:
    """The reward weights (see the module docstring)."""

    progress: float = 1.0
    collision: float = 10.0
    time: float = 0.1
    arrival: float = 10.0


class _Feed:
    """The engine's Python controller of an environment: the actions set before the step."""

    def __init__(self, n: int):
        self.forces = np.zeros((n, 2))

    def decide(self, batch):
        return self.forces


def load(scenario: Any) -> Scenario:
    """A Scenario from a Scenario, a file name or a scenario document."""
    from .. import load_scenario

    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, dict):
        return parse_scenario(scenario)
    return load_scenario(scenario)


class Simulation:
    """The world of one episode, stepped one step at a time with the actions given."""

    def __init__(self, scenario: Any, *, action: str = "force", neighbours: int = 6, goal_range: float = 100.0,
                 u_max: float = 10.0, rewards: Optional[Rewards] = None, threads: int = 1):
        if action not in ACTIONS:
            raise ValueError(f"action must be 'force' or 'velocity' (got {action!r})")
        if isinstance(neighbours, bool) or not isinstance(neighbours, int) or neighbours < 0:
            raise ValueError(f"neighbours must be a whole number >= 0 (got {neighbours!r})")
        for name, value in (("goal_range", goal_range), ("u_max", u_max)):
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number (got {value!r})")
        self.scenario = load(scenario)
        self.action = action
        self.rewards = rewards or Rewards()
        self.threads = threads
        self.u_max = float(u_max)
        table = self.scenario.robot_table()
        self.n = len(table)
        self.max_speed = table.max_speed.copy()
        self.layout = ObservationLayout(neighbours=neighbours, rays=int(table.rays.max()), goal_range=float(goal_range),
                                        vision=float(table.vision_radius.max()),
                                        max_speed=float(table.max_speed.max()))
        self.steps = int(np.floor(self.scenario.world.duration / self.scenario.world.dt + 1e-9))
        self.world: Any = None  # a swarmnav._core.World once reset

    def action_bounds(self) -> tuple:
        limit = self.u_max if self.action == "force" else float(self.max_speed.max())
        return -limit, limit

    def reset(self, seed: int) -> np.ndarray:
        """A fresh world with ``world.seed = seed`` (the start jitter); the first observations."""
        from ..scenario.controller import safety_settings
        from ..world import build_world

        scenario = self.scenario
        if seed != scenario.world.seed:
            scenario = parse_scenario(scenario.to_dict(), source=scenario.source, overrides=[f"world.seed={seed}"])
        self.world = build_world(scenario, threads=self.threads, record_every=0)
        self.feed = _Feed(self.n)
        self.engine_side = engine_controller(self.feed)
        self.world.set_python_controller(self.engine_side)
        # The agents' actions are the agents' own: the safety layer shields them only when the
        # scenario asks for it (controller.safety: true), as for any Python controller.
        self.world.set_safety(*safety_settings(scenario.controller, python_object=True))
        self.batch = self.world.sense_batch(self.engine_side)
        self.done = np.zeros(self.n, dtype=bool)
        self.distance = self._distance()
        self.collisions_seen = 0
        self.step_count = 0
        return self.layout.build(self.batch)

    def _distance(self) -> np.ndarray:
        d = self.batch.target - self.batch.position
        return np.sqrt((d * d).sum(axis=1))

    def step(self, actions: np.ndarray) -> tuple:
        """Applies N × 2 actions (rows of done robots are ignored); returns (observations, rewards,
        arrived now, truncated)."""
        lo, hi = self.action_bounds()
        a = np.clip(np.asarray(actions, dtype=np.float64).reshape(self.n, 2), lo, hi)
        b = self.batch
        dt = self.scenario.world.dt
        force = a if self.action == "force" else (a - b.velocity) / dt
        home = b.target - b.position
        norm = np.sqrt((home * home).sum(axis=1))
        rule = home * np.where(norm > 1.0, 1.0 / np.maximum(norm, 1e-300), 1.0)[:, None] - 2.0 * b.velocity
        self.feed.forces = np.where(self.done[:, None], rule, force)
        self.world.step(1)
        self.step_count += 1
        self.batch = self.world.sense_batch(self.engine_side)
        after = self._distance()
        w = self.rewards
        live = ~self.done
        reward = np.where(live, w.progress * (self.distance - after) - w.time * dt, 0.0)
        collisions = self.world.collisions
        onsets = np.zeros(self.n)
        for step_, with_obstacle, a_, b_ in collisions[self.collisions_seen:]:
            onsets[a_] += 1
            if not with_obstacle:
                onsets[b_] += 1
        self.collisions_seen = len(collisions)
        reward -= np.where(live, w.collision * onsets, 0.0)
        arrived = live & (self.world.arrival_steps >= 0)
        reward += np.where(arrived, w.arrival, 0.0)
        self.done |= arrived
        self.distance = after
        truncated = self.step_count >= self.steps
        return self.layout.build(self.batch), reward, arrived, truncated
