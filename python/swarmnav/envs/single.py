"""``swarmnav.envs.gym_env``: a scenario as a Gymnasium Env with one policy for every robot.

The observation is the N × D matrix of every robot's own observation (row i = robot i, the
same vector as the PettingZoo agents get), the action an N × 2 matrix of forces or velocities,
the reward the sum of the robots' rewards. A policy that maps each row to its action row alone
is a decentralised controller shared by all robots. The episode terminates when every robot
has arrived and is truncated when the scenario's duration is over.
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np

from .render import RgbArrayRendering
from .simulation import Rewards, Simulation

import gymnasium
from gymnasium import spaces

ENV_ID = "swarmnav/Navigation-v0"


class SwarmGymEnv(RgbArrayRendering, gymnasium.Env):
    """All robots of a scenario under one policy (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, scenario: Any, *, action: str = "force", neighbours: int = 6, goal_range: float = 100.0,
                 u_max: float = 10.0, rewards: Optional[Rewards] = None, render_mode: Optional[str] = None,
                 threads: int = 1):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array' (got {render_mode!r})")
        self.sim = Simulation(scenario, action=action, neighbours=neighbours, goal_range=goal_range, u_max=u_max,
                              rewards=rewards, threads=threads)
        self.render_mode = render_mode
        low, high = self.sim.layout.bounds()
        n = self.sim.n
        self.observation_space = spaces.Box(np.tile(low, (n, 1)), np.tile(high, (n, 1)), dtype=np.float32)
        lo, hi = self.sim.action_bounds()
        self.action_space = spaces.Box(np.float32(lo), np.float32(hi), shape=(n, 2), dtype=np.float32)
        self.metadata = dict(self.metadata, render_fps=max(1, round(1 / self.sim.scenario.world.dt)))
        self._renderer = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """``seed`` sets world.seed (the start jitter). Without one: the scenario's own seed the
        first time, then the next of the environment's sequence."""
        if seed is None and self.sim.world is None:  # the first episode: the scenario as written
            seed = int(self.sim.scenario.world.seed)
        elif seed is None:
            seed = int(self.np_random.integers(0, 2**31 - 1))
        super().reset(seed=seed)
        world_seed = int(seed)
        obs = self.sim.reset(world_seed)
        return obs, {"arrived": 0}

    def step(self, action):
        if self.sim.world is None:
            raise RuntimeError("step() before reset()")
        obs, reward, arrived, truncated = self.sim.step(np.asarray(action))
        done = self.sim.done
        info = {"arrived": int(done.sum()), "robot_rewards": reward}
        return obs, float(reward.sum()), bool(done.all()), bool(truncated and not done.all()), info


def register() -> None:
    """Registers ``swarmnav/Navigation-v0`` with Gymnasium (done when swarmnav.envs is imported)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="swarmnav.envs.single:SwarmGymEnv", disable_env_checker=False)
