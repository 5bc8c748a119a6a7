"""Unicycle runs show each robot's heading in every picture: the still plots, the animation
and the HTML replay (the replay also in the real browser). The expected segments come from
the recorded headings and positions, not from the drawing code."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.pictures import animate, replay

from pictures.test_replay_browser import Page, browser  # noqa: F401  (the browser fixture)

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

SCENARIOS = Path(__file__).resolve().parents[3] / "scenarios"


@pytest.fixture(scope="module")
def unicycle_run():
    s = swarmnav.load_scenario(SCENARIOS / "paper-wall.yaml", ["robot.kinematics=unicycle", "world.duration=8"])
    return swarmnav.run(s, threads=1, progress=False)


@pytest.fixture(scope="module")
def holonomic_run():
    s = swarmnav.load_scenario(SCENARIOS / "paper-wall.yaml", ["world.duration=2"])
    return swarmnav.run(s, threads=1, progress=False)


def _directions(segments: np.ndarray) -> np.ndarray:
    d = segments[:, 1] - segments[:, 0]
    return np.arctan2(d[:, 1], d[:, 0])


def _same_angle(a, b, tol=1e-9) -> bool:
    return bool(np.all(np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))) < tol))


@pytest.mark.parametrize("frame", [0, 57, -1])
def test_animation_frames_carry_one_tick_per_robot_along_its_heading(unicycle_run, frame):
    scene = animate._Scene(unicycle_run, trail=2.0, vision=False, forces=False, sight=False, dpi=60, width=6)
    try:
        f = frame % len(unicycle_run.times)
        scene.update(f, 1.0)
        seg = np.asarray(scene.headings.get_segments())
        assert seg.shape == (unicycle_run.positions.shape[1], 2, 2)
        assert np.allclose(seg[:, 0], unicycle_run.positions[f])
        assert _same_angle(_directions(seg), unicycle_run.headings[f])
        # The tick reaches past the drawn disk (at least 1.4 radii), so it shows on it.
        length = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
        assert np.all(length >= 1.4 * np.asarray(unicycle_run.robots.radius) - 1e-12)
        assert scene.rgb().shape[2] == 3
    finally:
        scene.close()


def test_holonomic_animation_has_no_ticks(holonomic_run):
    scene = animate._Scene(holonomic_run, trail=2.0, vision=False, forces=False, sight=False, dpi=60, width=6)
    try:
        assert scene.headings is None
    finally:
        scene.close()


def test_replay_data_holds_the_headings_in_milliradians(unicycle_run, holonomic_run):
    data = replay.replay_data(unicycle_run, max_robot_frames=9 * 40)  # thinned: every few frames
    n, frames = data["n"], data["frames"]
    assert data["frame_stride"] > 1
    kept = np.r_[np.arange(0, len(unicycle_run.times), data["frame_stride"]), len(unicycle_run.times) - 1]
    kept = np.unique(kept)
    assert len(kept) == frames
    h = np.asarray(data["heading"], float).reshape(frames, n) / 1000
    assert np.all(np.abs(h) <= np.pi + 1e-3)
    assert _same_angle(h, unicycle_run.headings[kept], tol=6e-4)  # half a milliradian of rounding
    assert replay.replay_data(holonomic_run)["heading"] is None


@pytest.mark.browser
def test_the_replay_page_draws_the_tick_in_the_browser(tmp_path, browser, unicycle_run):  # noqa: F811
    page = Page(browser, replay.write_replay(unicycle_run, tmp_path / "unicycle.html"))
    try:
        assert page.errors == []
        last = page.js("swarmnavReplay.data.frames - 1")
        page.page.locator("#scrub").fill(str(last))
        # Zoom onto robot 0 so its disk is 40 px across: the tick then ends 8 px past the rim.
        x, y = unicycle_run.positions[-1, 0]
        page.js(f"(() => {{ const v = swarmnavReplay.state.view; v.cx = {x}; v.cy = {y}; v.scale = 80;"
                " swarmnavReplay.select(-1); })()")
        sx, sy = page.js("swarmnavReplay.robotScreen(0)")
        img = page.canvas_png().astype(int)
        h = float(unicycle_run.headings[-1, 0])
        reach = 0.25 * 80 * 1.2  # between the rim (1.0 r) and the tick's end (1.4 r)

        def darkest(sign: float) -> int:
            cx, cy = int(round(sx + sign * reach * np.cos(h))), int(round(sy - sign * reach * np.sin(h)))
            return int(img[cy - 1:cy + 2, cx - 1:cx + 2].max(axis=2).min())

        assert darkest(+1) < 90, "no dark tick along the heading"
        assert darkest(-1) > 90, "the opposite side is dark too: the tick is not what was drawn"
        assert page.errors == []
    finally:
        page.close()
