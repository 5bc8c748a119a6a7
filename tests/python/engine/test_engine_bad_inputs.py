"""The raw engine API refuses bad values clearly and never aborts (issue 7).

Each case feeds a bad value straight to the engine (``swarmnav._core.World``) and must raise
``ValueError``/``IndexError``/``RuntimeError`` naming the problem, never abort the process.
Debian's Box2D keeps its assertions on and aborts (SIGABRT, exit 134) on degenerate shapes, so
every case runs in a child process of its own. The bad scenario *files* are in
tests/python/scenario/test_bad_inputs.py.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest


# --- the raw engine API ------------------------------------------------------------------------

# (id, Python statements run against a fresh ``w = World(dt=0.03, threads=1)``, the exception
# type expected, a fragment of its message). Each runs in a child process of its own: a Box2D
# assertion would kill only that child, and the test reports the signal.
ENGINE_CASES = [
    # shapes that reach Box2D's assertions when not checked first
    ("polygon-9-vertices", "w.add_polygon(np.array([[np.cos(a), np.sin(a)] for a in np.arange(9) * 2 * np.pi / 9]))",
     "ValueError", "3 to 8 points (got 9)"),
    ("polygon-2-vertices", "w.add_polygon(np.array([[0.0, 0.0], [1.0, 0.0]]))", "ValueError", "3 to 8 points (got 2)"),
    ("polygon-collinear", "w.add_polygon(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]))", "ValueError", "collinear"),
    ("polygon-collinear-4", "w.add_polygon(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]]))",
     "ValueError", "collinear"),
    ("polygon-duplicate", "w.add_polygon(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))",
     "ValueError", "points[1] and points[2] are 0 m apart: points closer than 0.005 m (5 mm) count as duplicates"),
    ("polygon-welded", "w.add_polygon(np.array([[0.0, 0.0], [1.0, 0.0], [1.001, 0.001], [0.0, 1.0]]))",
     "ValueError", "points[1] and points[2] are 0.001414 m apart"),
    ("polygon-nan-vertex", "w.add_polygon(np.array([[0.0, 0.0], [1.0, 0.0], [np.nan, 1.0]]))",
     "ValueError", "not finite"),
    ("polygon-inf-vertex", "w.add_polygon(np.array([[0.0, 0.0], [np.inf, 0.0], [0.0, 1.0]]))",
     "ValueError", "not finite"),
    ("polygon-non-convex", "w.add_polygon(np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]]))",
     "ValueError", "not convex"),
    ("polygon-bow-tie", "w.add_polygon(np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]))",
     "ValueError", "the polygon is self-intersecting: edge 0 crosses edge 2"),  # they cross at (0.5, 0.5)
    ("polygon-tiny", "w.add_polygon(np.array([[0.0, 0.0], [0.001, 0.0], [0.0, 0.001]]))", "ValueError", "5 mm"),
    ("polygon-wrong-shape", "w.add_polygon(np.zeros((3, 3)))", "TypeError", "add_polygon"),
    # valid in double precision, degenerate once Box2D rounds them to float32 far out
    ("polygon-thin-far-out", "w.add_polygon(np.array([[9.99e5, 9.99e5], [9.99e5 + 1, 9.99e5], [9.99e5, 9.99e5 + 0.006]]))",
     "ValueError", "too small for its distance from the origin"),
    ("polygon-flat-far-out", "w.add_polygon(np.array([[5e5, 5e5], [5e5 + 10, 5e5], [5e5 + 20, 5e5 + 0.0102]]))",
     "ValueError", "too small for its distance from the origin"),  # 5.1 mm off its chord in double, flat in float32
    ("box-small-far-out", "w.add_box((9.99e5, 9.99e5), (0.01, 0.01))", "ValueError", "too small"),
    ("wall-thin-far-out", "w.add_wall(np.array([[9.99e5, 9.99e5], [9.99e5 + 1, 9.99e5]]), 0.01)", "ValueError",
     "too small for its distance from the origin"),
    ("box-zero-size", "w.add_box((0.0, 0.0), (0.0, 1.0))", "ValueError", "size must be at least 0.01 m"),
    ("box-negative-size", "w.add_box((0.0, 0.0), (-1.0, 1.0))", "ValueError", "size must be at least 0.01 m"),
    ("box-nan-angle", "w.add_box((0.0, 0.0), (1.0, 1.0), float('nan'))", "ValueError", "must be finite"),
    ("box-inf-size", "w.add_box((0.0, 0.0), (float('inf'), 1.0))", "ValueError", "must be finite"),
    ("circle-negative-radius", "w.add_circle((0.0, 0.0), -1.0)", "ValueError", "radius must be finite and at least"),
    ("circle-zero-radius", "w.add_circle((0.0, 0.0), 0.0)", "ValueError", "radius must be finite and at least"),
    ("circle-nan-radius", "w.add_circle((0.0, 0.0), float('nan'))", "ValueError", "radius must be finite"),
    ("circle-nan-centre", "w.add_circle((float('nan'), 0.0), 1.0)", "ValueError", "centre is not finite"),
    ("circle-inf-centre", "w.add_circle((float('inf'), 0.0), 1.0)", "ValueError", "centre is not finite"),
    ("wall-one-point", "w.add_wall(np.array([[0.0, 0.0]]), 0.2)", "ValueError", "at least 2 points (got 1)"),
    ("wall-zero-thickness", "w.add_wall(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.0)", "ValueError", "thickness"),
    ("wall-nan-thickness", "w.add_wall(np.array([[0.0, 0.0], [1.0, 0.0]]), float('nan'))", "ValueError", "thickness"),
    ("wall-repeated-point", "w.add_wall(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]), 0.2)", "ValueError",
     "points[0] and points[1] are 0 m apart; consecutive wall points must be at least 0.005 m apart"),
    ("wall-nan-point", "w.add_wall(np.array([[0.0, 0.0], [np.nan, 0.0]]), 0.2)", "ValueError", "not finite"),
    ("obstacle-named-in-message", "w.add_circle((0.0, 0.0), -1.0, 'obstacles[7] (circle)')", "ValueError",
     "obstacles[7] (circle): radius"),
    # robots
    ("robot-nan-position", "w.add_robot((float('nan'), 0.0), (1.0, 0.0))", "ValueError", "robot 0: position"),
    ("robot-far-position", "w.add_robot((2e6, 0.0), (1.0, 0.0))", "ValueError", "beyond ±1e6 m"),
    ("robot-inf-target", "w.add_robot((0.0, 0.0), (float('inf'), 0.0))", "ValueError", "robot 0: target"),
    ("robot-nan-velocity", "w.add_robot((0.0, 0.0), (1.0, 0.0), velocity=(float('nan'), 0.0))", "ValueError",
     "velocity is not finite"),
    ("robot-zero-radius", "w.add_robot((0.0, 0.0), (1.0, 0.0), radius=0.0)", "ValueError", "radius must be"),
    ("robot-negative-radius", "w.add_robot((0.0, 0.0), (1.0, 0.0), radius=-1.0)", "ValueError", "radius must be"),
    ("robot-zero-speed", "w.add_robot((0.0, 0.0), (1.0, 0.0), max_speed=0.0)", "ValueError", "max_speed must be > 0"),
    ("robot-nan-speed", "w.add_robot((0.0, 0.0), (1.0, 0.0), max_speed=float('nan'))", "ValueError", "max_speed"),
    ("robot-zero-vision", "w.add_robot((0.0, 0.0), (1.0, 0.0), vision_radius=0.0)", "ValueError", "vision_radius"),
    ("robot-zero-goal-radius", "w.add_robot((0.0, 0.0), (1.0, 0.0), goal_radius=0.0)", "ValueError", "goal_radius"),
    ("robot-2-rays", "w.add_robot((0.0, 0.0), (1.0, 0.0), rays=2)", "ValueError", "rays must be 3 to 4096"),
    ("robot-negative-group", "w.add_robot((0.0, 0.0), (1.0, 0.0), group=-1)", "ValueError", "group must be >= 0"),
    ("robot-crosses-radius-per-step", "w.add_robot((0.0, 0.0), (1.0, 0.0), max_speed=100.0)", "ValueError",
     "m per step, not less than its radius 0.25 m"),
    ("robots-arrays-of-unequal-length",
     "w.add_robots(np.zeros((2, 2)), np.full(1, 0.25), np.ones(2), np.ones(2), np.full(2, 8, np.int32), "
     "np.zeros(2, np.int32), np.zeros((2, 2)), np.ones(2))", "ValueError", "radius: expected 2 rows, got 1"),
    ("robots-overlap-at-start", "w.add_robot((0.0, 0.0), (5.0, 0.0)); w.add_robot((0.1, 0.0), (5.0, 0.0)); "
     "w.check_start()", "ValueError", "robot 1 at (0.1, 0) overlaps robot 0 at (0, 0)"),
    ("robot-inside-obstacle-at-start", "w.add_circle((0.0, 0.0), 1.0); w.add_robot((0.5, 0.0), (5.0, 0.0)); "
     "w.check_start()", "ValueError", "overlaps obstacles[0] at the start"),
    # the world and its use
    ("world-dt-zero", "core.World(dt=0.0)", "ValueError", "world.dt: must be a finite number > 0"),
    ("world-dt-negative", "core.World(dt=-1.0)", "ValueError", "world.dt"),
    ("world-dt-nan", "core.World(dt=float('nan'))", "ValueError", "world.dt"),
    ("world-dt-inf", "core.World(dt=float('inf'))", "ValueError", "world.dt"),
    ("world-threads-negative", "core.World(threads=-1)", "ValueError", "world.threads"),
    ("world-threads-too-many", "core.World(threads=5000)", "ValueError", "world.threads"),
    ("world-record-every-negative", "core.World(record_every=-1)", "ValueError", "world.record_every"),
    ("step-negative", "w.add_robot((0.0, 0.0), (1.0, 0.0)); w.step(-1)", "ValueError", "n must be >= 0"),
    ("robot-after-start", "w.add_robot((0.0, 0.0), (5.0, 0.0)); w.step(1); w.add_robot((3.0, 0.0), (5.0, 0.0))",
     "RuntimeError", "already started"),
    ("obstacle-after-start", "w.add_robot((0.0, 0.0), (5.0, 0.0)); w.step(1); w.add_circle((3.0, 3.0), 1.0)",
     "RuntimeError", "already started"),
    ("perception-index-out-of-range", "w.add_robot((0.0, 0.0), (5.0, 0.0)); w.perception(5)", "IndexError",
     "out of range"),
    ("memory-index-out-of-range", "w.add_robot((0.0, 0.0), (5.0, 0.0)); w.memory(-1)", "IndexError", "out of range"),
    ("sight-pairs-wrong-length", "w.add_robot((0.0, 0.0), (5.0, 0.0)); w.sight_pairs(np.zeros((3, 2)))",
     "ValueError", "positions: expected 1 rows, got 3"),
    ("controller-null", "w.set_controller(None)", "ValueError", "controller is null"),
    ("controller-nan-parameter", "core.make_controller('paper', {'d_formation': float('nan')})", "ValueError",
     "controller.d_formation: must be finite"),
    ("controller-negative-parameter", "core.make_controller('paper', {'d_formation': -1.0})", "ValueError",
     "controller.d_formation"),
    ("controller-unknown-parameter", "core.make_controller('paper', {'nope': 1.0})", "ValueError",
     "unknown parameter of controller kind paper"),
    ("controller-unknown-kind", "core.make_controller('nope', {})", "ValueError", "controller.kind"),
]  # fmt: skip

# Runs in a fresh interpreter; forks one child per case (cheap after the imports) so that an
# abort in one case is seen as a signal and the other cases still run. Prints one JSON line.
_ENGINE_RUNNER = textwrap.dedent(
    """
    import json, os, sys, traceback
    import numpy as np
    from swarmnav import _core as core
    cases = json.loads(sys.stdin.read())
    results = {}
    for name, code in cases:
        read_end, write_end = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(read_end)
            try:
                w = core.World(dt=0.03, threads=1)
                exec(code, {"np": np, "core": core, "w": w})
                outcome = {"raised": None, "message": ""}
            except BaseException as exc:
                # The built-in class it is (the engine's EngineError is a ValueError).
                builtin = next(c for c in type(exc).__mro__ if c.__module__ == "builtins")
                outcome = {"raised": builtin.__name__, "message": str(exc)}
            os.write(write_end, json.dumps(outcome).encode())
            os._exit(0)
        os.close(write_end)
        chunks = []
        while True:
            chunk = os.read(read_end, 65536)
            if not chunk:
                break
            chunks.append(chunk)
        os.close(read_end)
        _, status = os.waitpid(pid, 0)
        outcome = json.loads(b"".join(chunks)) if chunks else {}
        outcome["signal"] = os.WTERMSIG(status) if os.WIFSIGNALED(status) else 0
        outcome["exit"] = os.WEXITSTATUS(status) if os.WIFEXITED(status) else None
        results[name] = outcome
    print(json.dumps(results))
    """
)


@pytest.fixture(scope="module")
def engine_outcomes() -> dict:
    cases = [(name, code) for name, code, _, _ in ENGINE_CASES]
    proc = subprocess.run([sys.executable, "-c", _ENGINE_RUNNER], input=json.dumps(cases),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.splitlines()[-1])


@pytest.mark.parametrize(("name", "raised", "message"), [(c[0], c[2], c[3]) for c in ENGINE_CASES],
                         ids=[c[0] for c in ENGINE_CASES])
def test_engine_refuses_without_aborting(engine_outcomes, name, raised, message):
    outcome = engine_outcomes[name]
    assert outcome["signal"] == 0, f"{name}: the process died of signal {outcome['signal']} (6 = a Box2D abort)"
    assert outcome["exit"] == 0
    assert outcome["raised"] == raised, outcome
    assert message in outcome["message"], outcome


def test_engine_abort_would_be_seen():
    """The runner itself: a case that really aborts shows up as SIGABRT, not as a pass."""
    proc = subprocess.run([sys.executable, "-c", _ENGINE_RUNNER],
                          input=json.dumps([["abort", "import os; os.abort()"]]),
                          capture_output=True, text=True, timeout=120)
    assert json.loads(proc.stdout.splitlines()[-1])["abort"]["signal"] == 6
