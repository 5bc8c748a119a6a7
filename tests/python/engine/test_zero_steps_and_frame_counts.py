"""A run of zero steps records its start frame and can be read back and drawn; a run folder whose
metrics.json and trajectory.npz disagree on the number of steps (files of two runs) is refused with
one line naming the file.

The engine records the start and then every ``record_every``-th state, so a run of S steps holds
S // record_every + 1 frames, the last one at (frames - 1) * record_every * dt seconds."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.run_folder import RunFolderError

REPO = Path(__file__).resolve().parents[3]
OPEN = REPO / "scenarios" / "open-field.yaml"


def _scenario(*overrides):
    return swarmnav.load_scenario(OPEN, overrides=list(overrides))


def _env() -> dict:
    e = dict(os.environ, MPLBACKEND="Agg")
    e.pop("PYTHONWARNINGS", None)
    return e


# --- zero steps -------------------------------------------------------------------------------

@pytest.mark.parametrize("record_every", [1, 7])
@pytest.mark.parametrize("introspection", [False, True])
def test_a_run_of_zero_steps_holds_its_start_frame(record_every, introspection):
    s = _scenario(f"world.record_every={record_every}")
    r = swarmnav.run(s, duration=0.0, progress=False, threads=1, introspection=introspection)
    start = s.robot_table().position  # where the loader placed the robots, independent of the engine
    assert r.positions.shape == (1, len(start), 2)
    np.testing.assert_array_equal(r.positions[0], start)
    assert r.times.tolist() == [0.0]
    assert (r.metrics["steps"], r.metrics["sim_time"], r.metrics["arrived"]) == (0, 0.0, 0)
    assert (r.arrival_step == -1).all() and len(r.collisions) == 0
    if introspection:
        assert r.introspection["event"].shape == (1, len(start))
        assert not r.introspection["force"].any()  # frame 0 has no decision behind it


def test_a_duration_shorter_than_one_step_is_zero_steps_too():
    s = _scenario()
    r = swarmnav.run(s, duration=0.5 * s.world.dt, progress=False, threads=1)
    assert r.metrics["steps"] == 0 and r.positions.shape[0] == 1


def test_a_run_of_zero_steps_is_saved_read_back_and_drawn(tmp_path):
    out = tmp_path / "zero"
    s = _scenario()
    swarmnav.run(s, duration=0, progress=False, threads=1, introspection=True).save(out)
    back = swarmnav.load_run(out)
    np.testing.assert_array_equal(back.positions[0], s.robot_table().position)
    wrote = {"plot": "trajectories.png", "animate": "animation.gif", "replay": "replay.html", "report": "report.html"}
    for cmd, name in wrote.items():
        # -W error: a picture of a single frame must not even warn (an axis of zero width does)
        p = subprocess.run([sys.executable, "-W", "error", "-m", "swarmnav", cmd, str(out)], capture_output=True,
                           text=True, timeout=300, env=_env())
        assert p.returncode == 0, (cmd, p.stderr)
        assert (out / name).stat().st_size > 0 and p.stderr == "", (cmd, p.stderr)
    p = subprocess.run([sys.executable, "-W", "error", "-m", "swarmnav", "plot", str(out), "--snapshots", "3"],
                       capture_output=True, text=True, timeout=300, env=_env())
    assert p.returncode == 0 and (out / "snapshots.png").is_file(), p.stderr


# --- steps against frames ----------------------------------------------------------------------

def _save(out: Path, *overrides, duration=None):
    s = _scenario(*overrides)
    r = swarmnav.run(s, progress=False, threads=1, duration=duration)
    r.save(out)
    return r


def _set_steps(out: Path, steps: int) -> None:
    path = out / "metrics.json"
    m = json.loads(path.read_text())
    m["steps"] = steps
    path.write_text(json.dumps(m))


@pytest.mark.parametrize("record_every", [1, 3, 7])
def test_a_run_that_stopped_early_reads_back(tmp_path, record_every):
    # Every robot arrives long before the duration: the run stops at a step that is (in general)
    # no multiple of record_every, and still holds steps // record_every + 1 frames.
    r = _save(tmp_path / "r", "world.duration=60", f"world.record_every={record_every}")
    steps = r.metrics["steps"]
    assert 0 < steps < 60 / r.scenario.world.dt
    assert len(swarmnav.load_run(tmp_path / "r").times) == steps // record_every + 1


@pytest.mark.parametrize("record_every,delta,accepted", [
    (1, 1, False), (1, -1, False),          # every step is a frame: any change shows
    (10, 0, True),
    (10, 5, True),                          # 100 and 105 steps both record 11 frames at every 10th
    (10, 10, False), (10, -1, False),       # 110 steps record 12, 99 record 10
])
def test_metrics_steps_must_match_the_trajectory(tmp_path, record_every, delta, accepted):
    out = tmp_path / "r"
    # 3 s at dt 0.03 s = 100 steps (no robot arrives that soon: the run is not cut short)
    r = _save(out, "world.duration=3", f"world.record_every={record_every}")
    assert r.metrics["steps"] == 100 and len(r.times) == 100 // record_every + 1
    _set_steps(out, 100 + delta)
    if accepted:
        swarmnav.load_run(out)
        return
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(out)
    text = str(info.value)
    assert text.startswith(f"{out / 'metrics.json'}: steps: says {100 + delta} steps") and "\n" not in text
    assert f"holds {len(r.times)}" in text and "not of the same run" in text


def test_a_trajectory_of_another_run_is_refused(tmp_path):
    _save(tmp_path / "short", "world.duration=2")
    _save(tmp_path / "long", "world.duration=3")
    os.replace(tmp_path / "long" / "trajectory.npz", tmp_path / "short" / "trajectory.npz")
    with pytest.raises(RunFolderError, match=r"metrics.json: steps: says 66 steps, which record 67 frames, "
                                             r"but trajectory.npz holds 101"):
        swarmnav.load_run(tmp_path / "short")


def test_frame_times_of_another_time_step_are_refused(tmp_path):
    out = tmp_path / "r"
    _save(out, "world.duration=3")
    path = out / "trajectory.npz"
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["times"] = arrays["times"] * 2  # a run at dt 0.06 s with the same number of frames
    np.savez(path, **arrays)
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(out)
    assert str(info.value).startswith(f"{path}: times: the last frame is at 6 s, but 100 steps of world.dt 0.03 s")


def test_the_picture_commands_print_the_disagreement_in_one_line(tmp_path):
    out = tmp_path / "r"
    _save(out, "world.duration=3")
    _set_steps(out, 40)
    for cmd in ("plot", "animate", "replay", "report"):
        p = subprocess.run([sys.executable, "-m", "swarmnav", cmd, str(out)], capture_output=True, text=True,
                           timeout=180, env=_env())
        assert p.returncode == 2, (cmd, p.stderr)
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and "metrics.json: steps: says 40 steps" in lines[0], (cmd, p.stderr)
