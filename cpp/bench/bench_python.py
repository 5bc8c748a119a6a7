#!/usr/bin/env python3
"""Python in the loop: robot-steps per second of Python controllers against the engine's own, and
the cost of a step through the learning environments.

Scene: N robots on a jittered square grid (spacing 2 m, jitter 0.3 m), all heading to one target
1000 m beyond the grid, among 2 × 2 m boxes (1 per 100 m², seeded) over the grid and the strip
ahead: the shape of swarm_bench's standard scene, built as a scenario document. One engine thread
(robot-steps/s per core), no recording, the first 20 steps not timed; median of --runs runs,
round-robin over the configurations so that a busy spell of the host hits all of them alike.

    PYTHONPATH=examples python3 cpp/bench/bench_python.py --robots 1000 --steps 300 --runs 5
"""
import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))

import swarmnav  # noqa: E402
from swarmnav.world import build_world  # noqa: E402


def scene(n: int, seed: int = 0) -> dict:
    side = math.ceil(math.sqrt(n))
    rng = np.random.default_rng(seed)
    length = 2.0 * side
    boxes = []
    for _ in range(int(length * (length + 60) / 100)):
        x, y = rng.uniform(0, length + 60), rng.uniform(-length / 2, length / 2)
        boxes.append({"box": {"center": [round(x + length / 2 + 4, 3), round(y, 3)], "size": [2, 2],
                              "angle": round(float(rng.uniform(0, 90)), 2)}})
    return {"name": f"bench-{n}", "world": {"dt": 0.03, "duration": 1000, "seed": seed},
            "groups": [{"name": "swarm", "count": n, "target": [length + 1000, 0], "goal_radius": 2,
                        "start": {"grid": {"center": [0, 0], "spacing": 2.0, "columns": side}, "jitter": 0.3}}],
            "obstacles": boxes}


def time_world(scenario, steps: int, controller=None) -> float:
    world = build_world(scenario, threads=1, record_every=0, controller=controller)
    world.step(20)
    t = time.perf_counter()
    world.step(steps)
    return world.robot_count * steps / (time.perf_counter() - t)


def time_gym(scenario, steps: int) -> float:
    from swarmnav import envs

    env = envs.gym_env(scenario)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, np.float32)
    action[:, 0] = 1.0
    for _ in range(20):
        env.step(action)
    t = time.perf_counter()
    for _ in range(steps):
        env.step(action)
    return env.sim.n * steps / (time.perf_counter() - t)


def time_parallel(scenario, steps: int) -> float:
    from swarmnav import envs

    env = envs.parallel_env(scenario)
    env.reset(seed=0)
    action = np.array([1.0, 0.0], np.float32)
    for _ in range(20):
        env.step({a: action for a in env.agents})
    t = time.perf_counter()
    for _ in range(steps):
        env.step({a: action for a in env.agents})
    return env.sim.n * steps / (time.perf_counter() - t)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--no-envs", action="store_true")
    a = ap.parse_args()
    from paper_terms import TargetGroup
    from target_only import TargetOnly

    doc = scene(a.robots)
    paper = swarmnav.parse_scenario(doc)
    target = swarmnav.parse_scenario(dict(doc, controller={"kind": "target_only"}))
    configs = {
        "engine: paper controller (C++)": lambda: time_world(paper, a.steps),
        "engine: target_only (C++)": lambda: time_world(target, a.steps),
        "Python: examples TargetOnly (numpy)": lambda: time_world(paper, a.steps, TargetOnly()),
        "Python: examples TargetGroup (numpy)": lambda: time_world(paper, a.steps, TargetGroup()),
    }
    if not a.no_envs:
        configs["gym_env step (N x 2 action)"] = lambda: time_gym(paper, a.steps)
        configs["parallel_env step (dict of N actions)"] = lambda: time_parallel(paper, a.steps)
    results = {k: [] for k in configs}
    for _ in range(a.runs):
        for name, fn in configs.items():
            results[name].append(fn())
    print(f"N = {a.robots}, {a.steps} steps, 1 engine thread, median of {a.runs} (min–max), robot-steps/s:\n")
    print("| configuration | robot-steps/s | µs per step |")
    print("|---|---:|---:|")
    for name, xs in results.items():
        med = statistics.median(xs)
        print(f"| {name} | {med:,.0f} ({min(xs):,.0f}–{max(xs):,.0f}) | {a.robots / med * 1e6:,.0f} |")


if __name__ == "__main__":
    main()
