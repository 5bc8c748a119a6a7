"""Pictures estimate what their lines of sight will cost before drawing: a huge vision radius
(every robot sees every other) is refused in one line that says how much and how to leave them
out, long films are refused before their first frame, the replay and the swarm curves thin what
they compute; what is drawn is drawn in chunks, so Ctrl-C stops a picture within a second.

The swarm here has no obstacles and a vision radius of 10^6 m: every one of its 300 robots sees
the 299 others, so each frame has exactly 300 x 299 / 2 = 44,850 pairs."""
from __future__ import annotations

import gc
import signal
import time

import numpy as np
import pytest

import swarmnav
from swarmnav import cli
from swarmnav.pictures import animate, cost, insight, plot, replay

PAIRS = 300 * 299 // 2


@pytest.fixture(scope="module")
def crowd(tmp_path_factory):
    doc = {"name": "crowd", "world": {"dt": 0.03, "duration": 0.3}, "robot": {"vision_radius": 1.0e6},
           "groups": [{"name": "g", "count": 300, "target": [200, 0],
                       "start": {"grid": {"center": [0, 0], "spacing": 1.0, "columns": 20}}}]}
    r = swarmnav.run(swarmnav.parse_scenario(doc), progress=False, threads=1)
    out = tmp_path_factory.mktemp("crowd")
    r.save(out)
    return out, swarmnav.load_run(out)


def test_the_estimate_of_a_frame_is_the_exact_pair_count(crowd):
    _, r = crowd
    for f in (0, len(r.times) - 1):
        assert len(r.sight_pairs(f)) == PAIRS  # the engine's own count: nothing blocks a line
        assert cost.frame_pairs(r, f)[0] == pytest.approx(PAIRS, rel=1e-12)


def test_a_costly_picture_is_refused_before_drawing(crowd, monkeypatch):
    _, r = crowd
    monkeypatch.setattr(cost, "MAX_PICTURE_SECONDS", 0.05)
    started = time.perf_counter()
    with pytest.raises(cost.PictureTooCostly) as info:
        plot.trajectories(r)  # more than 50 robots: 2 intermediate frames
    assert time.perf_counter() - started < 5
    text = str(info.value)
    assert f"lines of sight: about {2 * PAIRS:,} in 2 frame(s) (300 robots, each seeing about 299 others; " \
           "vision_radius up to 1e+06 m)" in text
    assert text.endswith("more than the 0.05 s a picture may take; leave them out with --no-sight (sight=False)")
    with pytest.raises(cost.PictureTooCostly, match=f"about {6 * PAIRS:,} in 6 frame"):
        plot.snapshots(r, 6)
    plot.trajectories(r, sight=False)  # the way out the message names
    plot.snapshots(r, 6, sight=False)


def test_the_cli_says_it_in_one_line_and_no_sight_draws(crowd, monkeypatch, capsys):
    out, _ = crowd
    monkeypatch.setattr(cost, "MAX_PICTURE_SECONDS", 0.05)
    for argv in (["plot", str(out)], ["plot", str(out), "--snapshots", "3"], ["report", str(out)],
                 ["animate", str(out), "--quiet"]):
        assert cli.main(argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"swarmnav: error: {out}: lines of sight: about "), (argv, err)
        assert "--no-sight" in err[0]
    for argv in (["plot", str(out), "--no-sight"], ["report", str(out), "--no-sight"]):
        assert cli.main(argv) == 0, argv
    assert "Swarm curves left out" in (out / "report.html").read_text()


def test_an_animation_frame_that_alone_takes_too_long_is_refused(crowd, monkeypatch, tmp_path):
    _, r = crowd
    monkeypatch.setattr(cost, "MAX_FRAME_SECONDS", 1e-4)  # the film in all stays within 10 s
    with pytest.raises(cost.PictureTooCostly, match=r"more than the 0.0001 s a frame may take"):
        animate.animate(r, tmp_path / "a.gif", progress=False)
    assert not (tmp_path / "a.gif").exists()


def test_the_swarm_curves_keep_the_frames_they_can_afford(crowd, monkeypatch):
    _, r = crowd
    monkeypatch.setattr(cost, "MAX_PICTURE_SECONDS", 0.5)
    # 44,850 pairs x 1.5 us = 0.067 s a frame: 0.5 s affords 7 of the 11 frames, first and last kept
    keep = int(0.5 // (PAIRS * cost.SECONDS_PER_CURVE_PAIR))
    curves = insight.swarm_curves(r)
    assert len(curves["frames"]) == keep == 7
    assert curves["frames"][0] == 0 and curves["frames"][-1] == len(r.times) - 1
    assert (curves["groups"] == 1).all()  # everyone sees everyone: one group
    monkeypatch.setattr(cost, "MAX_PICTURE_SECONDS", 0.1)  # not even the first and the last frame
    with pytest.raises(cost.PictureTooCostly, match="swarm curves: about 44,850 pairs"):
        insight.swarm_curves(r)


def test_the_replay_leaves_out_what_it_could_not_keep(crowd):
    _, r = crowd
    kept = replay.replay_data(r, max_sight_pairs=10 * PAIRS)["sight"]
    assert kept["frames"] and all(len(p) == 2 * PAIRS for p in kept["pairs"])
    none = replay.replay_data(r, max_sight_pairs=PAIRS // 2)["sight"]  # one frame alone is too many
    assert none["frames"] == [] and none["left_out"] == PAIRS


def test_a_refused_picture_never_asks_the_engine_for_its_pairs(crowd, monkeypatch):
    # the engine's ray cast of every pair is the one phase Ctrl-C cannot interrupt: the refusal
    # comes from the estimate, before it
    _, r = crowd
    calls = []
    monkeypatch.setattr(type(r), "sight_pairs", lambda self, f: calls.append(f))
    monkeypatch.setattr(cost, "MAX_PICTURE_SECONDS", 0.05)
    for draw in (plot.trajectories, plot.snapshots, insight.swarm_curves):
        with pytest.raises(cost.PictureTooCostly):
            draw(r)
    assert calls == []


def test_ctrl_c_stops_a_long_picture_within_a_second(crowd):
    _, r = crowd
    # 4 x 44,850 lines across the scene: seconds of drawing
    assert cost.sight_seconds(r, [0, 3, 6, 9])[1] > 0.5
    plt = plot._pyplot()
    fig, ax = plt.subplots(figsize=(10, 6.5), dpi=110)
    plot.draw_sight(ax, r.positions[0], np.concatenate([r.sight_pairs(0)] * 4), linewidth=0.4)
    ax.set_xlim(-10, 30)
    ax.set_ylim(-10, 30)

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    # A gc callback that Python code installed (Hypothesis times the collector once it has run a
    # test in this session) swallows an exception raised while it runs ("Exception ignored in
    # gc_callback"); drawing collects often, so the interrupt would often land there.
    callbacks = gc.callbacks[:]
    gc.callbacks.clear()
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.2)
        started = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            for _ in range(50):  # far more drawing than 0.2 s, if the interrupt never came through
                fig.canvas.draw()
        assert time.perf_counter() - started < 0.2 + 1.0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        gc.callbacks[:] = callbacks
        plt.close(fig)


def test_at_the_budget_one_frames_ray_cast_takes_well_under_a_second(crowd):
    _, r = crowd
    # the most pairs a refused-at-the-limit picture would cast: MAX_PICTURE_SECONDS / SECONDS_PER_SEGMENT
    most = cost.MAX_PICTURE_SECONDS / cost.SECONDS_PER_SEGMENT
    started = time.perf_counter()
    for _ in range(5):
        r.sight_pairs(0)
    per_pair = (time.perf_counter() - started) / (5 * PAIRS)
    assert most * per_pair < 1.0, f"{most:,.0f} pairs x {per_pair * 1e9:.0f} ns"


def test_swarmnav_run_saves_the_run_and_skips_a_picture_that_would_take_too_long(tmp_path, monkeypatch, capsys):
    path = tmp_path / "crowd.yaml"
    path.write_text("name: crowd\nworld: {dt: 0.03, duration: 0.3}\nrobot: {vision_radius: 1.0e+6}\n"
                    "groups:\n  - name: g\n    count: 300\n    target: [200, 0]\n"
                    "    start: {grid: {center: [0, 0], spacing: 1.0, columns: 20}}\n")
    monkeypatch.setattr(cost, "MAX_PICTURE_SECONDS", 0.05)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("swarmnav: no picture: lines of sight: about 89,700 in 2 frame(s)")
    assert err[0].endswith(f"draw it with: swarmnav plot {out} --no-sight")
    assert swarmnav.load_run(out).metrics["steps"] == 10 and not (out / "trajectories.png").exists()
