"""Learning environments over swarmnav scenarios (``pip install ".[rl]"``).

- ``parallel_env(scenario, **options)``: a PettingZoo ``ParallelEnv``, one agent per robot.
- ``gym_env(scenario, **options)``: a Gymnasium ``Env`` with one policy for every robot
  (also ``gymnasium.make("swarmnav/Navigation-v0", scenario=...)`` once this module is imported).

``scenario`` is a Scenario, a scenario file name or a scenario document. Options:
``action`` ("force", m/s², or "velocity", m/s), ``neighbours`` (how many of the nearest seen
neighbours the observation holds, default 6), ``goal_range`` (m, where the goal offset
saturates, default 100), ``u_max`` (the force bound, default 10 m/s²), ``rewards``
(swarmnav.envs.Rewards), ``render_mode`` (None or "rgb_array"), ``threads`` (engine threads,
default 1). docs/envs.md has the observation, the reward and the episode rules.

>>> from swarmnav import envs
>>> env = envs.parallel_env("scenarios/open-field.yaml")
>>> obs, infos = env.reset(seed=0)
>>> len(env.agents), obs["robot_0"].shape
(9, (60,))
"""
from __future__ import annotations

from typing import Any

from .observation import ObservationLayout
from .simulation import Rewards, Simulation


def _require() -> None:
    try:
        import gymnasium  # noqa: F401
        import pettingzoo  # noqa: F401
    except ImportError as exc:
        raise ImportError(f"swarmnav.envs needs pettingzoo and gymnasium: pip install 'swarmnav[rl]' ({exc})") from None


def parallel_env(scenario: Any, **options):
    """A PettingZoo ParallelEnv over ``scenario`` (see swarmnav.envs.parallel.SwarmParallelEnv)."""
    _require()
    from .parallel import SwarmParallelEnv

    return SwarmParallelEnv(scenario, **options)


def gym_env(scenario: Any, **options):
    """A Gymnasium Env over ``scenario`` with one policy for all robots (swarmnav.envs.single)."""
    _require()
    from .single import SwarmGymEnv

    return SwarmGymEnv(scenario, **options)


try:
    from .single import ENV_ID, register as _register

    _register()
except ImportError:  # pragma: no cover - without gymnasium there is nothing to register
    ENV_ID = "swarmnav/Navigation-v0"

__all__ = ["ENV_ID", "ObservationLayout", "Rewards", "Simulation", "gym_env", "parallel_env"]
