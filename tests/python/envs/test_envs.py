"""Learning environments: the PettingZoo and Gymnasium API checks, seeding, the observation
(row i = robot i's own perception), the reward against hand-computed values, terminations at
arrival, truncation at the duration, velocity actions, rendering, and that observing between
steps changes nothing."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import gymnasium  # make test installs both (.ci/rl-deps.sh): missing, the tests fail
import pettingzoo  # noqa: F401

import swarmnav  # noqa: E402
from swarmnav import envs  # noqa: E402

REPO = Path(__file__).resolve().parents[3]
OPEN = str(REPO / "scenarios" / "open-field.yaml")
sys.path.insert(0, str(REPO / "examples"))
from target_only import TargetOnly  # noqa: E402


def doc(positions, target=(10.0, 0.0), duration=30.0, obstacles=()):
    return {"name": "env-test", "world": {"dt": 0.03, "duration": duration, "seed": 0},
            "groups": [{"name": "g", "count": len(positions), "target": list(target), "goal_radius": 1.0,
                        "start": {"positions": [list(p) for p in positions]}}],
            "obstacles": list(obstacles)}


def test_parallel_api_test_passes():
    from pettingzoo.test import parallel_api_test

    env = envs.parallel_env(OPEN, render_mode="rgb_array")
    parallel_api_test(env, num_cycles=300)


def test_parallel_seed_test_passes():
    from pettingzoo.test import parallel_seed_test

    parallel_seed_test(lambda: envs.parallel_env(OPEN), num_cycles=60)


def test_gymnasium_env_checker_passes_and_make_works():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(envs.ENV_ID, scenario=OPEN, render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=3)
    assert obs.shape == (9, env.unwrapped.sim.layout.size) and info == {"arrived": 0}
    assert isinstance(envs.gym_env(OPEN), envs.single.SwarmGymEnv)


def test_observation_rows_are_each_robots_own_perception():
    s = swarmnav.load_scenario(REPO / "scenarios" / "paper-wall.yaml", overrides=["groups.0.start.jitter=0.3"])
    env = envs.parallel_env(s, neighbours=3)
    obs, _ = env.reset(seed=0)
    for _ in range(180):  # towards the wall: rays hit it, neighbours around (jitter: no distance ties)
        obs, *_ = env.step({a: np.array([1.0, 0.0], np.float32) for a in env.agents})
    world = env.sim.world
    layout = env.sim.layout
    hits = 0
    for i, agent in enumerate(env.possible_agents):
        row = obs[agent]
        pos, vel = world.positions[i], world.velocities[i]
        target = np.array(env.sim.scenario.groups[0].target)
        assert np.allclose(row[0:2], target - pos, atol=1e-5) and np.allclose(row[2:4], vel, atol=1e-6)
        # the nearest three of the neighbours the engine sensed for robot i, nearest first
        nb = world.perception(i)["neighbours"]
        nb = nb[np.argsort(np.hypot(nb[:, 0], nb[:, 1]), kind="stable")]
        for slot in range(3):
            block = row[4 + 4 * slot:8 + 4 * slot]
            if slot < len(nb):
                assert np.allclose(block, nb[slot], atol=1e-5)
            else:
                assert not block.any()
        hit = world.perception(i)
        expected_rays = np.ones(32)
        expected_rays[hit["rays"]] = np.hypot(*hit["obstacles"].T) / 4.0
        assert np.allclose(row[16:], expected_rays, atol=1e-6)
        rays = row[4 + 12:]
        assert rays.shape == (32,) and ((rays > 0) & (rays <= 1)).all()
        hits += int((rays < 1).sum())
    assert hits > 0 and layout.size == 4 + 12 + 32


def test_reward_progress_time_and_arrival_by_hand():
    # One robot at rest 3 m from a 1 m goal, pushed at 10 m/s² towards it (speed limit 2 m/s).
    env = envs.parallel_env(doc([(7.0, 0.0)]), u_max=10.0)
    env.reset(seed=0)
    dt, x, v = 0.03, 7.0, 0.0
    total = 0.0
    for step in range(1, 200):
        obs, rew, term, trunc, _ = env.step({"robot_0": np.array([10.0, 0.0], np.float32)})
        v = min(v + 10.0 * dt, 2.0)
        before, x = 10.0 - x, x + v * dt
        expected = (before - (10.0 - x)) - 0.1 * dt
        if term["robot_0"]:
            assert 10.0 - x <= 1.0 and rew["robot_0"] == pytest.approx(expected + 10.0, abs=1e-9)
            assert env.agents == []
            break
        assert rew["robot_0"] == pytest.approx(expected, abs=1e-9)
        total += rew["robot_0"]
    else:
        pytest.fail("the robot never arrived")
    # v = 0.3 k m/s for k <= 6, then 2 m/s: 0.03 (6.3 + 2 (n - 6)) >= 2 m first at n = 37
    assert step == 37


def test_a_collision_costs_the_penalty_to_both_robots():
    env = envs.parallel_env(doc([(0.0, 0.0), (1.0, 0.0)], target=(30.0, 0.0)))
    env.reset(seed=0)
    found = False
    for _ in range(30):  # drive them into each other: robot 0 forward, robot 1 backward
        _, rew, *_ = env.step({"robot_0": np.array([10.0, 0.0], np.float32),
                               "robot_1": np.array([-10.0, 0.0], np.float32)})
        if len(env.sim.world.collisions):
            found = True
            assert rew["robot_0"] < -9 and rew["robot_1"] < -9  # −10 each, minus little else
            break
    assert found


def test_truncation_at_the_duration():
    env = envs.parallel_env(doc([(0.0, 0.0), (0.0, 2.0)], duration=0.3))
    env.reset(seed=0)
    for k in range(10):
        _, _, term, trunc, _ = env.step({a: np.zeros(2, np.float32) for a in env.agents})
    assert trunc == {"robot_0": True, "robot_1": True} and not any(term.values()) and env.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_velocity_actions_reach_the_velocity():
    env = envs.parallel_env(doc([(0.0, 0.0)], target=(30.0, 0.0)), action="velocity")
    assert env.action_space("robot_0").high.tolist() == [2.0, 2.0]
    env.reset(seed=0)
    obs, *_ = env.step({"robot_0": np.array([1.0, -0.5], np.float32)})
    assert np.allclose(obs["robot_0"][2:4], [1.0, -0.5], atol=1e-6)


def test_render_draws_the_robots_where_they_are():
    env = envs.parallel_env(OPEN, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(60):
        env.step({a: np.array([10.0, 0.0], np.float32) for a in env.agents})
    later = env.render()
    assert first.shape == later.shape and first.shape[2] == 3 and first.dtype == np.uint8
    assert (first != later).any()
    env.close()


def test_observing_every_step_does_not_change_the_run():
    s = swarmnav.load_scenario(REPO / "scenarios" / "paper-wall.yaml", overrides=["world.duration=6"])
    reference = swarmnav.run(s, threads=1, progress=False, controller=TargetOnly(), stop_when_arrived=False)
    sim = envs.Simulation(s, u_max=1e9)
    sim.reset(s.world.seed)
    controller = TargetOnly()
    for k in range(reference.positions.shape[0] - 1):
        sim.step(controller.decide(sim.batch))  # the same law from the same perception, via the env
    assert np.array_equal(np.array(sim.world.positions), reference.positions[-1])


def test_bad_options():
    with pytest.raises(ValueError, match="action must be"):
        envs.parallel_env(OPEN, action="jump")
    with pytest.raises(ValueError, match="neighbours"):
        envs.parallel_env(OPEN, neighbours=-1)
    with pytest.raises(ValueError, match="render_mode"):
        envs.gym_env(OPEN, render_mode="human")


def test_the_safety_layer_shields_actions_only_when_the_scenario_asks():
    # The same head-on drive as above: with controller.safety true the robots never meet.
    d = doc([(0.0, 0.0), (1.0, 0.0)], target=(30.0, 0.0))
    d["controller"] = {"kind": "paper", "safety": True}
    env = envs.parallel_env(d)
    env.reset(seed=0)
    assert env.sim.world.safety["enabled"]
    for _ in range(30):
        env.step({"robot_0": np.array([10.0, 0.0], np.float32), "robot_1": np.array([-10.0, 0.0], np.float32)})
    assert len(env.sim.world.collisions) == 0
    plain = envs.parallel_env(doc([(0.0, 0.0), (1.0, 0.0)], target=(30.0, 0.0)))
    plain.reset(seed=0)
    assert not plain.sim.world.safety["enabled"]
