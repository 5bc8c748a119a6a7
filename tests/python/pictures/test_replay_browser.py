"""The HTML replay in a real headless Chromium (Debian's ``chromium``, driven by Playwright).

Skipped when Playwright or Chromium is missing, unless SWARMNAV_REQUIRE_BROWSER=1 (CI sets
it after .ci/browser-deps.sh installed both), where a missing browser fails instead
(support/required.py).
"""
from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.pictures import replay
from support.required import missing

pytestmark = pytest.mark.browser

REPO = Path(__file__).resolve().parents[3]
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def _missing(reason: str):
    missing("browser", reason)


def _chromium() -> str:
    for candidate in (os.environ.get("SWARMNAV_CHROMIUM"), "chromium", "chromium-browser", "google-chrome"):
        if candidate:
            found = shutil.which(candidate)
            if found:
                return found
    _missing("no Chromium found (apt-get install chromium, or set SWARMNAV_CHROMIUM)")


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("Playwright for Python is not installed (pip install playwright)")
    executable = _chromium()
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


def _result(introspection: bool):
    s = swarmnav.load_scenario(REPO / "scenarios" / "paper-wall.yaml", overrides=["world.duration=12"])
    return swarmnav.run(s, introspection=introspection, progress=False, threads=1)


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    d = tmp_path_factory.mktemp("replay")
    return {"intro": replay.write_replay(_result(True), d / "intro.html"),
            "plain": replay.write_replay(_result(False), d / "plain.html")}


class Page:
    """A loaded replay page that records console errors, page errors and network requests."""

    def __init__(self, browser, path: Path):
        self.page = browser.new_page(viewport={"width": 1280, "height": 800})
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.errors.append(f"console.{m.type}: {m.text}")
                     if m.type in ("error", "warning") else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto(path.resolve().as_uri())
        self.page.wait_for_function("window.swarmnavReplay !== undefined")

    def js(self, expr: str):
        return self.page.evaluate(expr)

    def canvas_png(self) -> np.ndarray:
        from PIL import Image

        with Image.open(io.BytesIO(self.page.locator("#view").screenshot())) as img:
            return np.asarray(img.convert("RGB"))

    def close(self):
        self.page.close()


@pytest.fixture
def page(browser, pages):
    p = Page(browser, pages["intro"])
    yield p
    p.close()


def test_loads_without_errors_or_network(page):
    assert page.errors == []
    assert all(u.startswith(("file:", "data:", "about:")) for u in page.requests), page.requests
    assert page.js("swarmnavReplay.data.n") == 9
    assert "paper-wall" in page.page.title()


def test_screenshot_is_not_blank(page):
    img = page.canvas_png()
    assert img.shape[0] > 300 and img.shape[1] > 500
    drawn = (img.min(axis=2) < 230).mean()
    assert drawn > 0.01, f"canvas almost blank ({drawn:.2%})"
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20


def test_scrubbing_moves_the_robots(page):
    before = page.js("swarmnavReplay.robotScreen(0)")
    img0 = page.canvas_png()
    last = page.js("swarmnavReplay.data.frames - 1")
    page.page.locator("#scrub").fill(str(last))
    assert page.js("swarmnavReplay.state.frame") == last
    after = page.js("swarmnavReplay.robotScreen(0)")
    assert np.hypot(after[0] - before[0], after[1] - before[1]) > 20, (before, after)
    assert (page.canvas_png() != img0).any(axis=2).mean() > 0.005
    assert page.page.locator("#clock").inner_text().startswith("t = 12.00 s")
    assert page.errors == []


def test_play_advances_and_pause_stops(page):
    page.page.locator("#speed").select_option("4")
    page.page.locator("#play").click()
    page.page.wait_for_timeout(500)
    page.page.locator("#play").click()
    frame = page.js("swarmnavReplay.state.frame")
    assert frame > 0
    page.page.wait_for_timeout(200)
    assert page.js("swarmnavReplay.state.frame") == frame
    assert page.errors == []


def test_hover_and_click_show_event_weights_and_forces(page):
    page.page.locator("#scrub").fill("200")
    x, y = page.js("swarmnavReplay.robotScreen(4)")
    box = page.page.locator("#view").bounding_box()
    page.page.mouse.move(box["x"] + x, box["y"] + y)
    tip = page.page.locator("#tooltip")
    assert tip.is_visible() and "robot 4" in tip.inner_text() and "α" in tip.inner_text()
    page.page.mouse.click(box["x"] + x, box["y"] + y)
    page.page.mouse.move(box["x"] + 5, box["y"] + 5)  # selection stays after the mouse leaves
    info = page.page.locator("#info").inner_text()
    assert "robot 4" in info and "event:" in info
    for text in ("α =", "β =", "γ =", "δ =", "target", "group", "obstacle", "damping", "total u"):
        assert text in info, text
    assert page.page.locator("#event-chip").inner_text() in {
        n.replace("_", " ") for n in page.js("swarmnavReplay.data.intro.event_names")}
    assert page.errors == []


def test_toggles_zoom_and_pan_redraw(page):
    img0 = page.canvas_png()
    for toggle in ("#show-forces", "#show-vision", "#show-labels", "#show-events"):
        page.page.locator(toggle).check()
    img1 = page.canvas_png()
    assert (img1 != img0).any(axis=2).mean() > 0.002
    scale = page.js("swarmnavReplay.state.view.scale")
    box = page.page.locator("#view").bounding_box()
    page.page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.page.mouse.wheel(0, -400)
    page.page.wait_for_timeout(100)
    assert page.js("swarmnavReplay.state.view.scale") > scale * 1.3
    cx = page.js("swarmnavReplay.state.view.cx")
    page.page.mouse.down()
    page.page.mouse.move(box["x"] + box["width"] / 2 + 120, box["y"] + box["height"] / 2, steps=5)
    page.page.mouse.up()
    assert page.js("swarmnavReplay.state.view.cx") < cx  # dragging right moves the view left
    page.page.keyboard.press("f")
    assert page.js("swarmnavReplay.state.view.scale") == pytest.approx(scale, rel=1e-6)
    assert page.errors == []


def test_without_introspection_says_how_to_record(browser, pages):
    p = Page(browser, pages["plain"])
    try:
        assert p.errors == []
        assert p.page.locator("#show-forces").is_disabled()
        p.js("swarmnavReplay.select(0)")
        info = p.page.locator("#info").inner_text()
        assert "not recorded" in info and "--introspection" in info
        assert p.errors == []
    finally:
        p.close()
