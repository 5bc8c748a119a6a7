"""One robot alone in a random maze: it arrives whenever a wide enough path exists, in bounded time.

The escape guarantee (docs/controller.md, "Escaping traps"): in a static world where a path at
least 2·(radius + obstacle_safe_distance) wide leads into the goal disc, a lone robot arrives
within TIME_FACTOR · L / max_speed + TIME_SLACK, L the length of that path. The path and L come
from an independent grid search over the true obstacles (swarmnav.reachability), which the
robot never sees.
"""
import concurrent.futures as cf
import math

import numpy as np
import pytest

import swarmnav
from swarmnav.scenario import reachability, trap_layouts, traps

MAZES = 200
TIME_FACTOR = 6.0  # the bound stated in docs/controller.md
TIME_SLACK = 30.0  # s: starting up, the last metres into the goal disc


def maze_scenario(seed: int):
    """A random maze (trap_layouts.maze) with one robot, turned at random, no start jitter."""
    rng = np.random.default_rng([seed, 7777])
    layout = trap_layouts.maze(rng)
    group = layout["groups"][0]
    group["count"], group["start"]["grid"]["columns"], group["start"]["jitter"] = 1, 1, 0.0
    doc = traps._turned({"obstacles": layout["obstacles"], "groups": layout["groups"]},
                        rng.uniform(-math.pi, math.pi))
    doc = {"name": f"maze-{seed}", "world": {"dt": 0.03, "duration": 1200, "seed": seed}, **doc}
    return swarmnav.parse_scenario(doc, source=f"<maze {seed}>")


def one(seed: int):
    s = maze_scenario(seed)
    clearance = s.robot.radius + 1.2  # radius + obstacle_safe_distance (the default)
    path = reachability.path_lengths(s, clearance=clearance, cell=0.5)[0]
    m = swarmnav.run(s, threads=1, progress=False).metrics
    return seed, path, m["success"], m["time_to_goal"]["max"], s.robot.max_speed


@pytest.fixture(scope="module")
def results():
    with cf.ProcessPoolExecutor(2) as pool:
        return list(pool.map(one, range(MAZES), chunksize=4))


def test_every_maze_has_a_wide_path(results):
    # The mazes' corridors are 4.1 m or more: the guarantee's premise holds for each.
    assert all(np.isfinite(path) for _, path, *_ in results)


def test_the_lone_robot_arrives_in_every_maze_within_the_bound(results):
    late = [(seed, t, TIME_FACTOR * path / v + TIME_SLACK) for seed, path, ok, t, v in results
            if not ok or t > TIME_FACTOR * path / v + TIME_SLACK]
    assert not late, f"mazes where the robot did not arrive in time (seed, time, bound): {late}"
