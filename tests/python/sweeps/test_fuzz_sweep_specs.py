"""Fuzzed sweep specs through ``swarmnav sweep`` (in this process, ``--workers 0``).

Hypothesis writes spec files, valid ones (one or two small scenario files, seeds as a count or
a list up to 2**63 - 1, overrides, a grid, variants) and mangled ones (values replaced by junk
of every type, keys dropped or invented, values scaled to 0, -1 or 1e300, the YAML text cut,
spliced and garbled with anchors, aliases, merges, tags, NUL and ESC). The only outcomes
allowed:

- exit 0 with every planned run in the journal and the tables written (a bad value of a right
  key is that run's ``invalid`` row), or
- exit 2 (bad input) or 1 (an output that cannot be written) with exactly one line on stderr
  that starts with ``swarmnav: error:``.

Anything else fails: an exception out of the command (a traceback), a second line, a row
missing or twice. The same for a finished sweep's folder whose journal (rows.jsonl: rows
mangled, garbled, dropped, given twice, a torn last line) or manifest (sweep.json) was damaged,
resumed with ``--resume``: every run in the tables once, or one line.

Profiles as in ``support.fuzzing``: 200 mangled specs, 60 valid ones and 100 damaged folders in
the normal run; ``SWARMNAV_FUZZ=long`` runs 10,000 mangled specs, 3,000 valid ones and 5,000
damaged folders.
"""
from __future__ import annotations

import contextlib
import io
import json
import shutil
import tempfile
from unittest import mock
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from support.fuzzing import COMMON, JSON_SPLICES, PROFILE, YAML_SPLICES, garble, mangle, share
from swarmnav import cli
from swarmnav.sweeps import spec as sweep_spec

pytest.importorskip("pandas")

_TMP = tempfile.TemporaryDirectory(prefix="swarmnav-fuzz-sweep-")
ROOT = Path(_TMP.name)
SPEC = ROOT / "spec.yaml"
# Two small scenarios (a few steps each) beside the spec: the sweep runs them for real.
(ROOT / "tiny-a.yaml").write_text("""\
name: tiny-a
world: {dt: 0.03, duration: 0.15}
groups:
  - {name: g, count: 2, target: [10, 0], start: {positions: [[0, 0], [0, 1]]}}
""")
(ROOT / "tiny-b.yaml").write_text("""\
name: tiny-b
world: {dt: 0.05, duration: 0.2, record_every: 2}
groups:
  - {name: g, count: 3, target: [0, 10], start: {grid: {center: [0, 0], spacing: 1.0, columns: 3}}}
obstacles:
  - circle: {center: [0, 5], radius: 1}
""")

#: Keys a spec may set and values of the right type for the two scenarios.
VALUES = {
    "controller.d_formation": st.floats(0.5, 3.0),
    "groups.*.start.jitter": st.floats(0.0, 0.2),
    "groups.0.goal_radius": st.floats(0.5, 3.0),
    "world.record_every": st.integers(1, 3),
    "robot.max_speed": st.floats(0.5, 3.0),
    "sensing.ray_noise": st.floats(0.0, 0.05),
    "description": st.text(st.characters(categories=["L", "N", "Zs"]), max_size=10),
}


@st.composite
def valid_spec(draw) -> dict:
    doc: dict = {"scenarios": draw(st.sampled_from([["tiny-a.yaml"], ["tiny-b.yaml"], ["tiny-*.yaml"],
                                                     [str(ROOT / "tiny-a.yaml"), "tiny-b.yaml"]]))}
    if draw(st.booleans()):
        doc["seeds"] = draw(st.integers(1, 2))
    else:
        doc["seeds"] = draw(st.lists(st.integers(0, 2**63 - 1), min_size=1, max_size=2, unique=True))
    keys = sorted(VALUES)
    if draw(st.booleans()):
        chosen = draw(st.lists(st.sampled_from(keys), max_size=2, unique=True))
        doc["overrides"] = {k: draw(VALUES[k]) for k in chosen}
    used = set(doc.get("overrides", {}))
    if draw(st.booleans()):
        key = draw(st.sampled_from([k for k in keys if k not in used]))
        doc["grid"] = {key: draw(st.lists(VALUES[key], min_size=1, max_size=2, unique=True))}
        used.add(key)
    if draw(st.booleans()):
        free = [k for k in keys if k not in used]
        doc["variants"] = {f"v{i}": {k: draw(VALUES[k]) for k in draw(st.lists(st.sampled_from(free), min_size=1,
                                                                                max_size=2, unique=True))}
                           for i in range(draw(st.integers(1, 2)))}
    if draw(st.booleans()):
        doc["name"] = draw(st.from_regex(r"[a-z][a-z0-9_-]{0,10}", fullmatch=True))
    return doc


@st.composite
def mangled_spec(draw) -> str:
    doc = draw(valid_spec())
    mangle(draw, doc, unknown_keys=("scenario", "seed", "grids", "variant", "overide", "nmae"))
    text = yaml.safe_dump(doc, sort_keys=draw(st.booleans()), default_flow_style=draw(st.sampled_from([None, True, False])),
                          allow_unicode=True)  # fmt: skip
    return garble(draw, text, YAML_SPLICES)


def check_spec(text: str) -> str:
    """Runs ``swarmnav sweep`` on ``text``; returns "ran" or "refused", or fails the test."""
    SPEC.write_text(text, encoding="utf-8")
    out = Path(tempfile.mkdtemp(dir=ROOT, prefix="out-"))
    shutil.rmtree(out)  # a fresh folder the sweep makes itself
    err, std = io.StringIO(), io.StringIO()
    try:
        # A mangled count can plan ~10^5 real runs (seeds: 28522 took a minute): above 2,000 the
        # plan is refused in one line, as the real limit refuses larger ones (test_spec_limits).
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std), \
                mock.patch.object(sweep_spec, "MAX_PLAN_RUNS", 2000):
            code = cli.main(["sweep", str(SPEC), "--out", str(out), "--workers", "0", "--quiet"])
        lines = err.getvalue().strip().splitlines()
        if code == 0:
            assert lines == [], err.getvalue()
            rows = [json.loads(line) for line in (out / "rows.jsonl").read_text().splitlines()]
            keys = [r["key"] for r in rows]
            assert len(keys) == len(set(keys)) and keys, keys
            assert {r["status"] for r in rows} <= {"ok", "invalid", "diverged"}, rows
            for name in ("results.parquet", "results.csv", "summary.csv", "summary.md"):
                assert (out / name).is_file(), name
            return "ran"
        assert code in (1, 2), (code, err.getvalue())
        assert len(lines) == 1 and lines[0].startswith("swarmnav: error: "), err.getvalue()
        return "refused"
    finally:
        shutil.rmtree(out, ignore_errors=True)


@PROFILE
@given(mangled_spec())
def test_mangled_specs_are_refused_in_one_line_or_swept(text):
    check_spec(text)


@share(0.3)
@given(valid_spec())
def test_valid_specs_are_swept_or_refused_in_one_line(doc):
    check_spec(yaml.safe_dump(doc, sort_keys=False))


def test_the_strategies_make_both_outcomes():
    """A check of the generator: valid specs mostly run, mangled ones mostly do not."""
    seen: dict = {"valid": [], "mangled": []}

    @settings(max_examples=25, database=None, **COMMON)
    @given(valid_spec(), mangled_spec())
    def sample(doc, text):
        seen["valid"].append(check_spec(yaml.safe_dump(doc, sort_keys=False)))
        seen["mangled"].append(check_spec(text))

    sample()
    assert seen["valid"].count("ran") >= len(seen["valid"]) * 2 // 3, seen["valid"]
    assert seen["mangled"].count("refused") >= len(seen["mangled"]) // 3, seen["mangled"]


# --- damaged sweep folders on --resume --------------------------------------------------------

RESUME_SPEC = ROOT / "resume.yaml"
RESUME_SPEC.write_text("scenarios: [tiny-a.yaml, tiny-b.yaml]\nseeds: 2\n")
RESUME_TEMPLATE = ROOT / "resume-template"
with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
    assert cli.main(["sweep", str(RESUME_SPEC), "--out", str(RESUME_TEMPLATE), "--workers", "0", "--quiet"]) == 0
RESUME_ROWS = (RESUME_TEMPLATE / "rows.jsonl").read_text().splitlines()
RESUME_KEYS = {json.loads(line)["key"] for line in RESUME_ROWS}


@st.composite
def damaged_sweep_folder(draw) -> dict:
    """New contents for the journal (rows.jsonl) and sometimes the manifest (sweep.json)."""
    rows = [json.loads(line) for line in RESUME_ROWS]
    lines = []
    for row in rows:
        what = draw(st.sampled_from(["keep", "keep", "mangle", "drop", "twice", "text"]))
        if what == "mangle":
            mangle(draw, row, unknown_keys=("kee", "status ", "extra"))
        if what == "drop":
            continue
        line = json.dumps(row, allow_nan=True)
        if what == "text":
            line = garble(draw, line, JSON_SPLICES, most=2)
        lines += [line] * (2 if what == "twice" else 1)
    journal = "\n".join(lines) + draw(st.sampled_from(["\n", "", '\n{"key": "torn', "\n\n"]))
    manifest = None
    if draw(st.integers(0, 4)) == 0:
        doc = json.loads((RESUME_TEMPLATE / "sweep.json").read_text())
        mangle(draw, doc, unknown_keys=("formats", "spek"))
        manifest = garble(draw, json.dumps(doc, allow_nan=True), JSON_SPLICES, most=1)
    return {"journal": journal, "manifest": manifest}


def check_resume(damage: dict) -> str:
    out = Path(tempfile.mkdtemp(dir=ROOT, prefix="resume-"))
    shutil.rmtree(out)
    shutil.copytree(RESUME_TEMPLATE, out)
    try:
        (out / "rows.jsonl").write_bytes(damage["journal"].encode("utf-8", "surrogatepass"))
        if damage["manifest"] is not None:
            (out / "sweep.json").write_bytes(damage["manifest"].encode("utf-8", "surrogatepass"))
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = cli.main(["sweep", str(RESUME_SPEC), "--out", str(out), "--workers", "0", "--quiet", "--resume"])
        # a damaged engine field is a different build: the sweep warns (one line), rightly
        lines = [line for line in err.getvalue().strip().splitlines()
                 if not line.startswith(("resuming: ", "swarmnav: warning: "))]
        assert all(ch == "\n" or ch.isprintable() for ch in err.getvalue()), err.getvalue()
        if code == 0:
            assert lines == [], err.getvalue()
            import pandas as pd

            table = pd.read_csv(out / "results.csv")
            assert len(table) == len(RESUME_KEYS) and set(table["scenario"]) == {"tiny-a", "tiny-b"}, table
            assert sorted(zip(table["scenario"], table["seed"])) == sorted(
                (s, seed) for s in ("tiny-a", "tiny-b") for seed in (0, 1))  # every run once
            return "resumed"
        assert code in (1, 2), (code, err.getvalue())
        assert len(lines) == 1 and lines[0].startswith("swarmnav: "), err.getvalue()
        assert "Traceback" not in err.getvalue()
        return "refused"
    finally:
        shutil.rmtree(out, ignore_errors=True)


@share(0.5)
@given(damaged_sweep_folder())
def test_damaged_sweep_folders_resume_whole_or_are_refused_in_one_line(damage):
    check_resume(damage)


def test_the_damaged_folders_make_both_outcomes():
    seen: list = []

    @settings(max_examples=60, database=None, **COMMON)
    @given(damaged_sweep_folder())
    def sample(damage):
        seen.append(check_resume(damage))

    sample()
    assert "resumed" in seen and "refused" in seen, seen  # about half and half


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
@pytest.mark.parametrize("section", ["overrides", "grid", "variants"])
def test_a_non_finite_value_in_a_spec_is_one_line_before_anything_is_written(tmp_path, section, value):
    """Found by the fuzzer: overrides: {controller.d_formation: .nan} passed the spec check and
    then failed writing sweep.json (JSON has no NaN) with a ValueError traceback."""
    body = {"overrides": f"overrides: {{controller.d_formation: {value}}}",
            "grid": f"grid: {{controller.d_formation: [1.0, {value}]}}",
            "variants": f"variants: {{a: {{controller.d_formation: {value}}}}}"}[section]
    spec = tmp_path / "s.yaml"
    spec.write_text(f"scenarios: [{ROOT / 'tiny-a.yaml'}]\nseeds: 1\n{body}\n")
    out = tmp_path / "out"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(["sweep", str(spec), "--out", str(out), "--workers", "0", "--quiet"])
    where = {"overrides": "overrides", "grid": "grid", "variants": "variants.a"}[section]
    assert code == 2 and err.getvalue() == (f"swarmnav: error: {spec}: {where}.controller.d_formation: must be a "
                                            f"finite number (got {value})\n"), err.getvalue()
    assert not out.exists()


@pytest.mark.parametrize("value", [2**63, -(2**63) - 1, 10**300])
def test_an_integer_beyond_64_bits_in_a_spec_is_one_line(tmp_path, value):
    """Found by the long fuzz run: grid: {world.record_every: [10**300]} passed the spec check and
    then overflowed the tables (OverflowError traceback)."""
    spec = tmp_path / "s.yaml"
    spec.write_text(f"scenarios: [{ROOT / 'tiny-a.yaml'}]\nseeds: 1\ngrid: {{world.record_every: [1, {value}]}}\n")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "0", "--quiet"])
    assert code == 2, err.getvalue()
    assert err.getvalue().startswith(f"swarmnav: error: {spec}: grid.world.record_every: must fit in 64 bits (got ")
    assert len(err.getvalue().splitlines()) == 1 and not (tmp_path / "out").exists()
    assert cli.main(["validate", str(ROOT / "tiny-a.yaml"), "--set", f"world.record_every={2**63 - 1}"]) == 2  # and
    # the scenario's own limit refuses the largest 64-bit one in its turn (record_every <= 2**31 - 1)


def test_journal_text_holding_an_escape_is_printed_escaped_on_resume(tmp_path):
    """Found by the long fuzz run: a journal row's engine field is quoted in the sweep's warning
    about mixed builds; an ESC sequence there reached the terminal."""
    out = tmp_path / "out"
    shutil.copytree(RESUME_TEMPLATE, out)
    rows = [json.loads(line) for line in RESUME_ROWS]
    rows[0]["engine"] = "\x1b[2Jevil"
    (out / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(["sweep", str(RESUME_SPEC), "--out", str(out), "--workers", "0", "--quiet", "--resume"])
    assert code == 0, err.getvalue()
    assert "\x1b" not in err.getvalue() and "\\x1b[2Jevil" in err.getvalue(), err.getvalue()
