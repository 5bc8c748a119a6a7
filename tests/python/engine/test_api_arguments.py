"""The Python API's arguments: a wrong type is a TypeError and a wrong value a ValueError, one
line naming the function and the argument; ``duration=`` is checked as ``world.duration`` is;
``model_copy(update=...)`` on a loaded scenario reaches ``run()`` (or is refused with the key);
a Result pickles after ``sight_pairs()``."""
from __future__ import annotations

import copy
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.scenario import ScenarioError

REPO = Path(__file__).resolve().parents[3]
OPEN_FIELD = REPO / "scenarios" / "open-field.yaml"


@pytest.fixture(scope="module")
def scenario():
    return swarmnav.load_scenario(OPEN_FIELD)


def _one_line(exc: BaseException, *fragments: str) -> None:
    text = str(exc)
    assert "\n" not in text, text
    for f in fragments:
        assert f in text, (f, text)


# --- wrong types --------------------------------------------------------------------------------

@pytest.mark.parametrize("value,shown", [
    (str(OPEN_FIELD), "the text"), (OPEN_FIELD, "PosixPath"), ({"name": "x"}, "dict"), (None, "NoneType"),
    (7, "the number 7"),
])
def test_run_and_build_world_want_a_scenario(value, shown):
    for fn, where in ((swarmnav.run, "swarmnav.run"), (swarmnav.build_world, "swarmnav.build_world")):
        with pytest.raises(TypeError) as info:
            fn(value)
        _one_line(info.value, where, "scenario must be a Scenario", shown)
        if isinstance(value, (str, Path)):
            assert "load_scenario(" in str(info.value)  # says how to get one


@pytest.mark.parametrize("kwargs,fragment", [
    ({"threads": "2"}, "threads must be a whole number, got the text '2'"),
    ({"threads": 2.5}, "threads must be a whole number, got the number 2.5"),
    ({"threads": True}, "threads must be a whole number, got the boolean True"),
    ({"introspection": "yes"}, "introspection must be True or False, got the text 'yes'"),
    ({"introspection": 1}, "introspection must be True or False"),
    ({"progress": "no"}, "progress must be True or False or None, got the text 'no'"),  # 'no' is truthy
    ({"stop_when_arrived": 0}, "stop_when_arrived must be True or False"),
    ({"duration": "10"}, "duration must be a number of seconds, got the text '10'"),
    ({"duration": [10]}, "duration must be a number of seconds, got list"),
    ({"duration": False}, "duration must be a number of seconds, got the boolean False"),
    ({"controller": 5}, "controller must be an object with a decide(batch) method"),
    ({"controller": object}, "make an instance"),
])
def test_run_refuses_wrong_types_naming_the_argument(scenario, kwargs, fragment):
    with pytest.raises(TypeError) as info:
        swarmnav.run(scenario, **kwargs)
    _one_line(info.value, "swarmnav.run: ", fragment)


@pytest.mark.parametrize("kwargs,fragment", [
    ({"threads": -1}, "threads must be 0 to 1024 (got -1)"),
    ({"threads": 5000}, "threads must be 0 to 1024 (got 5000)"),
])
def test_run_refuses_out_of_range_values(scenario, kwargs, fragment):
    with pytest.raises(ValueError) as info:
        swarmnav.run(scenario, **kwargs)
    _one_line(info.value, "swarmnav.run: ", fragment)


def test_numpy_numbers_are_numbers(scenario):
    r = swarmnav.run(scenario, threads=np.int64(1), duration=np.float64(0.3), introspection=np.bool_(False),
                     progress=False)
    assert r.metrics["steps"] == 10  # floor(0.3 / 0.03)


@pytest.mark.parametrize("call,fragment", [
    (lambda: swarmnav.load_scenario(5),
     "swarmnav.load_scenario: path must be a path (str or pathlib.Path), got the number 5"),
    (lambda: swarmnav.load_scenario(None), "path must be a path"),
    (lambda: swarmnav.load_scenario(b"scenarios/open-field.yaml"), "got bytes"),
    (lambda: swarmnav.load_scenario(OPEN_FIELD, [5]),
     "overrides[0] must be text like 'world.seed=4', got the number 5"),
    (lambda: swarmnav.load_scenario(OPEN_FIELD, {"world.seed": 3}), "overrides must be a list of text, got dict"),
    (lambda: swarmnav.load_run(5), "swarmnav.load_run: run_dir must be a path"),
    (lambda: swarmnav.sweep(5, out="x"), "swarmnav.sweep: spec must be a spec file's path, a dict or a SweepSpec"),
    (lambda: swarmnav.sweep({"scenarios": [str(OPEN_FIELD)], "seeds": 1}, out=5), "swarmnav.sweep: out must be a path"),
    (lambda: swarmnav.sweep({"scenarios": [str(OPEN_FIELD)], "seeds": 1}, out="x", workers="2"),
     "swarmnav.sweep: workers must be a whole number, got the text '2'"),
    (lambda: swarmnav.sweep({"scenarios": [str(OPEN_FIELD)], "seeds": 1}, out="x", workers=1.0),
     "workers must be a whole number"),
    (lambda: swarmnav.sweep({"scenarios": [str(OPEN_FIELD)], "seeds": 1}, out="x", client="tcp://h:8786"),
     "swarmnav.sweep: client must be a distributed.Client, got the text"),
])
def test_the_other_entry_points_refuse_wrong_types(tmp_path, monkeypatch, call, fragment):
    monkeypatch.chdir(tmp_path)  # nothing may be written; if something were, it would be here
    with pytest.raises(TypeError) as info:
        call()
    _one_line(info.value, fragment)
    assert list(tmp_path.iterdir()) == []


def test_a_lone_override_text_is_one_override():
    assert swarmnav.load_scenario(OPEN_FIELD, "world.seed=3").world.seed == 3


def test_sweep_workers_below_zero_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match=r"swarmnav.sweep: workers must be 0 to 4096 \(got -1\)"):
        swarmnav.sweep({"scenarios": [str(OPEN_FIELD)], "seeds": 1}, out=tmp_path / "o", workers=-1)
    assert not (tmp_path / "o").exists()


# --- duration= ------------------------------------------------------------------------------------

@pytest.mark.parametrize("duration", [-5, -0.03, -1e-300, float("nan"), float("inf"), -float("inf")])
def test_a_duration_that_is_no_time_is_refused_not_run_as_zero_steps(scenario, duration):
    with pytest.raises(ValueError) as info:
        swarmnav.run(scenario, duration=duration, progress=False)
    _one_line(info.value, "swarmnav.run: duration must be a finite number of seconds >= 0")


@pytest.mark.parametrize("duration", [1e300, 0.03 * 2**31 + 1.0])
def test_a_duration_beyond_the_engines_step_counter_is_refused(scenario, duration):
    # the engine counts steps in 32 bits: 2**31 - 1 steps of 0.03 s at most
    with pytest.raises(ValueError) as info:
        swarmnav.run(scenario, duration=duration, progress=False)
    _one_line(info.value, "swarmnav.run: duration=", "steps of 0.03 s, more than the engine's 2,147,483,647")


def test_a_duration_whose_recording_exceeds_the_budget_is_refused(scenario):
    # 9 robots x 32 bytes a frame, a frame every step (record_every 1), a 4 GiB budget: at most
    # 4 * 2**30 // 288 = 14,913,080 frames; ten more steps than that do not fit.
    frames = 4 * 2**30 // (9 * 32) + 10
    with pytest.raises(ScenarioError) as info:
        swarmnav.run(scenario, duration=frames * 0.03, progress=False)
    _one_line(info.value, "max_record_bytes")


@pytest.mark.parametrize("duration,steps", [(0.03, 1), (0.3, 10), (1, 33), (1.5, 50)])
def test_a_good_duration_runs_floor_duration_over_dt_steps(scenario, duration, steps):
    r = swarmnav.run(scenario, duration=duration, progress=False, stop_when_arrived=False)
    assert r.metrics["steps"] == steps == math.floor(duration / 0.03 + 1e-9)
    assert scenario.world.duration == 60  # the caller's scenario (the file says 60 s) is unchanged


# --- model_copy(update=...) -----------------------------------------------------------------------

def test_model_copy_of_the_groups_reaches_run(scenario):
    two = scenario.model_copy(update={"groups": [scenario.groups[0].model_copy(update={"count": 2})]})
    assert len(two.robot_table()) == 2 and len(scenario.robot_table()) == 9
    r = swarmnav.run(two, duration=0.3, progress=False)
    assert r.metrics["robots"] == 2 and r.positions.shape[1] == 2
    # the file's grid (3 columns, 2 m apart): two robots are one row of two, 2 m apart, at the start
    start = r.positions[0]
    assert start[1, 0] - start[0, 0] == pytest.approx(scenario.groups[0].start.grid.spacing)
    assert start[1, 1] == pytest.approx(start[0, 1])


def test_model_copy_of_the_robot_defaults_reaches_groups_that_did_not_set_their_own(scenario):
    bigger = scenario.model_copy(update={"robot": scenario.robot.model_copy(update={"radius": 0.4})})
    assert set(bigger.robot_table().radius) == {0.4}
    assert set(swarmnav.run(bigger, duration=0.3, progress=False).robots.radius) == {0.4}


def test_model_copy_of_the_world_reaches_run(scenario):
    finer = scenario.model_copy(update={"world": scenario.world.model_copy(update={"dt": 0.02, "duration": 0.5})})
    r = swarmnav.run(finer, progress=False, stop_when_arrived=False)
    assert r.metrics["steps"] == 25 and r.times[1] == pytest.approx(0.02)


def test_model_copy_with_a_bad_value_is_refused_naming_the_key(scenario):
    with pytest.raises(ScenarioError) as info:
        scenario.model_copy(update={"world": scenario.world.model_copy(update={"dt": -1.0})})
    assert info.value.path == ("world", "dt")
    _one_line(info.value, "must be > 0", "set by model_copy(update=...)")
    with pytest.raises(ScenarioError) as info:
        scenario.model_copy(update={"wrold": {}})
    _one_line(info.value, "unknown key 'wrold'", "did you mean 'world'")


def test_model_copy_without_update_keeps_the_checked_scenario(scenario):
    for same in (scenario.model_copy(), scenario.model_copy(deep=True), copy.copy(scenario)):
        assert same == scenario
        np.testing.assert_array_equal(same.robot_table().position, scenario.robot_table().position)


# --- pickling -------------------------------------------------------------------------------------

def test_a_result_pickles_before_and_after_sight_pairs(scenario):
    r = swarmnav.run(scenario, duration=0.6, progress=False)
    pickle.loads(pickle.dumps(r))
    pairs = r.sight_pairs(1)
    assert pairs.shape[1] == 2 and len(pairs) > 0  # robots 2 m apart with 4 m of vision see each other
    for back in (pickle.loads(pickle.dumps(r)), copy.deepcopy(r)):
        np.testing.assert_array_equal(back.positions, r.positions)
        assert back.metrics == r.metrics and back.scenario == r.scenario
        np.testing.assert_array_equal(back.sight_pairs(1), pairs)  # its world is built again
    assert r._sight_world is not None  # pickling did not drop the original's world
