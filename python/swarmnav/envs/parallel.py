"""``swarmnav.envs.parallel_env``: a scenario as a PettingZoo ParallelEnv, one agent per robot."""
from __future__ import annotations

from typing import Any, Optional

import numpy as np

from .render import RgbArrayRendering
from .simulation import Rewards, Simulation

from pettingzoo import ParallelEnv


class SwarmParallelEnv(RgbArrayRendering, ParallelEnv):
    """A scenario's robots as PettingZoo agents ``robot_0`` … ``robot_{N-1}``.

    Observation: the robot's own perception as a fixed-size float32 vector (see
    swarmnav.envs.observation). Action: a force (m/s², ``action="force"``, in ±u_max per axis)
    or a velocity (m/s, ``action="velocity"``, in ±max_speed per axis). An agent terminates when
    its robot arrives; every agent still running is truncated when the scenario's duration is
    over. Rewards: swarmnav.envs.simulation.
    """

    metadata = {"render_modes": ["rgb_array"], "name": "swarmnav_v0", "is_parallelizable": True}

    def __init__(self, scenario: Any, *, action: str = "force", neighbours: int = 6, goal_range: float = 100.0,
                 u_max: float = 10.0, rewards: Optional[Rewards] = None, render_mode: Optional[str] = None,
                 threads: int = 1):
        from gymnasium import spaces

        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array' (got {render_mode!r})")
        self.sim = Simulation(scenario, action=action, neighbours=neighbours, goal_range=goal_range, u_max=u_max,
                              rewards=rewards, threads=threads)
        self.render_mode = render_mode
        self.possible_agents = [f"robot_{i}" for i in range(self.sim.n)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        low, high = self.sim.layout.bounds()
        lo, hi = self.sim.action_bounds()
        self._observation_space = spaces.Box(low, high, dtype=np.float32)
        self._action_space = spaces.Box(np.float32(lo), np.float32(hi), shape=(2,), dtype=np.float32)
        self._observation_spaces = {a: self._observation_space for a in self.possible_agents}
        self._action_spaces = {a: self._action_space for a in self.possible_agents}
        self._rng = np.random.default_rng(self.sim.scenario.world.seed)
        self._renderer = None

    def observation_space(self, agent):
        return self._observation_spaces[agent]

    def action_space(self, agent):
        return self._action_spaces[agent]

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        """A new episode; ``seed`` sets the scenario's world.seed (the start jitter). Without one:
        the scenario's own seed the first time, then the next of the environment's sequence."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            world_seed = int(seed)
        elif self.sim.world is None:  # the first episode: the scenario as written
            world_seed = int(self.sim.scenario.world.seed)
        else:
            world_seed = int(self._rng.integers(0, 2**31 - 1))
        obs = self.sim.reset(world_seed)
        self.agents = list(self.possible_agents)
        infos: dict[str, dict] = {a: {} for a in self.agents}
        return {a: obs[i] for i, a in enumerate(self.agents)}, infos

    def step(self, actions: dict):
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"actions for agents that are not running: {', '.join(sorted(unknown))}")
        matrix = np.zeros((self.sim.n, 2))
        for agent, action in actions.items():
            matrix[self._index[agent]] = np.asarray(action, dtype=np.float64).reshape(2)
        obs, reward, arrived, truncated = self.sim.step(matrix)
        running = self.agents
        observations = {a: obs[self._index[a]] for a in running}
        rewards = {a: float(reward[self._index[a]]) for a in running}
        terminations = {a: bool(arrived[self._index[a]]) for a in running}
        truncations = {a: bool(truncated and not arrived[self._index[a]]) for a in running}
        infos: dict[str, dict] = {a: {} for a in running}
        self.agents = [a for a in running if not (terminations[a] or truncations[a])]
        return observations, rewards, terminations, truncations, infos
