"""Python controllers: the batch (row i = robot i's own perception, as the engine sensed it), the
examples against the engine (target-only bit for bit, the numpy paper terms to 1e-12), memory,
velocity output, the checks of decide's answer, partial results on errors and Ctrl-C, scenario
files, and determinism."""
from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav import _core
from swarmnav.python_controller import ControllerError, load_class
from swarmnav.scenario import ScenarioError

REPO = Path(__file__).resolve().parents[3]
EXAMPLES = REPO / "examples"
sys.path.insert(0, str(EXAMPLES))
from paper_terms import TargetGroup, group_term, target_term  # noqa: E402
from target_only import TargetOnly  # noqa: E402


def scenario(name="open-field", *over):
    return swarmnav.load_scenario(REPO / "scenarios" / f"{name}.yaml", overrides=list(over))


class Recorder:
    """Delegates to ``inner`` and keeps a copy of every batch field it was given."""

    fields = ("position", "velocity", "target", "goal_radius", "radius", "max_speed", "vision_radius",
              "neighbour_count", "neighbour_offset", "neighbour_velocity", "neighbour_distance",
              "ray_distance", "ray_offset", "rays")

    def __init__(self, inner):
        self.inner = inner
        self.batches = []

    def decide(self, batch):
        self.batches.append({"step": batch.step, "time": batch.time, "dt": batch.dt,
                             **{f: np.array(getattr(batch, f)) for f in self.fields}})
        return self.inner.decide(batch)


def test_python_target_only_is_the_engine_target_only_bit_for_bit():
    s = scenario("open-field", "world.duration=12")
    engine = swarmnav.run(scenario("open-field", "world.duration=12", "controller.kind=target_only"),
                          threads=1, progress=False)
    python = swarmnav.run(s, threads=1, progress=False, controller=TargetOnly())
    assert python.positions.shape == engine.positions.shape and python.positions.shape[0] > 100
    assert np.array_equal(python.positions, engine.positions)
    assert np.array_equal(python.velocities, engine.velocities)


def test_each_row_is_that_robots_own_perception():
    s = scenario("paper-wall", "world.duration=9")
    world = swarmnav.build_world(s, threads=1)
    rec = Recorder(TargetGroup())
    world.set_python_controller(swarmnav.python_controller.engine_controller(rec))
    world.step(300)
    b = rec.batches[-1]
    assert b["step"] == 299 and b["time"] == pytest.approx(299 * s.world.dt) and b["dt"] == s.world.dt
    seen_hits = 0
    for i in range(world.robot_count):
        p = world.perception(i)  # what the engine sensed for robot i in the last step
        assert np.array_equal(b["position"][i], p["position"]) and np.array_equal(b["velocity"][i], p["velocity"])
        assert np.array_equal(b["target"][i], p["target"])
        k = b["neighbour_count"][i]
        assert k == len(p["neighbours"])
        assert np.array_equal(b["neighbour_offset"][i, :k], p["neighbours"][:, :2])
        assert np.array_equal(b["neighbour_velocity"][i, :k], p["neighbours"][:, 2:])
        x, y = p["neighbours"][:, 0], p["neighbours"][:, 1]
        assert np.array_equal(b["neighbour_distance"][i, :k], np.sqrt(x * x + y * y))  # as the engine computes it
        assert not b["neighbour_offset"][i, k:].any() and not b["neighbour_distance"][i, k:].any()
        hit = np.isfinite(b["ray_distance"][i])
        assert np.array_equal(np.flatnonzero(hit), p["rays"])
        assert np.array_equal(b["ray_offset"][i][hit], p["obstacles"])
        assert not b["ray_offset"][i][~hit].any()
        seen_hits += hit.sum()
    assert seen_hits > 0  # the wall is in view: the ray columns were exercised
    assert b["rays"].tolist() == [32] * world.robot_count and b["radius"].tolist() == [0.25] * world.robot_count


def test_batch_arrays_are_read_only_and_memory_is_own_and_kept():
    class Clock:
        memory_size = 2

        def __init__(self):
            self.writable = []

        def decide(self, batch):
            self.writable.append(batch.position.flags.writeable or batch.neighbour_offset.flags.writeable)
            batch.memory[:, 0] += batch.dt                    # a clock per robot
            batch.memory[:, 1] = np.arange(len(batch.memory))  # robot i writes only its own row
            return np.zeros((len(batch.position), 2))

    c = Clock()
    s = scenario("open-field", "world.duration=3")
    engine_side = swarmnav.python_controller.engine_controller(c)
    world = swarmnav.build_world(s, threads=1)
    world.set_python_controller(engine_side)
    world.step(40)
    assert len(c.writable) == 40 and not any(c.writable)
    with pytest.raises(ValueError, match="read-only"):
        engine_side.batch.position[0, 0] = 1.0
    assert np.allclose(engine_side.batch.memory[:, 0], 40 * s.world.dt)
    assert engine_side.batch.memory[:, 1].tolist() == list(range(9))


def test_numpy_paper_terms_match_the_engine_terms_on_recorded_perceptions():
    # crossing groups: many neighbours, both signs of n, relative velocities of two groups
    s = scenario("crossing-groups", "world.duration=20")
    rec = Recorder(TargetGroup())
    swarmnav.run(s, threads=1, progress=False, controller=rec)
    checked = neighbours = 0
    worst = 0.0
    for b in rec.batches[::25]:
        view = type("B", (), b)
        t_np, g_np = target_term(view, 10.0), group_term(view, 4.0, 0.3)
        for i in range(len(b["position"])):
            k = b["neighbour_count"][i]
            t_cpp = _core.target_term(b["position"][i], b["target"][i], 10.0)
            g_cpp = _core.group_term(b["neighbour_offset"][i, :k], b["neighbour_velocity"][i, :k],
                                     b["neighbour_distance"][i, :k], 4.0, 0.3)
            worst = max(worst, np.abs(t_np[i] - t_cpp).max(), np.abs(g_np[i] - g_cpp).max())
            checked += 1
            neighbours += k
    assert checked > 300 and neighbours > 1000
    assert worst <= 1e-12


def test_hand_computed_group_term():
    # One neighbour 2 m to the +x side, moving +1 m/s in y relative: n = 2 − 4 = −2 (repulsion).
    a, b, c = 3.0, 45.0, 1.807
    phi = (a + b) / 2 * (np.sqrt(1 + (-2 + c) ** 2) - np.sqrt(1 + c * c)) + (a - b) / 2 * -2
    expected = np.array([-phi, 0.3 * 1.0])
    view = type("B", (), {"neighbour_distance": np.array([[2.0, 0.0]]), "neighbour_count": np.array([1]),
                          "neighbour_offset": np.array([[[2.0, 0.0], [0.0, 0.0]]]),
                          "neighbour_velocity": np.array([[[0.0, 1.0], [0.0, 0.0]]])})
    assert np.allclose(group_term(view)[0], expected, rtol=0, atol=1e-12)
    assert np.allclose(_core.group_term([[2.0, 0.0]], [[0.0, 1.0]], [2.0]), expected, rtol=0, atol=1e-12)
    assert phi > 0  # the signed reading makes it repulsive: force towards −x


def test_target_group_controller_gathers_round_the_open_goal():
    # The terms alone (no priority system): the group travels 18-22 m together and settles round
    # the goal within goal radius + d_formation, the ring SPEC 4.5 predicts, without collisions.
    s = scenario("open-field")
    r = swarmnav.run(s, threads=1, progress=False, controller=TargetGroup())
    target = np.array(s.groups[0].target)
    start, end = (np.linalg.norm(r.positions[k] - target, axis=1) for k in (0, -1))
    assert start.min() > 17 and end.max() < 2.0 + 4.0 + 0.5
    assert r.metrics["collisions"] == {"robot_robot": 0, "robot_obstacle": 0}
    assert r.metrics["min_clearance"]["robot_robot"] > 1.0


def test_velocity_output():
    class Still:
        output = "velocity"

        def decide(self, batch):
            return np.zeros_like(batch.velocity)

    r = swarmnav.run(scenario("open-field", "world.duration=1"), threads=1, progress=False, controller=Still())
    assert np.abs(r.velocities[1:]).max() < 1e-12
    assert np.abs(r.positions - r.positions[0]).max() < 1e-12


class Failing:
    def __init__(self, at, answer):
        self.at, self.answer = at, answer

    def decide(self, batch):
        if batch.step == self.at:
            return self.answer(batch)
        return np.zeros((len(batch.position), 2))


def _boom(batch):
    raise ZeroDivisionError("no way")


def _nan(batch):
    out = np.zeros((len(batch.position), 2))
    out[4, 1] = np.nan
    return out


def _interrupt(batch):
    raise KeyboardInterrupt


@pytest.mark.parametrize("answer, words", [
    (_boom, r"decide raised ZeroDivisionError at step 40 \(deciding for robots 0\.\.8\): no way"),
    (_nan, r"robot 4 at step 40: .*non-finite force \(0\.0, nan\)"),
    (lambda b: np.zeros((8, 2)), r"at step 40 returned shape \(8, 2\); expected \(9, 2\)"),
    (lambda b: np.zeros((9, 2), dtype=int), r"at step 40 returned dtype int64; expected floating point"),
    (lambda b: [[0.0, 0.0]] * 9, r"at step 40 returned list; expected a numpy array"),
])
def test_a_bad_answer_names_the_step_and_keeps_the_partial_run(answer, words):
    s = scenario("open-field", "world.record_every=1")
    with pytest.raises(ControllerError, match=words) as info:
        swarmnav.run(s, threads=1, progress=False, controller=Failing(40, answer))
    partial = info.value.result
    assert partial.metrics["interrupted"] is True and partial.metrics["steps"] == 40
    assert partial.positions.shape == (41, 9, 2)  # frames 0..40: the failed step was not committed


def test_ctrl_c_inside_decide_keeps_the_partial_run():
    with pytest.raises(KeyboardInterrupt) as info:
        swarmnav.run(scenario("open-field"), threads=1, progress=False, controller=Failing(25, _interrupt))
    assert info.value.result.metrics["interrupted"] is True and info.value.result.metrics["steps"] == 25


def test_not_a_controller():
    # A wrong type of argument: TypeError naming it (swarmnav.arguments), before anything is built.
    with pytest.raises(TypeError, match="swarmnav.run: controller must be an object with a decide"):
        swarmnav.run(scenario("open-field"), controller=object())
    with pytest.raises(TypeError, match="make an instance"):
        swarmnav.run(scenario("open-field"), controller=TargetOnly)


def write(tmp_path, controller: str) -> Path:
    text = (REPO / "scenarios" / "open-field.yaml").read_text()
    path = tmp_path / "s.yaml"
    path.write_text(text + "\n" + controller)
    return path


def test_scenario_file_selects_a_python_controller(tmp_path):
    path = write(tmp_path, f"controller:\n  kind: python\n  class: {EXAMPLES / 'target_only.py'}:TargetOnly\n"
                           "  options: {u_max: 10.0, damping: 0.5}\n")
    s = swarmnav.load_scenario(path, overrides=["world.duration=12"])
    python = swarmnav.run(s, threads=1, progress=False)
    engine = swarmnav.run(scenario("open-field", "world.duration=12", "controller.kind=target_only"),
                          threads=1, progress=False)
    assert np.array_equal(python.positions, engine.positions)
    assert python.metrics["scenario"] == "open-field"


@pytest.mark.parametrize("controller, where, words", [
    ("controller: {kind: python}", "controller.class", "is required with kind python"),
    ("controller: {kind: python, class: nope}", "controller.class", "module:Class"),
    ("controller: {kind: python, class: 'examples/none.py:X'}", "controller.class", "no file examples/none.py"),
    ("controller: {kind: python, class: 'json:Nope'}", "controller.class", "json has no 'Nope'"),
    ("controller: {kind: python, class: 'no_such_module_x:A'}", "controller.class", "cannot import"),
    ("controller: {kind: python, class: 'a:B', c1: 0.3}", "controller.c1", "takes only kind, class, options"),
    ("controller: {kind: python, class: 'a:B', options: 3}", "controller.options", "must be a mapping"),
])
def test_bad_python_controller_sections(tmp_path, controller, where, words):
    path = write(tmp_path, controller)
    with pytest.raises(ScenarioError) as info:
        swarmnav.run(swarmnav.load_scenario(path), threads=1, progress=False)
    text = str(info.value)
    assert f": {where}: " in text and words in text, text


def test_options_that_the_class_refuses(tmp_path):
    path = write(tmp_path, f"controller: {{kind: python, class: '{EXAMPLES / 'target_only.py'}:TargetOnly', "
                           "options: {speed: 3}}")
    with pytest.raises(ScenarioError, match=r"controller\.class: .*TargetOnly\(speed=3\) failed: TypeError"):
        swarmnav.run(swarmnav.load_scenario(path), progress=False)


CONTROLLERS = """\
import numpy as np


class Raises:
    def decide(self, batch):
        raise ValueError("no way")


class WrongShape:
    def decide(self, batch):
        return np.zeros((1, 2))


class BadMemory:
    memory_size = -1

    def decide(self, batch):
        return np.zeros((len(batch.position), 2))


class Huge:
    output = "velocity"

    def decide(self, batch):
        out = np.zeros((len(batch.position), 2))
        out[3] = 1e308  # finite, but (v - p) / dt is not
        return out


class Wide:
    def decide(self, batch):
        out = np.zeros((len(batch.position), 2), dtype=np.longdouble)
        out[2, 1] = np.longdouble("1e400")  # finite in long double, beyond float64
        return out
"""


def in_a_folder(tmp_path, name: str) -> Path:
    """A scenario naming ``ctl/controllers.py:NAME`` beside it, as a user's project would."""
    (tmp_path / "ctl").mkdir(exist_ok=True)
    (tmp_path / "ctl" / "controllers.py").write_text(CONTROLLERS)
    return write(tmp_path, f"controller:\n  kind: python\n  class: ctl/controllers.py:{name}\n")


@pytest.mark.parametrize("name, words", [
    ("Raises", "ctl/controllers.py:Raises.decide raised ValueError at step 0 (deciding for robots 0..8): no way"),
    ("WrongShape", "ctl/controllers.py:WrongShape.decide at step 0 returned shape (1, 2); expected (9, 2)"),
    ("BadMemory", "controller.class: ctl/controllers.py:BadMemory.memory_size must be a whole number 0..4096"),
])
def test_errors_name_the_controller_as_the_scenario_does(tmp_path, capsys, name, words):
    from swarmnav import cli

    path = in_a_folder(tmp_path, name)
    code = cli.main(["run", str(path), "--out", str(tmp_path / "out"), "--no-plot", "--quiet"])
    err = capsys.readouterr().err
    assert code in (cli.EXIT_FAILED, cli.EXIT_INVALID) and words in err, err
    assert "swarmnav_user" not in err


@pytest.mark.parametrize("name, words", [
    ("Huge", r"robot 3 at step 0: ctl/controllers\.py:Huge\.decide returned the velocity \(1e\+308, 1e\+308\), "
             r"finite but too large: the force \(v − p\)/dt it asks for overflows; a velocity must stay within "
             r"5\.39e\+306 m/s of the robot's own \(dt 0\.03 s\); 1 robot\(s\) affected"),
    ("Wide", r"robot 2 at step 0: ctl/controllers\.py:Wide\.decide returned the force \(0\.0, 1e\+400\), finite "
             r"but too large for float64 \(at most 1\.8e\+308\); 1 robot\(s\) affected"),
])
def test_a_finite_answer_too_large_says_what_overflowed_without_a_numpy_warning(tmp_path, name, words):
    import warnings

    if name == "Wide" and np.finfo(np.longdouble).max <= np.finfo(np.float64).max:
        pytest.skip("long double is float64 here")
    s = swarmnav.load_scenario(in_a_folder(tmp_path, name))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # as on a terminal: a RuntimeWarning would be shown
        with pytest.raises(ControllerError, match=words) as info:
            swarmnav.run(s, threads=1, progress=False)
    assert [str(w.message) for w in caught] == []
    assert info.value.result.metrics["interrupted"] is True and info.value.result.metrics["steps"] == 0


def test_load_class_forms():
    assert load_class("target_only:TargetOnly") is TargetOnly  # importable module (examples on the path)
    cls = load_class(f"{EXAMPLES / 'paper_terms.py'}:TargetGroup")
    assert cls.__name__ == "TargetGroup"


def digest(r) -> str:
    return hashlib.sha256(r.positions.tobytes() + r.velocities.tobytes()).hexdigest()


def test_deterministic_at_any_thread_count():
    s = scenario("paper-wall", "world.duration=20")
    runs = [digest(swarmnav.run(s, threads=t, progress=False, controller=TargetGroup())) for t in (1, 2, 1)]
    assert runs[0] == runs[1] == runs[2]


def test_sigint_during_a_python_controlled_cli_run_writes_the_partial_run(tmp_path):
    slow = tmp_path / "slow.py"
    slow.write_text("import time\nimport numpy as np\n\nclass Slow:\n    def decide(self, batch):\n"
                    "        time.sleep(0.01)\n        return np.zeros((len(batch.position), 2))\n")
    path = write(tmp_path, f"controller: {{kind: python, class: '{slow}:Slow'}}")
    out = tmp_path / "out"
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.Popen([sys.executable, "-m", "swarmnav", "run", str(path), "--out", str(out), "--no-plot",
                             "--quiet"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    import json

    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["interrupted"] is True and 0 < metrics["steps"] < 4000
