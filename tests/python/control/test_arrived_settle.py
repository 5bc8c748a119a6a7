"""controller.arrived_settle (docs/controller.md, "Making way"): arrived robots with nobody to make
way for stop inside the goal; without it they never stop."""
import numpy as np

import swarmnav
from swarmnav.scenario import parse_scenario


def after_everyone_arrived(settle: bool):
    """Six robots into a goal disc that holds them with room to spare (radius 5 m, d_formation 4 m
    apart), run on 10 s past the last arrival: the speeds of the last 5 s, frames × robots."""
    doc = {"name": "settle", "world": {"dt": 0.05, "duration": 60, "seed": 0},
           "robot": {"radius": 0.25, "max_speed": 1.5},
           "controller": {"kind": "paper", "arrived_settle": settle},
           "groups": [{"name": "g", "count": 6, "target": [12, 0], "goal_radius": 5.0,
                       "start": {"grid": {"center": [0, 0], "spacing": 1.2, "columns": 3}}}],
           "obstacles": []}
    s = parse_scenario(doc)
    first = swarmnav.run(s, threads=1, progress=False)
    assert first.metrics["success"], first.metrics
    last = first.metrics["time_to_goal"]["max"]
    r = swarmnav.run(s, threads=1, progress=False, stop_when_arrived=False, duration=last + 10)
    inside = np.linalg.norm(r.positions[-1] - np.array([12.0, 0.0]), axis=1) <= 5.0
    speed = np.linalg.norm(np.diff(r.positions, axis=0), axis=2) / 0.05
    return speed[-100:], inside


def test_arrived_robots_inside_the_goal_settle_below_1_cm_per_s():
    speed, inside = after_everyone_arrived(settle=True)
    assert inside.any()
    assert speed[:, inside].max() < 0.01


def test_without_it_they_keep_moving():  # the rule is what makes them stop
    speed, inside = after_everyone_arrived(settle=False)
    assert speed.max() > 0.01
