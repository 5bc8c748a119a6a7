"""A run folder is always exactly one run: an older run's pictures and introspection go when a
new run is saved into the folder, a second writer into a folder being written is refused, and
files of two runs (disagreeing frame or robot counts) or damaged files are refused when the
folder is read, with one line naming the file."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav import cli
from swarmnav.atomic import OutputError, folder_lock
from swarmnav.run_folder import RunFolderError
from support.long_run import LONG_RUN

REPO = Path(__file__).resolve().parents[3]


def _run(duration=3.0, introspection=False, seed=0):
    s = swarmnav.load_scenario(REPO / "scenarios" / "open-field.yaml",
                               overrides=[f"world.duration={duration}", f"world.seed={seed}"])
    return swarmnav.run(s, introspection=introspection, progress=False, threads=1)


def test_an_older_runs_pictures_and_introspection_go_when_a_new_run_is_saved(tmp_path):
    out = tmp_path / "run"
    _run(introspection=True).save(out)
    for name in ("trajectories.png", "replay.html", "report.html", "animation.gif", "snapshots.png"):
        (out / name).write_text("old picture")
    (out / "notes.txt").write_text("mine")  # not a file the product writes: left alone
    _run(duration=2.0).save(out)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["metrics.json", "notes.txt", "scenario.json", "trajectory.npz"]
    assert swarmnav.load_run(out).introspection is None


def test_a_new_run_with_introspection_keeps_its_own(tmp_path):
    out = tmp_path / "run"
    _run().save(out)
    _run(introspection=True).save(out)
    assert swarmnav.load_run(out).introspection is not None


def test_the_cli_leaves_no_old_picture_beside_a_new_run(tmp_path):
    out = tmp_path / "run"
    args = [sys.executable, "-m", "swarmnav", "run", str(REPO / "scenarios" / "open-field.yaml"), "--out", str(out),
            "--set", "world.duration=2"]
    assert subprocess.run(args + ["--introspection"], capture_output=True, timeout=180).returncode == 0
    (out / "replay.html").write_text("old")
    assert subprocess.run(args + ["--no-plot"], capture_output=True, timeout=180).returncode == 0
    assert not (out / "replay.html").exists() and not (out / "trajectories.png").exists()
    assert not (out / "introspection.npz").exists()


@pytest.mark.parametrize("what", ["run", "sweep"])
def test_a_second_writer_is_refused_while_the_first_holds_the_folder(tmp_path, what):
    out = tmp_path / "f"
    with folder_lock(out, what=what):
        with pytest.raises(OutputError) as info:
            with folder_lock(out, what=what):
                pass
        assert f"another {what} is writing into this folder" in str(info.value)
    with folder_lock(out):  # free again once released
        pass


def test_a_folder_made_for_a_run_that_wrote_nothing_is_removed(tmp_path):
    out = tmp_path / "never"
    with pytest.raises(RuntimeError):
        with folder_lock(out):
            raise RuntimeError("the run failed")
    assert not out.exists()


def test_two_cli_runs_into_one_folder_at_once_refuse_the_second(tmp_path):
    out = tmp_path / "run"
    (tmp_path / "long.yaml").write_text(LONG_RUN)
    first = subprocess.Popen([sys.executable, "-m", "swarmnav", "run", str(tmp_path / "long.yaml"), "--out", str(out),
                              "--no-plot"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not out.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert out.exists() and first.poll() is None
        second = subprocess.run([sys.executable, "-m", "swarmnav", "run", str(REPO / "scenarios" / "open-field.yaml"),
                                 "--out", str(out), "--set", "world.duration=1", "--no-plot"],
                                capture_output=True, text=True, timeout=120)
        assert second.returncode == 1, second.stderr
        assert "another run is writing into this folder" in second.stderr
        assert len(second.stderr.strip().splitlines()) == 1
        assert first.poll() is None  # the first run goes on undisturbed
    finally:
        first.kill()
        first.communicate()



# --- what a kill -9 leaves, and a run beside a sweep ---------------------------------------------

_KILLED_WRITER = """\
import sys, time
from swarmnav import atomic
with atomic.atomic_open(sys.argv[1], "wb") as f:
    f.write(b"x" * 1_000_000)
    f.flush()
    print("writing", flush=True)
    time.sleep(120)
"""


def _temporaries(folder: Path) -> list:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_a_temporary_left_by_a_killed_writer_goes_with_the_next_write(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    # The child imports swarmnav as this process does (the installed package, or PYTHONPATH's).
    child = subprocess.Popen([sys.executable, "-c", _KILLED_WRITER, str(out / "trajectory.npz")],
                             stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
    finally:
        child.kill()  # SIGKILL: no handler, no cleanup
        child.communicate()
    orphans = _temporaries(out)
    assert len(orphans) == 1 and orphans[0].startswith(".trajectory.npz.")
    (out / "mine.tmp").write_text("a user's file")  # not the product's temporary name: left alone
    (out / ".notes.tmp").write_text("a user's file")
    live = out / f".metrics.json.{os.getpid()}.abcdefgh.tmp"  # a live writer's (this process): left alone
    live.write_text("being written")
    _run(duration=1.0).save(out)
    assert _temporaries(out) == sorted([".notes.tmp", live.name, "mine.tmp"])
    assert swarmnav.load_run(out).metrics["steps"] > 0


def _small_sweep(tmp_path) -> Path:
    spec = tmp_path / "sweep.yaml"
    spec.write_text(json.dumps({"scenarios": [str(REPO / "scenarios" / "open-field.yaml")], "seeds": 1,
                                "overrides": {"world.duration": 1}}))
    return spec


def test_a_run_into_a_sweeps_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "shared"
    assert cli.main(["sweep", str(_small_sweep(tmp_path)), "--out", str(out), "--workers", "0", "--quiet"]) == 0
    before = sorted(p.name for p in out.iterdir())
    capsys.readouterr()
    code = cli.main(["run", str(REPO / "scenarios" / "open-field.yaml"), "--out", str(out), "--quiet", "--no-plot",
                     "--set", "world.duration=1"])
    err = capsys.readouterr().err
    assert code == cli.EXIT_INVALID, err
    assert len(err.strip().splitlines()) == 1
    assert str(out) in err and "sweep" in err and "rows.jsonl" in err and "another --out" in err
    assert sorted(p.name for p in out.iterdir()) == before  # nothing of a run went in


def test_a_sweep_into_a_runs_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "shared"
    _run(duration=1.0).save(out)
    before = sorted(p.name for p in out.iterdir())
    for resume in ([], ["--resume"]):
        code = cli.main(["sweep", str(_small_sweep(tmp_path)), "--out", str(out), "--workers", "0", "--quiet"]
                        + resume)
        err = capsys.readouterr().err
        assert code == cli.EXIT_INVALID, err
        assert len(err.strip().splitlines()) == 1
        assert str(out) in err and "metrics.json" in err and "choose another output folder (--out)" in err
        assert sorted(p.name for p in out.iterdir()) == before


# --- reading a folder back ----------------------------------------------------------------------

@pytest.fixture
def saved(tmp_path):
    out = tmp_path / "run"
    _run(introspection=True).save(out)
    return out


def _rewrite_npz(path: Path, **changes):
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays.update(changes)
    np.savez(path, **arrays)


def test_introspection_of_another_run_is_refused(saved, tmp_path):
    other = tmp_path / "other"
    _run(duration=1.5, introspection=True).save(other)
    os.replace(other / "introspection.npz", saved / "introspection.npz")
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(saved)
    assert "introspection.npz" in str(info.value) and "not of the same run" in str(info.value)


@pytest.mark.parametrize("cut", [0, 10, 200, -30])
def test_a_truncated_trajectory_is_one_line_naming_the_file(saved, cut):
    path = saved / "trajectory.npz"
    data = path.read_bytes()
    path.write_bytes(data[:cut] if cut >= 0 else data[:cut])
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(saved)
    text = str(info.value)
    assert text.startswith(str(path)) and "\n" not in text


@pytest.mark.parametrize("key,value,fragment", [
    ("positions", np.zeros((3, 5, 2)), "robots"),
    ("positions", np.full((3, 9, 2), np.nan), "NaN"),
    ("times", np.zeros(2), "shape"),
    ("collisions", np.zeros((1, 3), np.int64), "shape"),
    ("arrival_step", np.zeros(9), "integers"),
])
def test_trajectory_arrays_of_the_wrong_shape_or_type_are_refused(saved, key, value, fragment):
    _rewrite_npz(saved / "trajectory.npz", **{key: value})
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(saved)
    assert key in str(info.value) and fragment in str(info.value)


@pytest.mark.parametrize("name,text", [("metrics.json", ""), ("metrics.json", "{"), ("scenario.json", "[1, 2"),
                                       ("metrics.json", "NaN"), ("metrics.json", "[]")])
def test_damaged_json_files_are_one_line(saved, name, text):
    (saved / name).write_text(text)
    with pytest.raises((RunFolderError, ValueError)) as info:
        swarmnav.load_run(saved)
    assert name in str(info.value).split("\n")[0]


def test_picture_commands_on_a_damaged_folder_exit_2_with_one_line(saved):
    (saved / "trajectory.npz").write_bytes(b"PK\x03\x04 truncated")
    for cmd in ("plot", "replay", "animate", "report"):
        p = subprocess.run([sys.executable, "-m", "swarmnav", cmd, str(saved)], capture_output=True, text=True,
                           timeout=180)
        assert p.returncode == 2, (cmd, p.stderr)
        assert "trajectory.npz" in p.stderr and "Traceback" not in p.stderr, (cmd, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1, (cmd, p.stderr)


def test_an_error_names_the_final_file_not_the_temporary_one(tmp_path, monkeypatch):
    out = tmp_path / "run"
    result = _run()
    real = os.replace

    def failing(src, dst):
        if str(dst).endswith("trajectory.npz"):
            raise OSError(28, "No space left on device", src)
        return real(src, dst)

    monkeypatch.setattr(os, "replace", failing)
    with pytest.raises(OutputError) as info:
        result.save(out)
    assert "trajectory.npz" in str(info.value) and ".tmp" not in str(info.value)
