"""Fuzzed scenario loader (issue 7).

Hypothesis writes scenario *files*, valid ones and mangled ones (keys dropped or invented,
values replaced by junk of every type, NaN and infinities, shapes far from the origin,
YAML text cut, spliced and garbled), and feeds them to ``load_scenario``. Only two outcomes
are allowed:

- a clean ``ScenarioError`` (a ``ValueError``) whose message starts with the file and names
  a key path, or
- a scenario that builds and runs a few steps with every position and velocity finite.

Anything else fails: another exception type, a Box2D abort (each run happens in a forked
child process, so an abort is reported with the document instead of killing the session),
a non-finite state, or the NaN guard firing on a document the loader accepted.

Profiles (docs/robustness.md, ``support.fuzzing``):

- normal test run (``swarmnav-fuzz``): 200 mangled documents, 100 valid ones, 60 overrides;
- long job (``swarmnav-fuzz-long``): ``SWARMNAV_FUZZ=long python -m pytest
  tests/python/scenario/test_fuzz_loader.py`` runs 10,000 mangled documents, 5,000 valid ones and 3,000
  overrides; ``SWARMNAV_FUZZ_EXAMPLES=N`` sets the mangled count (the others scale with it).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from support.fuzzing import COMMON as _COMMON
from support.fuzzing import PROFILE, YAML_SPLICES, garble, key_paths, mangle, share
from swarmnav import _core
from swarmnav.engine import build_world
from swarmnav.scenario import ScenarioError, load_scenario

#: Steps run per accepted document (all of them when the scenario is shorter).
STEPS = 40

# --- valid documents ---------------------------------------------------------------------------

#: Every controller kind's parameter table (target_only has none).
PARAMETERS = {kind: [p for p in _core.controller_parameters(kind) if p["name"] != "kind"]
              for kind in _core.controller_kinds()}


def floats(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def points(lo=-40.0, hi=40.0):
    return st.tuples(floats(lo, hi), floats(lo, hi)).map(list)


#: Shapes are usually near the origin, sometimes far out where float32 is coarse.
FAR = st.sampled_from([0.0] * 6 + [1.0e4, 1.0e5, 5.0e5, 9.99e5, -9.99e5])


@st.composite
def convex_polygon(draw):
    n = draw(st.integers(3, 8))
    radius = draw(floats(0.05, 4.0))
    cx, cy = draw(points(5, 40))
    shift = draw(FAR)
    # n distinct angles at least 2 degrees apart give a strictly convex polygon on a circle.
    steps = draw(st.lists(floats(2.0, 80.0), min_size=n, max_size=n))
    total = sum(steps)
    angles = np.cumsum(steps) * (360.0 / total if total > 360.0 else 1.0)
    if angles[-1] >= 358.0 or np.any(np.diff(angles) < 2.0) or n > 3 and angles[-1] < 180.0:
        angles = np.linspace(0.0, 360.0, n, endpoint=False) + draw(floats(0.0, 30.0))
    return [[round(cx + shift + radius * math.cos(math.radians(a)), 6), round(cy + radius * math.sin(math.radians(a)), 6)]
            for a in angles]  # fmt: skip


@st.composite
def obstacle(draw):
    kind = draw(st.sampled_from(["circle", "box", "polygon", "wall"]))
    shift = draw(FAR)
    if kind == "circle":
        x, y = draw(points(5, 40))
        return {"circle": {"center": [x + shift, y], "radius": draw(floats(0.01, 3.0))}}
    if kind == "box":
        x, y = draw(points(5, 40))
        return {"box": {"center": [x + shift, y], "size": [draw(floats(0.01, 5.0)), draw(floats(0.01, 5.0))],
                        "angle": draw(floats(-360.0, 360.0))}}
    if kind == "polygon":
        return {"polygon": {"points": draw(convex_polygon())}}
    pts = draw(st.lists(points(5, 40), min_size=2, max_size=5))
    return {"wall": {"points": [[x + shift, y] for x, y in pts], "thickness": draw(floats(0.005, 0.6))}}


@st.composite
def start(draw, radius: float, count: int, index: int):
    cy = 30.0 * index
    kind = draw(st.sampled_from(["grid", "positions", "random"]))
    if kind == "grid":
        s = {"grid": {"center": [draw(floats(-5, 5)), cy], "spacing": draw(floats(2 * radius, 2 * radius + 2.5)),
                      "columns": draw(st.integers(1, 5))}}
    elif kind == "positions":
        gap = draw(floats(2 * radius, 3.0))
        s = {"positions": [[-3.0 + gap * (k % 4), cy + gap * (k // 4)] for k in range(count)]}
    else:
        sep = draw(floats(2 * radius, 2 * radius + 1.0))
        s = {"random": {"center": [0.0, cy], "size": [draw(floats(2.0, 15.0)), draw(floats(2.0, 15.0))],
                        "min_separation": sep}}
    if draw(st.booleans()):
        s["jitter"] = draw(floats(0.0, 0.3))
    return s


def controller_value(p: dict):
    if p["kind"] == "bool":
        return st.booleans()
    if p["kind"] == "choice":
        return st.sampled_from(p["choices"])
    lo, hi = p["min"], p["max"]
    if p["kind"] == "int":
        return st.integers(int(max(lo, -1.0e3)), int(min(hi, 1.0e3)))
    return floats(max(lo, -1.0e3), min(hi, 1.0e3))


@st.composite
def valid_document(draw) -> dict:
    dt = draw(floats(0.005, 0.06))
    radius = draw(floats(0.05, 0.6))
    doc = {
        "name": draw(st.from_regex(r"[a-z][a-z0-9_-]{0,12}", fullmatch=True)),
        "world": {"dt": dt, "duration": draw(floats(dt, 40 * dt)), "seed": draw(st.integers(0, 2**63 - 1)),
                  "record_every": draw(st.integers(1, 7)), "line_of_sight": draw(st.booleans())},
        "robot": {"radius": radius, "max_speed": draw(floats(0.05, 0.95 * radius / dt)),
                  "vision_radius": draw(floats(0.3, 8.0)), "rays": draw(st.integers(3, 48))},
        "groups": [],
        "obstacles": draw(st.lists(obstacle(), max_size=4)),
    }  # fmt: skip
    for g in range(draw(st.integers(1, 3))):
        count = draw(st.integers(1, 8))
        group = {"name": f"g{g}", "count": count, "target": draw(points()), "goal_radius": draw(floats(0.1, 3.0)),
                 "start": draw(start(radius, count, g))}  # fmt: skip
        doc["groups"].append(group)
    if draw(st.booleans()):
        kind = draw(st.sampled_from(sorted(PARAMETERS)))
        table = PARAMETERS[kind]
        chosen = draw(st.lists(st.sampled_from(table), max_size=4, unique_by=lambda p: p["name"])) if table else []
        doc["controller"] = {p["name"]: draw(controller_value(p)) for p in chosen}
        if kind != "paper" or draw(st.booleans()):
            doc["controller"]["kind"] = kind
    return doc


# --- mangled documents -------------------------------------------------------------------------

@st.composite
def mangled_document(draw) -> str:
    doc = draw(valid_document())
    mangle(draw, doc)
    text = yaml.safe_dump(doc, sort_keys=draw(st.booleans()), default_flow_style=draw(st.sampled_from([None, True, False])),
                          allow_unicode=True)  # fmt: skip
    return garble(draw, text, YAML_SPLICES)  # garble the text itself now and then


# --- the property -----------------------------------------------------------------------------

_TMP = tempfile.TemporaryDirectory(prefix="swarmnav-fuzz-")
FILE = Path(_TMP.name) / "fuzz.yaml"


def _run_in_child(scenario) -> dict:
    """Builds the world and runs a few steps in a forked child: an abort there is only a result."""
    read_end, write_end = os.pipe()
    with warnings.catch_warnings():  # Python >= 3.12 warns about fork() in a threaded process
        warnings.simplefilter("ignore", DeprecationWarning)
        pid = os.fork()
    if pid == 0:  # the child: never return into pytest
        try:
            os.close(read_end)
            try:
                world = build_world(scenario, threads=1)
                total = int(math.floor(scenario.world.duration / scenario.world.dt * (1 + 1e-9)))
                ran = world.step(min(total, STEPS))
                state = [world.positions, world.velocities, world.frame_positions(), world.frame_velocities()]
                outcome = {"ran": int(ran), "finite": bool(all(np.isfinite(a).all() for a in state))}
            except ScenarioError as exc:
                outcome = {"refused": str(exc), "path": list(map(str, exc.path))}
            except BaseException as exc:  # noqa: BLE001 - reported to the parent
                outcome = {"error": f"{type(exc).__name__}: {exc}"}
            os.write(write_end, json.dumps(outcome).encode())
        finally:
            os._exit(0)
    os.close(write_end)
    chunks = []
    while chunk := os.read(read_end, 1 << 16):
        chunks.append(chunk)
    os.close(read_end)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        return {"signal": os.WTERMSIG(status)}
    return json.loads(b"".join(chunks)) if chunks else {"error": "the child wrote nothing"}


def check_document(text: str) -> str:
    """Loads ``text`` as a scenario file; returns "refused" or "ran", or fails the test."""
    FILE.write_text(text, encoding="utf-8")
    try:
        scenario = load_scenario(FILE)
    except ScenarioError as exc:
        assert isinstance(exc, ValueError)
        assert str(exc).startswith(f"{FILE}: "), str(exc)
        assert exc.reason and "\n" not in exc.reason, str(exc)
        return "refused"
    outcome = _run_in_child(scenario)
    assert "signal" not in outcome, f"the engine died of signal {outcome.get('signal')} (6 = a Box2D abort)"
    assert "error" not in outcome, outcome["error"]
    if "refused" in outcome:  # the engine's own checks, reported like the loader's
        assert outcome["refused"].startswith(f"{FILE}: "), outcome
        return "refused"
    assert outcome["finite"], "the state went non-finite without the NaN guard stopping the run"
    return "ran"


def test_the_child_process_reports_an_abort():
    """The isolation works: a child that aborts is a reported signal, not a lost session."""
    read_end, write_end = os.pipe()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        pid = os.fork()
    if pid == 0:
        import faulthandler

        faulthandler.disable()  # pytest's fault handler would print a traceback for the abort
        os.abort()
    os.close(write_end)
    os.close(read_end)
    _, status = os.waitpid(pid, 0)
    assert os.WIFSIGNALED(status) and os.WTERMSIG(status) == 6


@share(0.5)
@given(valid_document())
def test_valid_documents_are_refused_cleanly_or_run_finite(doc):
    check_document(yaml.safe_dump(doc, sort_keys=False))


@PROFILE
@given(mangled_document())
def test_mangled_documents_are_refused_cleanly_or_run_finite(text):
    check_document(text)


@share(0.3)
@given(valid_document(), st.data())
def test_overrides_of_valid_documents(doc, data):
    """``--set`` style overrides with junk values go through the same checks."""
    paths = list(key_paths(doc))
    path = data.draw(st.sampled_from(paths))
    key = ".".join(f"[{k}]" if isinstance(k, int) else str(k) for k in path).replace(".[", "[")
    value = data.draw(st.sampled_from(["0", "-1", ".nan", ".inf", "1e3", "no", "[]", "{}", "''", "null", "7", "1.0e+300"]))
    FILE.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    try:
        scenario = load_scenario(FILE, [f"{key}={value}"])
    except ScenarioError as exc:
        assert str(exc).startswith(f"{FILE}: ")
        return
    outcome = _run_in_child(scenario)
    assert "signal" not in outcome and "error" not in outcome, outcome
    assert "refused" in outcome or outcome["finite"], outcome


def test_the_strategies_make_both_outcomes():
    """A sanity check of the generator: valid documents mostly run, mangled ones mostly fail."""
    seen = {"valid": [], "mangled": []}

    @settings(max_examples=30, database=None, **_COMMON)
    @given(valid_document(), mangled_document())
    def sample(doc, text):
        seen["valid"].append(check_document(yaml.safe_dump(doc, sort_keys=False)))
        seen["mangled"].append(check_document(text))

    sample()
    assert seen["valid"].count("ran") >= len(seen["valid"]) // 3, seen["valid"]
    assert seen["mangled"].count("refused") >= len(seen["mangled"]) // 2, seen["mangled"]
