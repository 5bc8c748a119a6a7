"""The ``sensing:``, ``actuation:`` and kinematics keys: off by default, checked by key path,
settable per group, and with unicycle robots the paper's scenarios still succeed."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.scenario import ScenarioError, parse_scenario
from swarmnav.scenario.robot_models import robot_models

SCENARIOS = Path(__file__).resolve().parents[3] / "scenarios"


def doc(**extra) -> dict:
    d = {"name": "t", "world": {"duration": 20},
         "groups": [{"name": "a", "count": 2, "target": [10, 0], "start": {"positions": [[0, 0], [0, 1]]}},
                    {"name": "b", "count": 1, "target": [10, 5], "start": {"positions": [[0, 5]]}}]}
    for key, value in extra.items():
        d[key] = value
    return d


def test_no_sections_means_no_models():
    s = parse_scenario(doc())
    assert robot_models(s) == {}
    assert s.sensing.ray_noise == 0 and s.sensing.field_of_view == 360 and s.robot.kinematics == "holonomic"


def test_group_keys_override_the_top_level_key_by_key():
    d = doc(sensing={"ray_noise": 0.05, "neighbour_miss": 0.1}, actuation={"lag": 0.2})
    d["groups"][1]["sensing"] = {"ray_noise": 0.2}
    d["groups"][1]["kinematics"] = "unicycle"
    s = parse_scenario(d)
    m = robot_models(s)
    assert m["sensing.ray_noise"].tolist() == [0.05, 0.05, 0.2]
    assert m["sensing.neighbour_miss"].tolist() == [0.1, 0.1, 0.1]  # inherited by group b
    assert m["actuation.lag"].tolist() == [0.2, 0.2, 0.2]
    assert m["kinematics"].tolist() == [0, 0, 1]
    assert "sensing.ray_dropout" not in m  # nobody sets it


@pytest.mark.parametrize("edit, path, reason", [
    (lambda d: d.update(sensing={"ray_noise": -0.1}), "sensing.ray_noise", "must be >= 0"),
    (lambda d: d.update(sensing={"ray_dropout": 1.5}), "sensing.ray_dropout", "must be <= 1"),
    (lambda d: d.update(sensing={"neighbour_miss": -0.01}), "sensing.neighbour_miss", "must be >= 0"),
    (lambda d: d.update(sensing={"field_of_view": 0}), "sensing.field_of_view", "must be > 0"),
    (lambda d: d.update(sensing={"latency_steps": 1.5}), "sensing.latency_steps", "expected an integer"),
    (lambda d: d.update(sensing={"latency_steps": 700}), "sensing.latency_steps", "not shorter than the run"),
    (lambda d: d.update(sensing={"rays_hit_robot": True}), "sensing.rays_hit_robot", ""),
    (lambda d: d.update(actuation={"lag": -1}), "actuation.lag", "must be >= 0"),
    (lambda d: d["groups"][1].update(sensing={"ray_spurious": 2}), "groups[1].sensing.ray_spurious", "must be <= 1"),
    (lambda d: d["groups"][0].update(sensing={"latency_steps": 667}), "groups[0].sensing.latency_steps",
     "not shorter than the run"),
    (lambda d: d.update(robot={"kinematics": "tank"}), "robot.kinematics", "must be one of holonomic, unicycle"),
    (lambda d: d.update(robot={"max_angular_speed": 0}), "robot.max_angular_speed", "must be > 0"),
    (lambda d: d["groups"][0].update(wheel_base=-0.1), "groups[0].wheel_base", "must be >= 0"),
])
def test_bad_values_name_their_key_path(edit, path, reason):
    d = doc()
    edit(d)
    with pytest.raises(ScenarioError) as e:
        parse_scenario(d)
    line = str(e.value).splitlines()[0]
    assert f": {path}: " in line, line
    assert reason in line, line


def test_engine_sees_the_models():
    # Heavy position noise makes the run differ from the truthful one; the same seed repeats it.
    base = swarmnav.load_scenario(SCENARIOS / "open-field.yaml", ["world.duration=5"])
    noisy = swarmnav.load_scenario(SCENARIOS / "open-field.yaml",
                                   ["world.duration=5", "sensing.self_position_noise=0.3"])
    a = swarmnav.run(base, threads=1, progress=False, stop_when_arrived=False)
    b = swarmnav.run(noisy, threads=1, progress=False, stop_when_arrived=False)
    c = swarmnav.run(noisy, threads=2, progress=False, stop_when_arrived=False)
    assert not np.array_equal(a.positions, b.positions)
    assert np.array_equal(b.positions, c.positions)
    assert a.headings is None


def test_unicycle_runs_record_headings_along_the_velocity(tmp_path):
    s = swarmnav.load_scenario(SCENARIOS / "paper-wall.yaml", ["robot.kinematics=unicycle", "world.duration=10"])
    r = swarmnav.run(s, threads=1, progress=False)
    assert r.headings.shape == r.positions.shape[:2]
    side = r.velocities[..., 1] * np.cos(r.headings) - r.velocities[..., 0] * np.sin(r.headings)
    assert np.abs(side).max() < 1e-12
    back = swarmnav.load_run(r.save(tmp_path / "run"))
    assert np.array_equal(back.headings, r.headings)
    # The pictures draw each heading: a segment from the centre along it.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from swarmnav.pictures import plot

    fig, ax = plt.subplots()
    plot.draw_headings(ax, r, 100)
    seg = np.asarray(ax.collections[-1].get_segments())
    plt.close(fig)
    assert seg.shape == (9, 2, 2)
    assert np.allclose(seg[:, 0], r.positions[100])
    d = seg[:, 1] - seg[:, 0]
    assert np.allclose(np.arctan2(d[:, 1], d[:, 0]), r.headings[100])
    plot.save_trajectories(r, tmp_path / "t.png")


PAPER = ["paper-wall", "paper-corridor", "paper-c-shape"]


@pytest.mark.parametrize("name", PAPER)
def test_paper_scenarios_with_unicycle_robots(name):
    # docs/robustness-study.md has 20 jittered seeds each; the suite keeps 5 of them.
    ok = 0
    for seed in range(5):
        s = swarmnav.load_scenario(SCENARIOS / f"{name}.yaml", [f"world.seed={seed}", "groups.0.start.jitter=0.3",
                                                                 "robot.kinematics=unicycle"])
        m = swarmnav.run(s, threads=1, progress=False).metrics
        assert m["collisions"] == {"robot_robot": 0, "robot_obstacle": 0}, (seed, m)
        ok += m["success"]
    assert ok == 5, f"{name}: {ok}/5"
