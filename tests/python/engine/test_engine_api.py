"""The engine seen from Python (issue 2's pytest items, issue 7's guard and Ctrl-C).

- ``World.positions``/``velocities`` are zero-copy, read-only views of engine memory that the
  engine updates in place, and that keep the world alive;
- ``step(n)`` runs and counts exactly n steps; the recording keeps every k-th one;
- Ctrl-C: ``swarmnav run`` writes what it computed, marked ``"interrupted": true``, and exits
  130 within a few seconds; ``swarmnav.run`` raises ``KeyboardInterrupt`` carrying ``.result``;
- the NaN/inf guard: a force that overflows stops the run with ``RuntimeError`` naming the
  robot, the step and the term, and the CLI exits 1 with that one line.
"""

from __future__ import annotations

import gc
import json
import subprocess
import sys
import textwrap
import time
import weakref
from pathlib import Path

import numpy as np
import pytest
import yaml

import swarmnav
from swarmnav import _core as core
from swarmnav import cli
from swarmnav.scenario import parse_scenario

REPO = Path(__file__).resolve().parents[3]


def small_world(**world_args) -> core.World:
    w = core.World(**{"dt": 0.03, "threads": 1, **world_args})
    w.add_robots(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]), np.full(3, 0.25), np.full(3, 2.0),
                 np.full(3, 4.0), np.full(3, 8, np.int32), np.zeros(3, np.int32),
                 np.tile([20.0, 0.0], (3, 1)), np.full(3, 1.0))
    return w


def data_address(a: np.ndarray) -> int:
    return a.__array_interface__["data"][0]


# --- zero-copy, read-only views ------------------------------------------------------------


@pytest.mark.parametrize("name", ["positions", "velocities"])
def test_state_views_share_engine_memory(name):
    w = small_world()
    w.step(1)
    a, b = getattr(w, name), getattr(w, name)
    assert a is not b  # a new view object on each access ...
    assert np.shares_memory(a, b)  # ... of the same memory
    assert data_address(a) == data_address(b)
    assert a.base is w  # tied to its owner, no copy in between
    assert not a.flags.owndata
    assert a.shape == (3, 2) and a.dtype == np.float64
    assert a.flags.c_contiguous and a.strides == (16, 8)  # row-major N x 2


@pytest.mark.parametrize("name", ["positions", "velocities"])
def test_state_views_are_read_only(name):
    w = small_world()
    w.step(1)
    a = getattr(w, name)
    before = a.copy()
    assert not a.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        a[0, 0] = 99.0
    with pytest.raises(ValueError, match="read-only"):
        a += 1.0
    with pytest.raises(ValueError, match="WRITEABLE"):
        a.setflags(write=True)  # no way to turn a view of engine memory writable
    np.testing.assert_array_equal(getattr(w, name), before)


def test_views_are_updated_in_place_by_step():
    w = small_world()
    w.step(1)
    q, p = w.positions, w.velocities
    q0, p0 = q.copy(), p.copy()
    address = data_address(q)
    for _ in range(5):  # one step at a time: a buffer swap per step would show every other one
        w.step(1)
        assert data_address(w.positions) == address, (
            "the engine moved its state to another buffer: views taken before the step now show "
            "an old state (a double buffer must be copied back, not swapped, to keep views live)"
        )
        np.testing.assert_array_equal(q, w.positions)
        np.testing.assert_array_equal(p, w.velocities)
    assert not np.array_equal(q, q0) and not np.array_equal(p, p0)  # the old views see the new state
    assert (q[:, 0] > q0[:, 0]).all()  # everyone drove towards the target at +x
    # Semi-implicit Euler over the 5 steps: the view holds exactly what the recording says.
    np.testing.assert_array_equal(q, w.frame_positions()[-1])


def test_a_view_keeps_the_world_alive():
    w = small_world()
    w.step(3)
    q = w.positions
    expected = q.copy()
    alive = weakref.ref(w)
    del w
    gc.collect()
    assert alive() is not None  # the view holds its owner
    np.testing.assert_array_equal(q, expected)
    del q
    gc.collect()
    assert alive() is None  # and nothing else does


# --- step(n) counts --------------------------------------------------------------------------


def test_step_runs_and_counts_exactly_n_steps():
    w = small_world(record_every=3)
    assert w.step_count == 0
    assert w.step(0) == 0 and w.step_count == 0
    assert w.step(7) == 7
    assert w.step(1) == 1
    assert w.step(12) == 12
    assert w.step_count == 20
    assert w.time == pytest.approx(20 * 0.03)
    assert w.frame_count == 20 // 3 + 1  # frame 0 is the start, then every 3rd step
    np.testing.assert_allclose(w.frame_times(), np.arange(0, 21, 3) * 0.03)
    assert w.frame_positions().shape == (w.frame_count, 3, 2)
    with pytest.raises(ValueError, match="n must be >= 0"):
        w.step(-1)
    assert w.step_count == 20


def test_step_in_chunks_equals_one_call():
    a, b = small_world(), small_world()
    a.step(30)
    for n in (1, 2, 3, 4, 20):
        b.step(n)
    assert a.step_count == b.step_count == 30
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.frame_positions(), b.frame_positions())


def test_run_result_matches_the_step_count():
    s = parse_scenario({"name": "count", "world": {"duration": 1.5, "record_every": 4},
                        "groups": [{"name": "a", "count": 2, "target": [30, 0],
                                    "start": {"positions": [[0, 0], [0, 2]]}}]})  # fmt: skip
    r = swarmnav.run(s, progress=False)
    assert r.metrics["steps"] == 50 and r.metrics["sim_time"] == pytest.approx(1.5)
    assert r.positions.shape == (50 // 4 + 1, 2, 2)
    assert r.metrics["interrupted"] is False


# --- Ctrl-C ----------------------------------------------------------------------------------

from support.long_run import LONG_RUN, LONG_RUN_RECORD_EVERY, LONG_RUN_STEPS  # noqa: E402


_API_INTERRUPT = textwrap.dedent(
    """
    import json, os, signal, sys, threading
    import swarmnav
    s = swarmnav.load_scenario(sys.argv[1])
    threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT)).start()
    try:
        swarmnav.run(s, threads=2, progress=False)
    except KeyboardInterrupt as exc:
        r = exc.result
        print(json.dumps({"interrupted": r.metrics["interrupted"], "steps": r.metrics["steps"],
                          "frames": r.positions.shape[0], "robots": r.positions.shape[1],
                          "finite": bool(r.positions.size and __import__("numpy").isfinite(r.positions).all()),
                          "times": r.times.shape[0]}))
        sys.exit(0)
    print("not interrupted")
    sys.exit(1)
    """
)


def test_ctrl_c_in_the_api_raises_keyboard_interrupt_carrying_the_result(tmp_path):
    scenario = tmp_path / "long.yaml"
    scenario.write_text(LONG_RUN)
    started = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", _API_INTERRUPT, str(scenario)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    got = json.loads(proc.stdout.splitlines()[-1])
    assert got["interrupted"] is True
    assert 0 < got["steps"] < LONG_RUN_STEPS
    assert got["frames"] == got["times"] == got["steps"] // LONG_RUN_RECORD_EVERY + 1
    assert got["robots"] == 100 and got["finite"]
    assert time.monotonic() - started < 60


# --- the NaN/inf guard -----------------------------------------------------------------------

# group_c = 1e300 is inside the parameter's documented range, but (n + c)^2 overflows in
# phi (eq. 4) and inf - inf is NaN: the group term of the first robot that sees a neighbour
# turns NaN at step 1, a legitimate way to trip the guard from Python.
OVERFLOW = {"name": "overflow", "world": {"duration": 2},
            "groups": [{"name": "a", "count": 2, "target": [20, 0], "start": {"positions": [[0, 0], [0, 2]]}}],
            "controller": {"group_c": 1.0e300}}  # fmt: skip


# Parameters so large that φ overflowed to NaN within a step used to reach the engine, whose guard
# then stopped the run (robot, step, term: tests/cpp/validation_test.cpp NanGuard.*). Every
# parameter now has a finite range, so such values are refused before anything runs.
def test_overflowing_parameters_are_refused_before_the_run():
    with pytest.raises(swarmnav.ScenarioError) as info:
        parse_scenario(OVERFLOW)
    assert info.value.path == ("controller", "group_c")
    assert "must be within" in info.value.reason


def test_overflowing_parameters_through_the_cli_are_exit_2_in_one_line(tmp_path, capsys):
    path = tmp_path / "overflow.yaml"
    path.write_text(yaml.safe_dump(OVERFLOW))  # not json.dumps: YAML 1.1 reads its 1e+300 as text
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet", "--no-plot"]) == cli.EXIT_INVALID
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and "controller.group_c" in lines[0], lines
    assert not out.exists()
