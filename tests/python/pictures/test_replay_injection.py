"""Hostile run folders and the HTML pages made from them, in a real headless Chromium.

Run folders are shared between people: any text in them (the scenario's name, description and
group names, the event names of introspection.npz, text in metrics.json) may hold markup. The
replay must show it as text, never run it; metrics.json values of the wrong type are refused
when the run is loaded. Each page is opened in the browser and checked for side effects of
scripts (a global flag, an injected element), for the text shown literally, and for errors.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.pictures import replay, report
from swarmnav.run_folder import RunFolderError

from pictures.test_replay_browser import Page, browser  # noqa: F401  (the browser fixture)

pytestmark = pytest.mark.browser

REPO = Path(__file__).resolve().parents[3]
PAYLOADS = [
    '<img src=x onerror="window.__pwned=1">',
    "<script>window.__pwned=1</script>",
    '"><svg onload="window.__pwned=1"><b id="injected">x</b>',
    "</script><script>window.__pwned=1</script><!--",
    "<iframe srcdoc=\"<script>parent.__pwned=1</script>\"></iframe>",
]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    s = swarmnav.load_scenario(REPO / "scenarios" / "paper-wall.yaml", overrides=["world.duration=6"])
    d = tmp_path_factory.mktemp("hostile") / "run"
    swarmnav.run(s, introspection=True, progress=False, threads=1).save(d)
    return d


def _copy(run_dir, tmp_path) -> Path:
    d = tmp_path / "copy"
    shutil.copytree(run_dir, d)
    return d


def _edit_json(path: Path, fn) -> None:
    doc = json.loads(path.read_text())
    fn(doc)
    path.write_text(json.dumps(doc))


def _open_clean(browser, html_path: Path, texts: list[str]):  # noqa: F811
    p = Page(browser, html_path)
    try:
        p.js("swarmnavReplay.select(0)")
        p.page.mouse.move(5, 5)
        assert p.js("window.__pwned === undefined"), "a script from the run folder ran"
        assert p.js("document.getElementById('injected') === null")
        assert p.js("document.querySelectorAll('img, svg, iframe, script:not([id]) ~ script').length") == 0
        body = p.js("document.body.textContent")
        for t in texts:
            assert t in body, f"{t!r} is not shown as text"
        assert p.errors == []
    finally:
        p.close()


@pytest.mark.parametrize("payload", PAYLOADS)
def test_markup_in_names_and_descriptions_is_shown_as_text(browser, run_dir, tmp_path, payload):  # noqa: F811
    d = _copy(run_dir, tmp_path)

    def hostile(doc):
        doc["name"] = "wall " + payload
        doc["description"] = "about " + payload

    _edit_json(d / "scenario.json", hostile)
    _edit_json(d / "metrics.json", lambda m: m.update(scenario=payload, controller=payload))
    out = replay.write_replay(swarmnav.load_run(d), tmp_path / "replay.html")
    _open_clean(browser, out, ["about " + payload])
    assert ("wall " + payload) in Page(browser, out).page.title()


@pytest.mark.parametrize("payload", PAYLOADS[:3])
def test_markup_in_event_names_is_shown_as_text(browser, run_dir, tmp_path, payload):  # noqa: F811
    d = _copy(run_dir, tmp_path)
    with np.load(d / "introspection.npz") as z:
        arrays = {k: z[k] for k in z.files}
    names = arrays["event_names"].astype(object)
    names[0] = payload
    arrays["event_names"] = np.array([str(n) for n in names])
    np.savez(d / "introspection.npz", **arrays)
    result = swarmnav.load_run(d)
    out = replay.write_replay(result, tmp_path / "replay.html")
    _open_clean(browser, out, ["event: " + payload.replace("_", " ")])


@pytest.mark.parametrize("key,value", [
    ("arrived", '<img src=x onerror="window.__pwned=1">'),
    ("robots", "<script>window.__pwned=1</script>"),
    ("success", "<b>yes</b>"),
    ("sim_time", {"<script>": 1}),
    ("collisions", {"robot_robot": "<svg onload=window.__pwned=1>", "robot_obstacle": 0}),
    ("steps", -1),
    ("arrived", 1.5),
    ("groups", [{"name": "g", "robots": "<i>9</i>", "arrived": 0}]),
])
def test_metrics_of_the_wrong_type_are_refused_when_the_run_is_loaded(run_dir, tmp_path, key, value):
    d = _copy(run_dir, tmp_path)
    _edit_json(d / "metrics.json", lambda m: m.update({key: value}))
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(d)
    text = str(info.value)
    assert text.startswith(str(d / "metrics.json")) and key in text and "\n" not in text
    assert "<script>" not in text or len(text) < 200


def test_a_result_made_in_python_with_markup_in_its_metrics_renders_inert(browser, run_dir, tmp_path):  # noqa: F811
    result = swarmnav.load_run(run_dir)
    result.metrics = dict(result.metrics, arrived=PAYLOADS[0], robots=PAYLOADS[1],
                          collisions={"robot_robot": PAYLOADS[2], "robot_obstacle": 0})
    out = replay.write_replay(result, tmp_path / "replay.html")
    assert "onerror" not in out.read_text().split('id="swarmnav-data">')[1].split("</script>")[0]
    _open_clean(browser, out, ["?/? arrived"])


def test_report_page_escapes_group_entries(run_dir, tmp_path):
    d = _copy(run_dir, tmp_path)
    result = swarmnav.load_run(d)
    result.metrics = dict(result.metrics, groups=[{"name": PAYLOADS[0], "robots": PAYLOADS[1], "arrived": 0},
                                                   {"name": "b", "robots": 1, "arrived": 1}])
    page = report.report_html(result)
    assert PAYLOADS[0] not in page and PAYLOADS[1] not in page
    assert "&lt;img src=x" in page
