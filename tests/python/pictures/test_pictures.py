"""Pictures of a run: Fig. 4 and snapshots, insight plots, animation, HTML replay and report.

What can be checked without eyes: files are written, images have the expected size and are
not blank, figures have the right number of panels, the HTML holds what it should. Runs are
short (10 s of simulated time) so the whole module takes a few seconds.
"""
from __future__ import annotations

import io
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.pictures import animate, insight, plot, replay, report
from swarmnav.cli import main
from support.required import missing

REPO = Path(__file__).resolve().parents[3]
SCENARIOS = REPO / "scenarios"

import matplotlib  # noqa: E402
from PIL import Image  # noqa: E402

matplotlib.use("Agg")


def _run(name: str, duration: float, introspection: bool):
    s = swarmnav.load_scenario(SCENARIOS / f"{name}.yaml", overrides=[f"world.duration={duration}"])
    return swarmnav.run(s, introspection=introspection, progress=False, threads=1)


@pytest.fixture(scope="module")
def intro_run():
    """open-field for 10 s with introspection (9 robots, no obstacles)."""
    return _run("open-field", 10, True)


@pytest.fixture(scope="module")
def wall_run():
    """paper-wall for 10 s without introspection (robots reach the wall)."""
    return _run("paper-wall", 10, False)


@pytest.fixture(scope="module")
def run_dirs(tmp_path_factory, intro_run, wall_run):
    base = tmp_path_factory.mktemp("runs")
    return {"intro": intro_run.save(base / "intro"), "wall": wall_run.save(base / "wall")}


def _png_stats(path_or_bytes):
    data = path_or_bytes if isinstance(path_or_bytes, bytes) else Path(path_or_bytes).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    img = Image.open(io.BytesIO(data)).convert("RGB")
    a = np.asarray(img)
    non_white = float((a.min(axis=2) < 235).mean())
    colours = len(np.unique(a.reshape(-1, 3)[::7], axis=0))
    return img.size, non_white, colours


def _gif_frames(path) -> int:
    with Image.open(path) as img:
        assert img.format == "GIF"
        return img.n_frames


def _assert_picture(path_or_bytes, min_size=(400, 250)):
    (w, h), non_white, colours = _png_stats(path_or_bytes)
    assert w >= min_size[0] and h >= min_size[1], (w, h)
    assert non_white > 0.02, f"almost blank ({non_white:.1%} drawn)"
    assert colours > 20, f"only {colours} colours"


# --- colours and geometry helpers ---------------------------------------------------------


def test_robot_colours_separate_a_dozen_robots_and_avoid_grey():
    from matplotlib.colors import to_rgb

    cols = [to_rgb(c) for c in plot.robot_colours(15)]
    assert len(set(cols)) == 15
    for r, g, b in cols[:14]:  # index 14 is black, which is no obstacle grey either
        assert max(r, g, b) - min(r, g, b) > 0.15, "a grey robot would look like an obstacle"
    rgb = np.array(cols[:12])
    gaps = np.linalg.norm(rgb[:, None] - rgb[None], axis=-1) + np.eye(12) * 9
    assert gaps.min() > 0.2
    assert len(set(plot.robot_colours(40))) == 40


def test_snapshot_frames_spread_over_the_run(intro_run):
    last = intro_run.positions.shape[0] - 1
    inner = plot.snapshot_frames(intro_run, 4)
    assert len(inner) == 4 and 0 < inner[0] < inner[-1] < last
    ends = plot.snapshot_frames(intro_run, 5, include_ends=True)
    assert ends[0] == 0 and ends[-1] == last


def test_scene_limits_hold_paths_and_target(wall_run):
    (x0, x1), (y0, y1) = plot.scene_limits(wall_run)
    pts = wall_run.positions.reshape(-1, 2)
    assert x0 < pts[:, 0].min() and x1 > 35 + 2  # the target (35, 0) and its goal circle
    assert y0 < pts[:, 1].min() and y1 > pts[:, 1].max()


# --- Fig. 4 and snapshots -----------------------------------------------------------------


def test_trajectories_draws_fig4_on_equal_axes(wall_run):
    from matplotlib.collections import EllipseCollection, LineCollection, PathCollection

    ax = plot.trajectories(wall_run)
    try:
        assert ax.get_aspect() == 1.0
        assert "paper-wall" in ax.get_title() and "arrived" in ax.get_title()
        assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
        sight = [c for c in ax.collections if isinstance(c, LineCollection)]
        assert len(sight) == 4 and sum(len(c.get_segments()) for c in sight) > 0  # 4 moments, lines of sight
        disks = [c for c in ax.collections if isinstance(c, EllipseCollection)]
        assert len(disks) == 2  # start and end, at the true robot radius
        moments = [c for c in ax.collections if isinstance(c, PathCollection)]
        assert len(moments) == 4 and all(len(c.get_offsets()) == 9 for c in moments)  # one marker shape each
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert sum(t.startswith("at t = ") for t in labels) == 4
        assert len(ax.lines) >= wall_run.positions.shape[1]  # one path per robot
        assert ax.get_legend() is not None
    finally:
        plot._pyplot().close(ax.figure)


def test_trajectories_composes_into_a_given_axes(intro_run, wall_run):
    plt = plot._pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), layout="constrained")
    assert plot.trajectories(intro_run, axes[0], snapshots=2, legend=False) is axes[0]
    assert plot.trajectories(wall_run, ax=axes[1], title="mine") is axes[1]
    assert axes[1].get_title() == "mine"
    _assert_picture(plot.figure_png(fig))


def test_save_trajectories_writes_a_png(tmp_path, wall_run):
    out = tmp_path / "fig4.png"
    plot.save_trajectories(wall_run, out)
    _assert_picture(out, (700, 300))
    assert not list(tmp_path.glob(".*.tmp"))  # atomic: no temporary file left behind


def test_collisions_are_marked(tmp_path, wall_run):
    import dataclasses

    fake = dataclasses.replace(wall_run, collisions=np.array([[100, 0, 0, 1], [200, 1, 2, 0]], np.int64))
    ax = plot.trajectories(fake)
    try:
        crosses = [ln for ln in ax.lines if ln.get_marker() == "x"]
        assert len(crosses) == 1 and len(crosses[0].get_xdata()) == 2
        assert any("collision (2)" in t.get_text() for t in ax.get_legend().get_texts())
    finally:
        plot._pyplot().close(ax.figure)


@pytest.mark.parametrize("count", [1, 3, 6])
def test_snapshots_have_one_panel_per_moment(wall_run, count):
    fig = plot.snapshots(wall_run, count)
    panels = [ax for ax in fig.axes if ax.axison]
    assert len(panels) == count
    first = "(a) t = 0.0 s" if count > 1 else f"(a) t = {wall_run.times[-1]:.1f} s"  # one panel: the end
    assert panels[0].get_title().startswith(first)
    assert all(ax.get_aspect() == 1.0 for ax in panels)
    _assert_picture(plot.figure_png(fig))


def test_snapshots_rejects_zero_panels(wall_run):
    with pytest.raises(ValueError):
        plot.snapshots(wall_run, 0)


# --- insight ------------------------------------------------------------------------------


def test_connected_groups_counts_components():
    assert insight.connected_groups(np.zeros((0, 2), int), 4) == 4
    assert insight.connected_groups(np.array([[0, 1], [2, 3]]), 4) == 2
    assert insight.connected_groups(np.array([[0, 1], [1, 2], [2, 3]]), 5) == 2


def test_contributions_add_up_to_the_applied_force(intro_run):
    c = insight.contributions(intro_run)
    np.testing.assert_allclose(c.sum(axis=2), intro_run.introspection["force"], atol=1e-3)


def test_swarm_curves(wall_run):
    c = insight.swarm_curves(wall_run, max_frames=50)
    k = len(c["time"])
    assert 2 <= k <= 52 and c["frames"][-1] == wall_run.positions.shape[0] - 1
    assert all(len(c[key]) == k for key in ("arrived", "robot_clearance", "obstacle_clearance", "groups"))
    assert np.all(np.diff(c["arrived"]) >= 0)
    assert c["groups"][0] == 1  # the 3x3 grid at spacing 2 sees itself as one group
    assert np.all(c["groups"] >= 1)
    # The recorded minimum is never larger than any sampled gap.
    assert np.nanmin(c["robot_clearance"]) >= wall_run.metrics["min_clearance"]["robot_robot"] - 1e-3
    assert np.nanmin(c["obstacle_clearance"]) >= wall_run.metrics["min_clearance"]["robot_obstacle"] - 1e-3


def test_insight_figure_with_and_without_introspection(tmp_path, intro_run, wall_run):
    fig = insight.insight_figure(intro_run)
    assert len(fig.axes) == 6
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "free" in labels or "arrived" in labels or len(labels) >= 2
    save = tmp_path / "insight.png"
    plot.save_figure(fig, save)
    _assert_picture(save, (800, 800))
    fig = insight.insight_figure(wall_run)
    assert len(fig.axes) == 3 and "--introspection" in fig._suptitle.get_text()
    plot._pyplot().close(fig)


def test_introspection_plots_say_how_to_record(wall_run):
    with pytest.raises(insight.NoIntrospection, match="--introspection"):
        insight.event_timeline(wall_run)


# --- animation ----------------------------------------------------------------------------


class _Times:
    def __init__(self, seconds, dt=0.03):
        self.times = np.arange(0, seconds + 1e-9, dt)


def test_frame_plan_subsamples_long_runs():
    frames, speed = animate.frame_plan(_Times(120), fps=15)
    assert len(frames) <= 15 * 20 + 2 and speed == pytest.approx(6.0)
    assert frames[0] == 0 and frames[-1] == len(_Times(120).times) - 1
    assert np.all(np.diff(frames) > 0)
    frames, speed = animate.frame_plan(_Times(10), fps=10)
    assert speed == 1.0 and len(frames) == 101
    frames, _ = animate.frame_plan(_Times(10), fps=10, max_frames=5)
    assert len(frames) == 5
    with pytest.raises(animate.AnimationError):
        animate.frame_plan(_Times(1), fps=0)


def test_animate_gif(tmp_path, wall_run):
    out = animate.animate(wall_run, tmp_path / "a.gif", max_frames=6, progress=False, vision=True)
    with Image.open(out) as img:
        assert img.format == "GIF" and img.n_frames == 6
        assert img.size[0] >= 500
        img.seek(0)
        first = np.asarray(img.convert("RGB")).copy()
        img.seek(5)
        last = np.asarray(img.convert("RGB"))
    assert (first != last).any(axis=2).mean() > 0.001, "the robots should move"
    assert (first.min(axis=2) < 235).mean() > 0.02


def test_animate_forces_need_introspection(tmp_path, wall_run, intro_run):
    with pytest.raises(animate.AnimationError, match="--introspection"):
        animate.animate(wall_run, tmp_path / "f.gif", forces=True, max_frames=2, progress=False)
    out = animate.animate(intro_run, tmp_path / "f.gif", forces=True, trail=0, max_frames=3, progress=False)
    assert _gif_frames(out) == 3


def test_animate_mp4(tmp_path, wall_run):
    if animate.ffmpeg_executable() is None:
        missing("ffmpeg", "no ffmpeg (apt-get install ffmpeg)")
    out = animate.animate(wall_run, tmp_path / "a.mp4", max_frames=8, progress=False)
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 2000
    assert not list(tmp_path.glob(".*"))


def test_mp4_without_ffmpeg_says_what_to_install(tmp_path, wall_run, monkeypatch):
    monkeypatch.setattr(animate, "ffmpeg_executable", lambda: None)
    with pytest.raises(animate.AnimationError, match="ffmpeg"):
        animate.animate(wall_run, tmp_path / "a.mp4", max_frames=2, progress=False)
    assert not (tmp_path / "a.mp4").exists()


def test_format_for():
    assert animate.format_for("x.mp4") == "mp4" and animate.format_for("x.gif") == "gif"
    assert animate.format_for("x") == "gif" and animate.format_for("x.gif", "mp4") == "mp4"
    with pytest.raises(animate.AnimationError):
        animate.format_for("x", "avi")


# --- replay -------------------------------------------------------------------------------


def _embedded(page: str) -> dict:
    m = re.search(r'<script type="application/json" id="swarmnav-data">(.*?)</script>', page, re.S)
    assert m, "no embedded data"
    return json.loads(m.group(1))


def test_replay_is_one_self_contained_file(tmp_path, intro_run):
    out = replay.write_replay(intro_run, tmp_path / "r.html")
    page = out.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page), "must not load anything from the network"
    assert "<canvas" in page and "__SWARMNAV" not in page
    d = _embedded(page)
    n, frames = intro_run.positions.shape[1], intro_run.positions.shape[0]
    assert d["n"] == n and d["frames"] == frames and d["frame_stride"] == 1
    pos = np.array(d["pos"]).reshape(frames, n, 2) / 100
    np.testing.assert_allclose(pos, intro_run.positions, atol=0.0051)  # rounded to cm
    assert d["intro"]["event_names"] == [str(x) for x in intro_run.introspection["event_names"]]
    assert len(d["intro"]["weights"]) == frames * n * 4
    assert d["sight"]["frames"] == list(range(frames)) and d["sight"]["every"] == 1
    m = intro_run.metrics  # only what the page shows, as numbers: never text from the file
    assert d["metrics"] == {"arrived": m["arrived"], "robots": m["robots"], "success": m["success"],
                            "collisions": m["collisions"], "sim_time": m["sim_time"]}
    for control in ("play", "scrub", "speed", "show-sight", "show-vision", "show-forces", "fit"):
        assert f'id="{control}"' in page


def test_replay_without_introspection_says_how_to_record(wall_run):
    page = replay.replay_html(wall_run)
    assert _embedded(page)["intro"] is None
    assert "swarmnav run SCENARIO --out DIR --introspection" in page


def test_replay_thins_big_runs(wall_run):
    d = replay.replay_data(wall_run, max_robot_frames=900, max_intro_robot_frames=100, max_sight_robot_frames=90)
    n, frames = wall_run.positions.shape[1], wall_run.positions.shape[0]
    assert d["frame_stride"] > 1 and d["frames"] * n <= 900 + n
    assert d["times"][-1] == pytest.approx(float(wall_run.times[-1]), abs=1e-3)  # the end is kept
    assert len(d["pos"]) == d["frames"] * n * 2
    assert len(d["sight"]["frames"]) <= 90 // n + 1 and d["sight"]["every"] > 1
    assert d["sight"]["frames"][-1] + d["sight"]["every"] >= d["frames"]  # spread over the whole run
    dense = replay.replay_data(wall_run, max_sight_pairs=50)
    total = sum(len(p) // 2 for p in replay.replay_data(wall_run)["sight"]["pairs"])
    thin = -(-total // 50)
    assert dense["sight"]["every"] == thin and len(dense["sight"]["frames"]) == -(-frames // thin)


def test_replay_escapes_script_breakers(wall_run):
    import dataclasses

    metrics = dict(wall_run.metrics, scenario="</script><b>x", arrived="</script><b>x")
    page = replay.replay_html(dataclasses.replace(wall_run, metrics=metrics))
    assert page.count("</script>") == 2  # the data block's and the code's, nothing injected
    assert "scenario" not in _embedded(page)["metrics"]  # text of metrics.json never reaches the page
    assert _embedded(page)["metrics"]["arrived"] is None  # a count that is not a number is dropped


def test_replay_template_is_package_data():
    assert "__SWARMNAV_DATA__" in replay.template_text()
    conf = (REPO / "pyproject.toml").read_text()
    assert re.search(r'wheel\.packages\s*=\s*\[\s*"python/swarmnav"', conf)  # copies templates/ too


# --- report -------------------------------------------------------------------------------


def test_report_with_introspection(tmp_path, intro_run):
    out = report.write_report(intro_run, tmp_path / "report.html", snapshots=2)
    page = out.read_text(encoding="utf-8")
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    assert len(images) == 5  # Fig. 4, snapshots, events, forces, swarm curves
    import base64

    for data in images:
        _assert_picture(base64.b64decode(data), (300, 150))
    m = intro_run.metrics
    assert f"{m['arrived']} / {m['robots']}" in page and "time to goal, max" in page
    assert "open-field" in page


def test_report_without_introspection_links_what_is_beside_it(tmp_path, wall_run):
    (tmp_path / "replay.html").write_text("x")
    page = report.write_report(wall_run, tmp_path / "report.html", snapshots=1).read_text(encoding="utf-8")
    assert len(re.findall(r"data:image/png;base64,", page)) == 3
    assert "--introspection" in page
    assert "href='replay.html'" in page


# --- command line -------------------------------------------------------------------------


def test_run_writes_the_fig4_picture(tmp_path):
    out = tmp_path / "run"
    rc = main(["run", str(SCENARIOS / "open-field.yaml"), "--out", str(out), "--quiet", "--set", "world.duration=4"])
    assert rc == 0
    _assert_picture(out / "trajectories.png", (700, 300))


def test_cli_plot_animate_replay_report(tmp_path, run_dirs, capsys):
    d = run_dirs["intro"]
    assert main(["plot", str(d), "--out", str(tmp_path / "p.png")]) == 0
    _assert_picture(tmp_path / "p.png")
    assert main(["plot", str(d), "--snapshots", "3", "--out", str(tmp_path / "s.png")]) == 0
    _assert_picture(tmp_path / "s.png")
    assert main(["animate", str(d), "--max-frames", "3", "--fps", "5", "--trail", "2", "--forces", "--vision",
                 "--quiet", "--out", str(tmp_path / "a.gif")]) == 0
    assert _gif_frames(tmp_path / "a.gif") == 3
    assert main(["replay", str(d), "--out", str(tmp_path / "r.html")]) == 0
    assert main(["report", str(d), "--snapshots", "2", "--out", str(tmp_path / "rep.html")]) == 0
    out = capsys.readouterr().out
    assert out.count("wrote ") == 5


def test_cli_default_outputs_go_into_the_run_dir(tmp_path, run_dirs):
    d = Path(shutil.copytree(run_dirs["wall"], tmp_path / "wall"))
    assert main(["plot", str(d), "--snapshots", "2"]) == 0
    assert (d / "snapshots.png").is_file()
    assert main(["replay", str(d)]) == 0
    assert (d / "replay.html").is_file()
    assert main(["report", str(d), "--snapshots", "2"]) == 0
    assert "href='replay.html'" in (d / "report.html").read_text()


@pytest.mark.parametrize("argv, message", [
    (["plot", "{missing}"], "no such run directory"),
    (["animate", "{missing}"], "no such run directory"),
    (["replay", "{empty}"], "not a swarmnav run directory"),
    (["report", "{file}"], "not a directory"),
    (["plot", "{wall}", "--snapshots", "0"], "--snapshots"),
    (["animate", "{wall}", "--fps", "0"], "--fps"),
    (["animate", "{wall}", "--forces"], "--introspection"),
    (["animate", "{wall}", "--format", "gif", "--out", "{tmp}/x.mp4"], ".gif"),
])
def test_cli_bad_input_is_one_line_exit_2(tmp_path, run_dirs, capsys, argv, message):
    (tmp_path / "empty").mkdir()
    (tmp_path / "file").write_text("")
    subs = {"missing": str(tmp_path / "nope"), "empty": str(tmp_path / "empty"), "file": str(tmp_path / "file"),
            "wall": str(run_dirs["wall"]), "tmp": str(tmp_path)}
    rc = main([a.format(**subs) for a in argv])
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err and err.startswith("swarmnav: error:")
    assert len(err.strip().splitlines()) == 1, err


def test_cli_corrupt_run_dir(tmp_path, run_dirs, capsys):
    d = Path(shutil.copytree(run_dirs["wall"], tmp_path / "bad"))
    (d / "trajectory.npz").write_bytes(b"not a zip")
    assert main(["plot", str(d)]) == 2
    err = capsys.readouterr().err
    assert "not a readable swarmnav run directory" in err and len(err.strip().splitlines()) == 1
