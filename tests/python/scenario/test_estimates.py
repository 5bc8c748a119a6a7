"""Memory budgets checked before anything is built: the robot count, the recording (introspection
counted in world.max_record_bytes), the run's whole memory (what the robots see included), in the
loader and again in ``swarmnav.run`` with the run's own duration and introspection."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from pydantic import BaseModel

import swarmnav
from swarmnav.scenario import ScenarioError, estimates, parse_scenario
from swarmnav.world import build_world

REPO = Path(__file__).resolve().parents[3]


def doc(count=9, columns=3, spacing=2.0, duration=3.0, **world):
    return {"name": "budget", "world": {"dt": 0.03, "duration": duration, **world},
            "groups": [{"name": "g", "count": count, "target": [spacing * columns + 20, 0],
                        "start": {"grid": {"center": [0, 0], "spacing": spacing, "columns": columns}}}]}


def _two_groups(kinematics="holonomic"):
    d = doc()
    d["groups"].append({"name": "h", "count": 4, "target": [-20, 0], "kinematics": kinematics,
                        "start": {"positions": [[-5, 0], [-5, 2], [-5, 4], [-5, 6]]}})
    return d


# --- the recording: as the engine counts it ---------------------------------------------------

@pytest.mark.parametrize("record_every", [1, 7])
@pytest.mark.parametrize("introspection", [False, True])
@pytest.mark.parametrize("kinematics", ["holonomic", "unicycle"])
def test_recording_bytes_are_what_the_run_records(record_every, introspection, kinematics):
    d = _two_groups(kinematics)
    d["world"]["record_every"] = record_every
    s = parse_scenario(d)
    steps = 100  # 3 s at 0.03 s; no robot arrives that soon
    expected = estimates.recording_bytes(s, steps, introspection)
    # the engine's own count (World::recordingBytes, C++) ...
    assert build_world(s, introspection=introspection).recording_bytes(steps) == expected
    # ... and the bytes of the arrays the run hands back
    r = swarmnav.run(s, introspection=introspection, progress=False, threads=1)
    assert r.metrics["steps"] == steps
    held = r.positions.nbytes + r.velocities.nbytes + r.times.nbytes
    held += r.headings.nbytes if r.headings is not None else 0
    if introspection:
        held += sum(r.introspection[k].nbytes for k in ("event", "weights", "terms", "force"))
    assert held == expected
    # by hand: 13 robots; 32 B each (positions, velocities), + 8 heading, + 57 introspection; 8 B of time
    per_robot = 32 + (8 if kinematics == "unicycle" else 0) + (57 if introspection else 0)
    assert expected == (100 // record_every + 1) * (13 * per_robot + 8)


def test_introspection_counts_in_max_record_bytes_in_run():
    frames = 101
    without = frames * (9 * 32 + 8)
    with_intro = frames * (9 * 89 + 8)
    s = parse_scenario(doc(max_record_bytes=(without + with_intro) // 2))  # the loader: fits without
    assert swarmnav.run(s, progress=False, threads=1).metrics["steps"] == 100
    started = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        swarmnav.run(s, introspection=True, progress=False, threads=1)
    assert time.perf_counter() - started < 1.0  # refused before any step
    assert info.value.path == ("world", "record_every")
    assert f"the trajectory and its introspection would need {with_intro:,} bytes" in info.value.reason
    assert "101 frames of world.duration 3 s x 9 robots x 89 bytes" in info.value.reason
    # the smallest record_every that fits: frames(k) = 100 // k + 1 <= budget // (9 * 89 + 8)
    budget_frames = s.world.max_record_bytes // (9 * 89 + 8)
    k = next(k for k in range(1, 101) if 100 // k + 1 <= budget_frames)
    assert f"set world.record_every to at least {k}," in info.value.reason
    fixed = parse_scenario(doc(max_record_bytes=s.world.max_record_bytes, record_every=k))
    assert swarmnav.run(fixed, introspection=True, progress=False, threads=1).metrics["steps"] == 100


@pytest.mark.parametrize("duration,fragment", [
    (1.0e7, "333,333,334 frames of a run of 1e+07 s"),
    (3.0e6, "100,000,001 frames of a run of 3e+06 s"),
])
def test_run_with_a_duration_applies_the_loaders_budget(duration, fragment):
    s = parse_scenario(doc())
    with pytest.raises(ScenarioError) as info:
        swarmnav.run(s, duration=duration, progress=False)
    assert info.value.path == ("world", "record_every") and fragment in info.value.reason
    # the loader gives the same refusal for the same duration
    with pytest.raises(ScenarioError) as loader:
        parse_scenario(doc(duration=duration))
    assert loader.value.path == ("world", "record_every")
    assert info.value.reason.split(" (")[0] == loader.value.reason.split(" (")[0]


# --- robot counts -------------------------------------------------------------------------------

@pytest.mark.parametrize("counts,blamed", [([10_000_000], 0), ([600_000, 500_000], 0), ([3, 1_000_000], 1)])
def test_too_many_robots_are_refused_before_placement(counts, blamed):
    d = doc()
    d["groups"] = [{"name": f"g{k}", "count": c, "target": [5000, 0],
                    "start": {"grid": {"center": [0, 10 * k], "spacing": 1.0, "columns": 1000}}}
                   for k, c in enumerate(counts)]
    started = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        parse_scenario(d)
    assert time.perf_counter() - started < 2.0  # no robot placed
    assert info.value.path == ("groups", blamed, "count")
    assert f"{sum(counts):,} robots in all, more than the 1,000,000 a scenario may have" in info.value.reason


def test_exactly_the_limit_passes_the_count_check():
    s = parse_scenario(doc())
    # pydantic's own, unchecked copy (Scenario.model_copy checks and places the robots again):
    # placing a million robots is not this test's business
    big = BaseModel.model_copy(s, update={"groups": [s.groups[0].model_copy(update={"count": estimates.MAX_ROBOTS})]})
    estimates.check_robot_count(big, "x.yaml")
    over = BaseModel.model_copy(s, update={"groups": [s.groups[0].model_copy(update={"count": estimates.MAX_ROBOTS + 1})]})
    with pytest.raises(ScenarioError):
        estimates.check_robot_count(over, "x.yaml")
    with pytest.raises(ScenarioError, match="1,000,001 robots in all"):  # the checked copy: refused before placing
        s.model_copy(update={"groups": [s.groups[0].model_copy(update={"count": estimates.MAX_ROBOTS + 1})]})


def test_ten_million_robots_through_the_cli_is_one_line(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text(json.dumps(doc(count=10_000_000, columns=3000)))
    for argv in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "out")]):
        p = subprocess.run([sys.executable, "-m", "swarmnav", *argv], capture_output=True, text=True, timeout=120)
        assert p.returncode == 2, p.stderr
        assert p.stderr.strip() == (f"swarmnav: error: {path}: groups[0].count: 10,000,000 robots in all, more than "
                                    "the 1,000,000 a scenario may have; lower groups[0].count (10,000,000)")
    assert not (tmp_path / "out").exists()


# --- the run's memory -------------------------------------------------------------------------

def test_what_the_robots_see_is_counted_exactly_for_a_small_swarm():
    rng = np.random.default_rng(4)
    d = doc(count=200, columns=20, spacing=1.0)
    d["groups"][0]["start"] = {"positions": (np.arange(200)[:, None] * [0.7, 0.0]
                                             + rng.normal(0, 0.01, (200, 2))).tolist()}
    d["robot"] = {"vision_radius": 5.0}
    table = parse_scenario(d).robot_table()
    dist = np.hypot(*(table.position[:, None, :] - table.position[None, :, :]).transpose(2, 0, 1))
    brute = ((dist <= 5.0).sum(axis=1) - 1).mean()  # every robot, against every other
    assert estimates.mean_neighbours(table) == pytest.approx(brute, rel=1e-12)


def test_a_big_swarms_sample_matches_the_grid_count():
    # 100 x 100 robots 1 m apart; vision 1.5 m: an inner robot sees its 8 neighbours, an edge
    # robot 5, a corner 3: (98^2 * 8 + 4 * 98 * 5 + 4 * 3) / 10^4 = 7.8812 on average.
    d = doc(count=10_000, columns=100, spacing=1.0)
    d["robot"] = {"vision_radius": 1.5}
    table = parse_scenario(d).robot_table()
    assert estimates.mean_neighbours(table) == pytest.approx(7.8812, rel=0.03)


def test_a_huge_vision_radius_is_refused_for_its_memory():
    d = doc(count=3000, columns=60, spacing=1.0, max_memory_bytes=400_000_000)
    d["robot"] = {"vision_radius": 1.0e6}
    started = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        parse_scenario(d)
    assert time.perf_counter() - started < 10
    # every robot sees the 2,999 others: 3000 x 2999 x 64 B = 575,808,000 B = 549 MiB
    assert info.value.path == ("robot", "vision_radius")
    assert "549 MiB for what they see (2,999 others each at the start, vision_radius up to 1e+06 m)" in info.value.reason
    assert "more than world.max_memory_bytes = 400,000,000" in info.value.reason
    d["robot"] = {"vision_radius": 4.0}  # ~50 others each: fits
    parse_scenario(d)


def test_the_default_budget_is_this_machines_memory(monkeypatch):
    monkeypatch.setattr(estimates, "machine_memory", lambda: 50 * 2**20)
    d = doc(count=10_000, columns=100, spacing=1.0)  # 10^4 x 2,700 B = 25.7 MiB of robots ...
    d["world"]["duration"] = 30  # ... and 2 x 1001 frames x (32 x 10^4 + 8) B = 611 MiB of recording
    with pytest.raises(ScenarioError) as info:
        parse_scenario(d)
    assert info.value.path == ("world", "record_every")
    assert "more than this machine's 50 MiB (world.max_memory_bytes)" in info.value.reason
    assert "611 MiB for the recording and its copy" in info.value.reason
    d["world"]["max_memory_bytes"] = 2**30  # said explicitly: that budget, not the machine's
    assert len(parse_scenario(d).robot_table()) == 10_000


class _Still:
    """A Python controller that asks for no force (its decisions carry no terms)."""

    def decide(self, batch):
        return np.zeros((len(batch.position), 2))


def test_a_python_controllers_recording_is_counted_by_the_engine():
    """A Python controller's introspection holds no terms: the engine's PythonController says so,
    and the budget lets through a run that fits only without them."""
    s = parse_scenario(_two_groups())
    steps, frames = 100, 101
    # by hand: 13 robots x (32 B state + 1 B event + 0 weights/terms + 8 B force) + 8 B of time
    python_bytes = frames * (13 * (32 + 1 + 8) + 8)
    paper_bytes = frames * (13 * 89 + 8)
    assert estimates.recording_bytes(s, steps, True, terms=estimates.term_count(s, python=True)) == python_bytes
    assert estimates.recording_bytes(s, steps, True) == paper_bytes
    tight = parse_scenario({**_two_groups(), "world": {**_two_groups()["world"],
                                                       "max_record_bytes": (python_bytes + paper_bytes) // 2}})
    r = swarmnav.run(tight, introspection=True, progress=False, threads=1, controller=_Still())
    held = r.positions.nbytes + r.velocities.nbytes + r.times.nbytes
    held += sum(r.introspection[k].nbytes for k in ("event", "weights", "terms", "force"))
    assert r.metrics["steps"] == steps and held == python_bytes
    with pytest.raises(ScenarioError, match="the trajectory and its introspection would need"):
        swarmnav.run(tight, introspection=True, progress=False, threads=1)  # the paper controller's 4 terms


def _sampled_in_chunks(pos, vision, rows):
    """The general sampling (rows of the swarm against all of it), for the comparison below."""
    d = np.sqrt(((pos[None, :, :] - pos[rows, None, :]) ** 2).sum(axis=2))
    seen = d <= vision[rows, None]
    counts = np.empty(len(rows))
    counts[:] = seen.sum(axis=1) - 1
    lengths = (d * seen).sum(axis=1)
    return float(counts.mean()), float(lengths.sum() / counts.sum()) if counts.sum() else 0.0


@pytest.mark.parametrize("n", [2, 3, 9, 50, estimates.NEIGHBOUR_SAMPLE])
def test_a_swarm_small_enough_to_count_whole_gives_the_sampled_figures(n):
    rng = np.random.default_rng(n)
    pos, vision = rng.uniform(-10, 10, (n, 2)), rng.uniform(1, 8, n)
    assert estimates.sample_neighbours(pos, vision) == _sampled_in_chunks(pos, vision, np.arange(n))  # bit for bit
    # Three in a row 1 m apart, seeing 1.5 m: the ends see one each, the middle two; every pair 1 m apart.
    assert estimates.sample_neighbours(np.array([[0.0, 0], [1, 0], [2, 0]]), np.full(3, 1.5)) == (4 / 3, 1.0)


def test_the_start_sample_decides_only_when_the_bound_does_not_fit():
    # 100 robots 5 m apart seeing 1 m: each sees none of the others (sight 0 bytes), while the
    # bound of n - 1 = 99 others each would be 100 * 99 * 64 = 633,600 bytes of sight.
    d = doc(count=100, columns=10, spacing=5.0)
    d["robot"] = {"vision_radius": 1.0}
    roomy = parse_scenario(d)
    assert roomy._start_neighbours is None  # fits even if all saw all: no sample taken
    assert estimates.start_neighbours(roomy) == 0.0  # sampled when asked for
    steps = estimates.steps_of(3.0, 0.03)
    need = sum(estimates.run_memory(roomy, 0.0, steps, False)[k] for k in ("robots", "sight", "recording"))
    bound = sum(estimates.run_memory(roomy, 99.0, steps, False)[k] for k in ("robots", "sight", "recording"))
    assert bound - need == 633_600
    # A budget between the two: the bound does not fit, the sample does; the run is accepted.
    between = parse_scenario({**d, "world": {**d["world"], "max_memory_bytes": need + 1000}})
    assert between._start_neighbours == 0.0
    # Below what the run needs: refused as before, with the sample's figures.
    with pytest.raises(ScenarioError, match=r"world.max_memory_bytes = " + f"{need - 1:,}"):
        parse_scenario({**d, "world": {**d["world"], "max_memory_bytes": need - 1}})
