"""One engine world used from several Python threads at once.

A second thread that calls ``World.step`` while another is stepping gets a clear
``RuntimeError`` (never a Box2D assertion, a double free or a segmentation fault); reads
(``frame_positions``, ``frame_velocities``, ``frame_introspection``, ``perception(i)``,
``outcome``, ``memory(i)``, ...) from other threads during the steps see a whole state and
leave the trajectory bit-identical to an undisturbed run of the same number of steps.
Each case runs in a child process, so a crash is reported as a signal, not a lost session.
"""
from __future__ import annotations

import multiprocessing as mp
import signal
import threading
import time

import numpy as np
import pytest

import swarmnav

SCENARIO = """
name: threads
world: {dt: 0.05, duration: 60.0, seed: 3, threads: 2}
robot: {radius: 0.2, max_speed: 1.5, vision_radius: 3.0, rays: 24}
groups:
  - name: swarm
    count: 40
    start: {grid: {center: [2.8, 0.0], columns: 8, spacing: 0.8}}
    target: [30.0, 0.0]
obstacles:
  - box: {center: [12.0, 0.0], size: [1.0, 6.0]}
"""


def _world(tmp_path, introspection=True):
    path = tmp_path / "threads.yaml"
    path.write_text(SCENARIO)
    return swarmnav.build_world(swarmnav.load_scenario(path), introspection=introspection)


def _state(world):
    return (world.step_count, world.frame_positions().tobytes(), world.frame_velocities().tobytes(),
            world.frame_introspection()["force"].tobytes())


def _reference(tmp_path, steps):
    w = _world(tmp_path)
    w.step(steps)
    return _state(w)


def _in_child(fn, *args):
    """Runs fn(*args) in a forked child; returns what it returned, or fails on a signal."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)

    def target():
        try:
            child.send(("ok", fn(*args)))
        except BaseException as exc:  # report, do not hide
            child.send(("error", f"{type(exc).__name__}: {exc}"))

    p = ctx.Process(target=target)
    p.start()
    got = parent.recv() if parent.poll(240) else ("hang", None)
    p.join(10)
    if p.exitcode is None:
        p.kill()
        p.join()
    assert p.exitcode == 0, f"child died: exit code {p.exitcode} ({_signal_name(p.exitcode)}), {got}"
    assert got[0] == "ok", got
    return got[1]


def _signal_name(code):
    return signal.Signals(-code).name if code is not None and code < 0 else "-"


def _two_steppers(tmp_path):
    w = _world(tmp_path)
    errors, ran = [], []
    start = threading.Barrier(2)

    def stepper():
        start.wait()
        try:
            ran.append(w.step(400))
        except RuntimeError as exc:
            errors.append(str(exc))

    ts = [threading.Thread(target=stepper) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return errors, ran, w.step_count


def test_a_second_concurrent_step_is_refused_with_a_clear_error(tmp_path):
    errors, ran, steps = _in_child(_two_steppers, tmp_path)
    # Either the second thread came while the first was stepping (refused), or the first had
    # already finished (both ran): the steps done are exactly those reported.
    assert steps == sum(ran)
    assert len(ran) + len(errors) == 2
    for e in errors:
        assert "another thread is stepping this world" in e


def test_step_from_a_second_thread_while_one_steps_is_refused(tmp_path):
    def case(tmp_path):
        w = _world(tmp_path)
        ready = threading.Event()
        stop = threading.Event()
        done = []

        def long_stepper():
            while not stop.is_set():
                done.append(w.step(50))
                ready.set()

        t = threading.Thread(target=long_stepper)
        t.start()
        ready.wait(60)
        refused = []
        for _ in range(20):  # some of these land while the other thread is inside step()
            try:
                done.append(w.step(1))
            except RuntimeError as exc:
                refused.append(str(exc))
        stop.set()
        t.join()
        return len(refused), refused[:1], sum(done), w.step_count

    n_refused, sample, total, steps = _in_child(case, tmp_path)
    assert n_refused >= 1
    assert "another thread is stepping this world" in sample[0]
    assert total == steps


def _readers_during_steps(tmp_path, steps, chunk):
    w = _world(tmp_path)
    stop = threading.Event()
    problems, reads = [], [0]

    def reader(salt):
        i = salt
        n = w.robot_count
        while not stop.is_set():
            f = w.frame_count
            pos, vel = w.frame_positions(), w.frame_velocities()
            intro = w.frame_introspection()
            p = w.perception(i % n)
            m = w.memory(i % n) if w.step_count else None
            o = w.outcome
            # each call is whole; later calls may see later steps (never earlier ones)
            fi = intro["force"].shape[0]
            if pos.shape[1:] != (n, 2) or vel.shape[1:] != (n, 2) or intro["force"].shape[1:] != (n, 2) \
                    or not pos.shape[0] <= vel.shape[0] <= fi or intro["event"].shape[0] != fi:
                problems.append(("shape", pos.shape, vel.shape, intro["force"].shape))
            if pos.shape[0] < f or not np.isfinite(pos).all():
                problems.append(("frames", pos.shape[0], f))
            if p["neighbours"].shape[1] != 4 or not np.isfinite(p["position"]).all():
                problems.append(("perception", p["neighbours"].shape))
            if o["steps"] > w.step_count or (m is not None and not np.isfinite(m["average_speed"])):
                problems.append(("outcome", o["steps"]))
            i += 7
            reads[0] += 1

    ts = [threading.Thread(target=reader, args=(k,)) for k in range(3)]
    for t in ts:
        t.start()
    done = 0
    while done < steps:
        done += w.step(min(chunk, steps - done))
    stop.set()
    for t in ts:
        t.join()
    return problems, reads[0], _state(w)


@pytest.mark.parametrize("steps,chunk", [(300, 300), (240, 1), (200, 17)])
def test_reads_from_other_threads_during_steps_are_whole_and_change_nothing(tmp_path, steps, chunk):
    problems, reads, state = _in_child(_readers_during_steps, tmp_path, steps, chunk)
    assert problems == []
    assert reads > 0
    assert state == _reference(tmp_path, steps)


def _perception_hammer(tmp_path, steps):
    w = _world(tmp_path)
    stop = threading.Event()

    def poke():
        i = 0
        while not stop.is_set():
            w.perception(i % w.robot_count)
            i += 1

    t = threading.Thread(target=poke)
    t.start()
    for _ in range(steps):
        w.step(1)
    stop.set()
    t.join()
    return _state(w)


def test_perception_during_steps_does_not_change_the_trajectory(tmp_path):
    assert _in_child(_perception_hammer, tmp_path, 150) == _reference(tmp_path, 150)


def test_building_from_one_thread_while_another_steps_is_refused_cleanly(tmp_path):
    def case(tmp_path):
        w = _world(tmp_path)
        t = threading.Thread(target=w.step, args=(200,))
        t.start()
        while w.step_count == 0:  # the layout is fixed once stepping began
            time.sleep(0.001)
        try:
            w.add_circle((50.0, 50.0), 1.0)
            got = "added"
        except RuntimeError as exc:
            got = str(exc)
        t.join()
        return got, w.step_count

    got, steps = _in_child(case, tmp_path)
    assert got != "added" and "start" in got  # the layout is fixed once stepping began
    assert steps == 200
