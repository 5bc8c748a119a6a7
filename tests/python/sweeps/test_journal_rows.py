"""Malformed rows in a sweep's journal (rows.jsonl edited by hand, or mixed from another tool):
``--resume`` refuses them with one line naming the file, the line and the field, instead of a
traceback from the tables; a torn last line (a crash mid-write) is still dropped quietly."""
from __future__ import annotations

import json

import pytest

from swarmnav.sweeps import JOURNAL, SweepError, read_journal, run_sweep, sweep
from swarmnav.sweeps.journal import row_problem
from support.sweep_specs import cli, spec_doc, write_spec

BAD_FIELDS = [
    ("key", ["a", "list"], "key: must be text"),
    ("key", 7, "key: must be text"),
    ("status", "done", "status: must be one of ok, invalid, diverged, error"),
    ("status", None, "status: must be one of"),
    ("success", "yes", "success: must be true, false or null"),
    ("arrived", "9", "arrived: must be a 64-bit integer or null"),
    ("arrived", 2.5, "arrived: must be a 64-bit integer or null"),
    ("steps", 2**64, "steps: must be a 64-bit integer or null"),
    ("robots", True, "robots: must be a 64-bit integer or null"),
    ("wall_time", "fast", "wall_time: must be a finite number or null"),
    ("time_to_goal_max", float("inf"), "time_to_goal_max: must be a finite number or null"),
    ("message", {"x": 1}, "message: must be text or null"),
]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished sweep of three runs; each test edits a copy of its journal."""
    out = tmp_path_factory.mktemp("sweep")
    sweep(spec_doc(seeds=3), out=out, workers=0)
    return out


def _copy(finished, tmp_path):
    for p in finished.iterdir():
        if p.is_file():
            (tmp_path / p.name).write_bytes(p.read_bytes())
    return tmp_path


def _edit_line(path, number: int, field: str, value) -> None:
    lines = path.read_text().splitlines()
    row = json.loads(lines[number - 1])
    row[field] = value
    lines[number - 1] = json.dumps(row)  # NaN and inf as JSON's NaN / Infinity, as a careless tool writes
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("field,value,fragment", BAD_FIELDS)
@pytest.mark.parametrize("line", [2, 3])  # in the middle, and the last line (complete, so not torn)
def test_a_malformed_row_is_one_line_naming_the_file_line_and_field(finished, tmp_path, field, value, fragment,
                                                                     line):
    out = _copy(finished, tmp_path)
    _edit_line(out / JOURNAL, line, field, value)
    with pytest.raises(SweepError) as info:
        run_sweep(spec_doc(seeds=3), out, workers=0, resume=True)
    text = str(info.value)
    assert text.startswith(f"{out / JOURNAL}: line {line}: {fragment}"), text
    assert text.endswith("fix or delete that line") and "\n" not in text


def test_a_row_missing_its_status_is_refused(finished, tmp_path):
    out = _copy(finished, tmp_path)
    lines = (out / JOURNAL).read_text().splitlines()
    row = json.loads(lines[0])
    del row["status"]
    (out / JOURNAL).write_text("\n".join([json.dumps(row), *lines[1:]]) + "\n")
    with pytest.raises(SweepError, match=r"line 1: status: required key is missing"):
        read_journal(out / JOURNAL)


def test_rows_as_the_sweep_writes_them_pass(finished):
    rows = read_journal(finished / JOURNAL)
    assert len(rows) == 3 and all(row_problem(r) is None for r in rows.values())
    # the null a run without a result leaves, and numbers JSON writes as integers, are fine
    row = dict(next(iter(rows.values())), success=None, time_to_goal_max=None, wall_time=3)
    assert row_problem(row) is None


def test_resume_after_a_corrected_line_runs_only_that_run(finished, tmp_path):
    out = _copy(finished, tmp_path)
    lines = (out / JOURNAL).read_text().splitlines()
    (out / JOURNAL).write_text("\n".join(lines[:2]) + "\n")  # the bad line deleted, as the message says
    done = run_sweep(spec_doc(seeds=3), out, workers=0, resume=True)
    assert (done.ran, done.reused, len(done.table)) == (1, 2, 3)


@pytest.mark.parametrize("field,value,fragment", [BAD_FIELDS[2], BAD_FIELDS[5], BAD_FIELDS[10]])
def test_the_cli_says_it_in_one_line_and_exits_2(finished, tmp_path, field, value, fragment):
    out = tmp_path / "out"
    out.mkdir()
    _copy(finished, out)
    _edit_line(out / JOURNAL, 2, field, value)
    spec = write_spec(tmp_path / "s.yaml", spec_doc(seeds=3))
    r = cli("sweep", str(spec), "--out", str(out), "--resume", "--quiet")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"rows.jsonl: line 2: {fragment}" in lines[0] and "Traceback" not in r.stderr


@pytest.mark.parametrize("name,damage,fragment", [
    (JOURNAL, "folder", "rows.jsonl: is not a file"),
    ("sweep.json", "", "sweep.json: is damaged"),
    ("sweep.json", "[1, 2]", "sweep.json: is damaged"),
    ("sweep.json", '{"scenarios": {"open-field": 5}}', "sweep.json: is damaged"),
    ("sweep.json", '{"scenarios": [1]}', "sweep.json: is damaged"),
])
def test_a_damaged_sweep_folder_is_one_line_on_resume(finished, tmp_path, name, damage, fragment):
    out = tmp_path / "out"
    out.mkdir()
    _copy(finished, out)
    (out / name).unlink()
    if damage == "folder":
        (out / name).mkdir()
    else:
        (out / name).write_text(damage)
    spec = write_spec(tmp_path / "s.yaml", spec_doc(seeds=3))
    r = cli("sweep", str(spec), "--out", str(out), "--resume", "--quiet")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0] and "Traceback" not in r.stderr, r.stderr
