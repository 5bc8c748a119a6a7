"""No lost or half-written results (issue 7): every output goes to a temporary file in the
same folder and is renamed into place, so a full disk, a failed rename or Ctrl-C never
leaves a partial file under the final name, and never clobbers the previous output.

A full disk is simulated by making ``os.fsync`` (what ``swarmnav.atomic`` calls before the
rename) or the file's ``write`` raise ``OSError(ENOSPC)``; the folder must then hold exactly
what it held before. The last part checks what successful commands write and print, and
their exit codes (issue 2).
"""

from __future__ import annotations

import errno
import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import yaml

import swarmnav
from swarmnav import atomic, cli
from swarmnav.atomic import OutputError
from swarmnav.scenario import parse_scenario

ENOSPC_TEXT = os.strerror(errno.ENOSPC)  # "No space left on device"
REPO = Path(__file__).resolve().parents[3]

SMALL = """\
name: outputs
world: {dt: 0.03, duration: 1.5, seed: 0}
groups:
  - name: swarm
    count: 3
    target: [10, 0]
    start: {positions: [[0, 0], [0, 2], [0, -2]]}
obstacles:
  - circle: {center: [5, 4], radius: 1.0}
"""


def listing(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (temporary ones included) with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _name_of(fd: int) -> str:
    """The file name behind ``fd`` (Linux): swarmnav.atomic's temporaries are ``.<final name>.*.tmp``."""
    return os.path.basename(os.readlink(f"/proc/self/fd/{fd}"))


@pytest.fixture
def full_disk(monkeypatch):
    """``full_disk(match)``: from now on, fsync of a temporary file whose final name contains
    ``match`` (every file when empty) fails with ENOSPC, as on a full disk."""

    real_fsync = os.fsync

    def arm(match: str = ""):
        def fsync(fd):
            if match in _name_of(fd):
                raise OSError(errno.ENOSPC, ENOSPC_TEXT)
            return real_fsync(fd)

        monkeypatch.setattr(os, "fsync", fsync)

    return arm


class _FillingFile(io.RawIOBase):
    """Wraps a real file; raises ENOSPC once ``room`` bytes have been written."""

    def __init__(self, f, room: int):
        self._f, self._room = f, room

    def __getattr__(self, name):
        return getattr(self._f, name)

    def write(self, data):
        data = bytes(data) if not isinstance(data, str) else data
        if len(data) > self._room:
            self._f.write(data[: self._room])
            self._room = 0
            raise OSError(errno.ENOSPC, ENOSPC_TEXT)
        self._room -= len(data)
        return self._f.write(data)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._f.close()
        return False

    def fileno(self):
        return self._f.fileno()

    def flush(self):
        return self._f.flush()

    def writable(self):
        return True

    def seekable(self):
        return self._f.seekable()

    def seek(self, *args):
        return self._f.seek(*args)

    def tell(self):
        return self._f.tell()


@pytest.fixture
def disk_fills_after(monkeypatch):
    """``disk_fills_after(n)``: files opened by swarmnav.atomic take n bytes, then ENOSPC."""

    real_fdopen = os.fdopen

    def arm(room: int):
        monkeypatch.setattr(atomic.os, "fdopen", lambda fd, mode="r", *a, **k: _FillingFile(real_fdopen(fd, mode, *a, **k), room))

    return arm


WRITERS = {
    "json": lambda path: atomic.write_json(path, {"a": list(range(1000))}),
    "npz": lambda path: atomic.write_npz(path, positions=np.arange(30000.0).reshape(-1, 3, 2)),
    "bytes": lambda path: atomic.write_bytes(path, b"x" * 100000),
}


def _check_output_error(exc: OutputError, path: Path) -> None:
    assert isinstance(exc, OSError)
    assert exc.errno == errno.ENOSPC
    assert str(exc) == f"[Errno {errno.ENOSPC}] cannot write {path}: {ENOSPC_TEXT}"


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_full_disk_at_fsync_leaves_no_file(tmp_path, full_disk, kind):
    path = tmp_path / f"out.{kind}"
    full_disk()
    with pytest.raises(OutputError) as info:
        WRITERS[kind](path)
    _check_output_error(info.value, path)
    assert listing(tmp_path) == {}  # neither the final name nor a temporary file


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_full_disk_in_mid_write_leaves_no_file(tmp_path, disk_fills_after, kind):
    path = tmp_path / f"out.{kind}"
    disk_fills_after(500)
    with pytest.raises(OutputError) as info:
        WRITERS[kind](path)
    _check_output_error(info.value, path)
    assert listing(tmp_path) == {}


@pytest.mark.parametrize("kind", sorted(WRITERS))
def test_failed_write_keeps_the_previous_file(tmp_path, full_disk, kind):
    path = tmp_path / f"out.{kind}"
    path.write_bytes(b"the previous result")
    full_disk()
    with pytest.raises(OutputError):
        WRITERS[kind](path)
    assert listing(tmp_path) == {path.name: b"the previous result"}


def test_failed_rename_keeps_the_previous_file(tmp_path, monkeypatch):
    path = tmp_path / "metrics.json"
    path.write_text("{}")

    def refuse(src, dst):
        raise OSError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr(atomic.os, "replace", refuse)
    with pytest.raises(OutputError, match="cannot write .*metrics.json"):
        atomic.write_json(path, {"new": True})
    assert listing(tmp_path) == {"metrics.json": b"{}"}


def test_ctrl_c_in_mid_write_leaves_no_file(tmp_path, monkeypatch):
    def interrupted(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):  # not turned into an OutputError
        atomic.write_bytes(tmp_path / "summary.md", b"half")
    assert listing(tmp_path) == {}


def test_successful_write_replaces_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "metrics.json"
    path.write_text("old")
    atomic.write_json(path, {"x": 1})
    assert listing(tmp_path) == {"metrics.json": b'{\n  "x": 1\n}\n'}


def test_npz_is_written_under_exactly_the_name_given(tmp_path):
    atomic.write_npz(tmp_path / "trajectory", a=np.zeros(3))  # np.savez would add ".npz"
    assert list(listing(tmp_path)) == ["trajectory"]
    with np.load(tmp_path / "trajectory") as z:
        np.testing.assert_array_equal(z["a"], np.zeros(3))


def test_json_refuses_nan_before_touching_the_disk(tmp_path):
    with pytest.raises(ValueError):
        atomic.write_json(tmp_path / "metrics.json", {"x": float("nan")})
    assert listing(tmp_path) == {}


def test_missing_folders_are_made(tmp_path):
    atomic.write_bytes(tmp_path / "a" / "b" / "c.bin", b"1")
    assert listing(tmp_path) == {"a/b/c.bin": b"1"}


# --- a run directory -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def result():
    return swarmnav.run(parse_scenario(yaml.safe_load(SMALL)), threads=1, progress=False)


def test_save_on_a_full_disk_leaves_no_run(tmp_path, result, full_disk):
    out = tmp_path / "run"
    full_disk()
    with pytest.raises(OutputError):
        result.save(out)
    assert listing(tmp_path) == {}


def test_save_failing_at_the_last_file_leaves_no_complete_looking_run(tmp_path, result, full_disk):
    out = tmp_path / "run"
    full_disk("metrics.json")
    with pytest.raises(OutputError, match="metrics.json"):
        result.save(out)
    files = listing(out)
    assert "metrics.json" not in files  # metrics.json marks a complete run
    assert not [name for name in files if name.startswith(".")]
    with pytest.raises(FileNotFoundError, match="not a swarmnav run directory"):
        swarmnav.load_run(out)


def test_failed_save_over_an_old_run_keeps_the_old_run_whole(tmp_path, result, full_disk):
    """A failed save must leave the previous run as it was, not the new trajectory beside the
    old metrics (load_run would then pair one run's metrics with another run's positions)."""
    out = tmp_path / "run"
    old = swarmnav.run(parse_scenario(yaml.safe_load(SMALL.replace("duration: 1.5", "duration: 0.9"))),
                       threads=1, progress=False)
    old.save(out)
    before = listing(out)
    full_disk("metrics.json")
    with pytest.raises(OutputError):
        result.save(out)
    after = listing(out)
    changed = sorted(name for name in before.keys() | after.keys() if before.get(name) != after.get(name))
    assert not changed, (
        f"a failed save replaced {changed} of the previous run: its metrics.json now sits beside another "
        "run's files (stage every file first, then rename them, metrics.json last)"
    )


# --- the CLI ---------------------------------------------------------------------------------


@pytest.fixture
def scenario_file(tmp_path) -> Path:
    path = tmp_path / "small.yaml"
    path.write_text(SMALL)
    return path


def test_cli_full_disk_is_one_line_and_exit_1(tmp_path, scenario_file, full_disk, capsys):
    out = tmp_path / "out"
    full_disk()
    assert cli.main(["run", str(scenario_file), "--out", str(out), "--quiet"]) == cli.EXIT_FAILED
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        f"swarmnav: error: cannot write {out / 'trajectory.npz'}: {ENOSPC_TEXT}; "
        "free some space or choose another --out"
    ]
    assert listing(out) == {}


def test_cli_full_disk_keeps_the_previous_outputs(tmp_path, scenario_file, full_disk, capsys):
    out = tmp_path / "out"
    assert cli.main(["run", str(scenario_file), "--out", str(out), "--quiet"]) == cli.EXIT_OK
    before = listing(out)
    assert {"metrics.json", "scenario.json", "trajectory.npz", "trajectories.png"} <= set(before)
    capsys.readouterr()
    full_disk()
    assert cli.main(["run", str(scenario_file), "--out", str(out), "--quiet", "--set", "world.seed=3"]) == 1
    assert "No space left on device" in capsys.readouterr().err
    assert listing(out) == before


def test_cli_picture_on_a_full_disk(tmp_path, scenario_file, full_disk, capsys):
    out = tmp_path / "out"
    full_disk("trajectories.png")
    assert cli.main(["run", str(scenario_file), "--out", str(out), "--quiet"]) == cli.EXIT_FAILED
    err = capsys.readouterr().err
    assert err.splitlines() == [f"swarmnav: error: cannot write {out / 'trajectories.png'}: {ENOSPC_TEXT}; "
                                "free some space or choose another --out"]
    files = listing(out)
    assert sorted(files) == ["metrics.json", "scenario.json", "trajectory.npz"]  # the run itself is complete
    assert json.loads(files["metrics.json"])["interrupted"] is False


def test_cli_out_naming_a_file_is_a_clean_error(tmp_path, scenario_file, capsys):
    out = tmp_path / "taken"
    out.write_text("not a folder")
    assert cli.main(["run", str(scenario_file), "--out", str(out), "--quiet", "--no-plot"]) == cli.EXIT_FAILED
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("swarmnav: error: ") and "Traceback" not in err
    assert out.read_text() == "not a folder"



@pytest.mark.parametrize("below", [False, True])
@pytest.mark.parametrize("command", ["run", "sweep"])
def test_cli_out_at_or_below_a_file_says_so_in_words(tmp_path, scenario_file, capsys, command, below):
    taken = tmp_path / "somefile.txt"
    taken.write_text("not a folder")
    out = taken / "run" if below else taken
    if command == "run":
        argv = ["run", str(scenario_file), "--out", str(out), "--quiet", "--no-plot"]
    else:
        spec = tmp_path / "sweep.yaml"
        spec.write_text(json.dumps({"scenarios": [str(scenario_file)], "seeds": 1}))
        argv = ["sweep", str(spec), "--out", str(out), "--workers", "0", "--quiet"]
    assert cli.main(argv) == cli.EXIT_FAILED
    assert capsys.readouterr().err.splitlines() == [
        f"swarmnav: error: --out {out}: {taken} is a file, not a folder; choose another --out"]
    assert taken.read_text() == "not a folder"


def test_cli_picture_out_below_a_file_says_so_in_words(tmp_path, scenario_file, capsys):
    run = tmp_path / "run"
    assert cli.main(["run", str(scenario_file), "--out", str(run), "--quiet", "--no-plot"]) == cli.EXIT_OK
    taken = tmp_path / "somefile.txt"
    taken.write_text("not a folder")
    assert cli.main(["plot", str(run), "--out", str(taken / "t.png")]) == cli.EXIT_FAILED
    assert capsys.readouterr().err.splitlines() == [
        f"swarmnav: error: cannot write {taken / 't.png'}: {taken} is a file, not a folder; choose another --out"]


@pytest.mark.parametrize("exc,line", [
    (FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), "runs/x"), "runs/x: No such file or directory"),
    (OSError(errno.EIO, os.strerror(errno.EIO)), os.strerror(errno.EIO)),
    (OSError("[Errno 5] a message that quotes one"), "a message that quotes one"),
])
def test_cli_prints_no_errno_prefix_for_any_os_error(monkeypatch, capsys, exc, line):
    def fail(args):
        raise exc

    monkeypatch.setattr(cli.runs, "cmd_validate", fail)  # build_parser() registers it anew
    assert cli.main(["validate", "x.yaml"]) == cli.EXIT_FAILED
    assert capsys.readouterr().err.splitlines() == [f"swarmnav: error: {line}"]


# --- what a successful command writes and says (issue 2: CLI exit codes and outputs) -------------

SPEC_METRICS = {"scenario", "robots", "arrived", "success", "collisions", "time_to_goal", "min_clearance",
                "steps", "sim_time", "wall_time"}  # fmt: skip


def test_cli_validate_ok_says_what_it_checked_and_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = REPO / "scenarios" / "paper-wall.yaml"
    assert cli.main(["validate", str(path)]) == cli.EXIT_OK
    captured = capsys.readouterr()
    # the estimate: 4,001 frames x (9 x 32 + 8) B, twice (engine and result) = 2.26 MiB, plus 9 robots
    assert re.fullmatch(r"ok: paper-wall: 9 robots in 1 group\(s\), 3 obstacle\(s\), 120 s at dt 0.03 s; "
                        r"about 2 MiB of memory and \d+\.\d s on one core \(rough\)\n", captured.out), captured.out
    assert captured.err == ""
    assert listing(tmp_path) == {}


def test_cli_run_writes_the_run_directory(tmp_path, scenario_file, capsys):
    out = tmp_path / "out"
    code = cli.main(["run", str(scenario_file), "--out", str(out), "--set", "world.seed=7", "--threads", "1"])
    assert code == cli.EXIT_OK
    captured = capsys.readouterr()
    metrics = json.loads((out / "metrics.json").read_text())
    assert SPEC_METRICS <= set(metrics)
    assert set(metrics["collisions"]) == {"robot_robot", "robot_obstacle"}
    assert set(metrics["time_to_goal"]) == {"mean", "max"} and set(metrics["min_clearance"]) == {"robot_robot", "robot_obstacle"}
    assert metrics["scenario"] == "outputs" and metrics["robots"] == 3 and metrics["seed"] == 7
    assert metrics["interrupted"] is False and metrics["threads"] == 1
    assert metrics["sim_time"] == pytest.approx(metrics["steps"] * 0.03)
    with np.load(out / "trajectory.npz") as z:
        assert z["positions"].shape == (metrics["steps"] + 1, 3, 2)
        assert z["arrival_step"].shape == (3,)
    assert json.loads((out / "scenario.json").read_text())["world"]["seed"] == 7  # the override is recorded
    assert (out / "trajectories.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert captured.out.startswith("outputs: ") and " arrived" in captured.out and captured.out.count("\n") == 1
    assert "Traceback" not in captured.err
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_cli_run_without_plot(tmp_path, scenario_file, capsys):
    out = tmp_path / "out"
    assert cli.main(["run", str(scenario_file), "--out", str(out), "--no-plot", "--quiet"]) == cli.EXIT_OK
    assert capsys.readouterr().out == ""  # --quiet: no summary line
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json", "scenario.json", "trajectory.npz"]


def test_cli_demo_writes_one_folder_per_scenario_and_a_summary(tmp_path, scenario_file, capsys):
    out = tmp_path / "demo"
    assert cli.main(["demo", str(scenario_file), "--out", str(out)]) == cli.EXIT_OK
    assert (out / "small" / "metrics.json").is_file() and (out / "small" / "trajectories.png").is_file()
    summary = (out / "summary.md").read_text()
    assert summary.startswith("| scenario | robots |") and "| outputs | 3 |" in summary


def test_cli_params_lists_the_controller_parameters(capsys):
    assert cli.main(["params", "--json"]) == cli.EXIT_OK
    params = json.loads(capsys.readouterr().out)
    assert {"u_max", "d_formation", "c1"} <= {p["name"] for p in params}


def test_module_entry_point_in_a_real_process(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "swarmnav", "validate", str(REPO / "scenarios" / "open-field.yaml")],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("ok: open-field: 9 robots")
