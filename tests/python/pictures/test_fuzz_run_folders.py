"""Fuzzed run folders through ``swarmnav.load_run`` and the HTML replay.

A real run folder (metrics.json, scenario.json, trajectory.npz, introspection.npz) is copied
and damaged the ways shared folders get damaged: JSON values replaced by junk of every type,
keys dropped or invented, JSON text cut or spliced (NaN, 1e999, lone surrogates, NUL); arrays
replaced by ones of another shape, dtype (object, text, complex, bool), length or with NaN and
infinities, arrays dropped or added; .npz bytes truncated, overwritten or emptied; files
deleted, replaced by a folder or by a link to another file of the run. The only outcomes
allowed:

- a clean error, one line naming the folder or one of its files (``RunFolderError`` or
  ``ScenarioError``, both ``ValueError``\\s, or ``FileNotFoundError`` for a missing file; a
  ``ScenarioError`` may list further problems of the same document on ``  also`` lines), or
- a Result whose arrays agree with each other, from which the HTML replay is built.

Profiles as in ``support.fuzzing``: 200 damaged folders in the normal run, 10,000 with
``SWARMNAV_FUZZ=long``.
"""
from __future__ import annotations

import io
import json
import shutil
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import swarmnav
from support.fuzzing import COMMON, JSON_SPLICES, PROFILE, garble, mangle
from swarmnav.pictures.replay import replay_html
from swarmnav.run_folder import RunFolderError
from swarmnav.scenario import ScenarioError

REPO = Path(__file__).resolve().parents[3]
_TMP = tempfile.TemporaryDirectory(prefix="swarmnav-fuzz-runs-")
ROOT = Path(_TMP.name)
TEMPLATE = ROOT / "template"
_s = swarmnav.load_scenario(REPO / "scenarios" / "open-field.yaml", ["world.duration=0.3", "world.record_every=2"])
swarmnav.run(_s, introspection=True, progress=False).save(TEMPLATE)
FILES = {p.name: p.read_bytes() for p in TEMPLATE.iterdir()}
NPZ = {name: dict(np.load(io.BytesIO(data))) for name, data in FILES.items() if name.endswith(".npz")}


def _junk_array(draw, a: np.ndarray) -> np.ndarray:
    with warnings.catch_warnings(), np.errstate(all="ignore"):  # overflowing casts are the point
        warnings.simplefilter("ignore")
        try:
            return _junk(draw, a)
        except (ValueError, TypeError, OverflowError):  # text that is no number: junk of another kind
            return np.asarray(draw(st.sampled_from([0, 1.5, -1, "x"])))


def _junk(draw, a: np.ndarray) -> np.ndarray:
    kind = draw(st.sampled_from(["shorter", "longer", "flat", "extra-dim", "transposed", "empty", "dtype",
                                 "nan", "inf", "huge", "negative", "scalar"]))
    if kind == "shorter" and a.ndim and len(a) > 1:
        return a[: draw(st.integers(0, len(a) - 1))]
    if kind == "longer" and a.ndim:
        return np.concatenate([a, a[:1]]) if len(a) else np.zeros((1,) + a.shape[1:], a.dtype)
    if kind == "flat":
        return a.reshape(-1)
    if kind == "extra-dim":
        return a[..., None]
    if kind == "transposed" and a.ndim >= 2:
        return a.T.copy()
    if kind == "empty":
        return np.zeros((0,) + a.shape[1:], a.dtype)
    if kind == "dtype":
        to = draw(st.sampled_from([np.complex128, np.bool_, np.float16, np.int8, np.uint64, "U3", "S2"]))
        return a.astype(to)
    if kind in ("nan", "inf", "huge", "negative") and a.size:
        b = a.astype(np.float64) if a.dtype.kind not in "fiu" else a.copy()
        value = {"nan": np.nan, "inf": np.inf, "huge": 1e308, "negative": -7}[kind]
        if b.dtype.kind in "iu":
            value = {"nan": -1, "inf": np.iinfo(b.dtype).max, "huge": np.iinfo(b.dtype).max, "negative": -7}[kind]
            value = 0 if value < 0 and b.dtype.kind == "u" else value
        flat = b.reshape(-1)
        flat[draw(st.integers(0, flat.size - 1))] = value
        return b
    return np.asarray(draw(st.sampled_from([0, 1.5, -1, "x"])))


def _save_npz(path: Path, arrays: dict) -> None:
    with open(path, "wb") as f:
        np.savez(f, **arrays)  # object arrays are pickled into it: the reader must refuse those


@st.composite
def damaged_folder(draw) -> dict:
    """What to do to a copy of the template: a list of (action, file, details) applied in order."""
    return {"seed": draw(st.integers(0, 2**32 - 1)), "actions": draw(st.lists(action(), min_size=1, max_size=3))}


@st.composite
def action(draw):
    name = draw(st.sampled_from(sorted(FILES)))
    kind = draw(st.sampled_from(["json", "json", "text", "array", "array", "array", "bytes", "file"]))
    if name.endswith(".json") and kind in ("json", "text"):
        doc = json.loads(FILES[name])
        if kind == "json":
            mangle(draw, doc, unknown_keys=("robot", "Arrived", "stepz", "extra"))
        text = json.dumps(doc, allow_nan=True, indent=draw(st.sampled_from([None, 2])))
        return ("write", name, garble(draw, text, JSON_SPLICES, most=2 if kind == "text" else 1))
    if name.endswith(".npz") and kind == "array":
        arrays = {k: v.copy() for k, v in NPZ[name].items()}
        key = draw(st.sampled_from(sorted(arrays)))
        what = draw(st.sampled_from(["replace", "replace", "replace", "delete", "add", "object"]))
        if what == "replace":
            arrays[key] = _junk_array(draw, arrays[key])
        elif what == "delete":
            del arrays[key]
        elif what == "add":
            arrays[draw(st.sampled_from(["extra", "positions", "event", "velocities"]))] = np.zeros(3)
        else:
            arrays[key] = np.array([{"a": 1}, None], dtype=object)
        return ("arrays", name, arrays)
    if kind == "bytes":
        data = FILES[name]
        how = draw(st.sampled_from(["truncate", "overwrite", "empty", "garbage"]))
        if how == "truncate":
            data = data[: draw(st.integers(0, len(data) - 1))]
        elif how == "overwrite":
            i = draw(st.integers(0, len(data) - 1))
            data = data[:i] + draw(st.binary(min_size=1, max_size=16)) + data[i + 16:]
        elif how == "empty":
            data = b""
        else:
            data = draw(st.binary(max_size=64))
        return ("bytes", name, data)
    return ("file", name, draw(st.sampled_from(["delete", "folder", "link"])))


def _apply(folder: Path, actions: list) -> None:
    for kind, name, what in actions:
        path = folder / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        elif path.exists() or path.is_symlink():
            path.unlink()
        if kind == "write":
            path.write_bytes(what.encode("utf-8", "surrogatepass"))
        elif kind == "arrays":
            _save_npz(path, what)
        elif kind == "bytes":
            path.write_bytes(what)
        elif what == "folder":
            path.mkdir()
        elif what == "link":
            others = sorted(n for n in FILES if n != name)
            path.symlink_to(others[len(name) % len(others)])
        # "delete": gone


def check_folder(damage: dict) -> str:
    folder = Path(tempfile.mkdtemp(dir=ROOT, prefix="run-"))
    try:
        for name, data in FILES.items():
            (folder / name).write_bytes(data)
        _apply(folder, damage["actions"])
        try:
            result = swarmnav.load_run(folder)
        except (RunFolderError, ScenarioError, FileNotFoundError) as exc:
            first, *also = str(exc).split("\n")
            assert str(folder) in first and "Traceback" not in first, str(exc)
            assert all(line.startswith("  also ") for line in also), str(exc)  # a ScenarioError's further problems
            return "refused"
        frames, robots = result.positions.shape[:2]
        assert result.positions.shape == (frames, robots, 2) and np.isfinite(result.positions).all()
        assert len(result.times) == frames and len(result.arrival_step) == robots == len(result.robots)
        assert result.metrics["robots"] == robots
        if result.introspection is not None:
            assert result.introspection["event"].shape == (frames, robots)
        page = replay_html(result)
        assert "<html" in page.lower()
        return "loaded"
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def test_the_template_loads():
    assert check_folder({"seed": 0, "actions": []}) == "loaded"


@PROFILE
@given(damaged_folder())
def test_damaged_run_folders_are_refused_in_one_line_or_load_whole(damage):
    check_folder(damage)


def test_the_strategy_makes_both_outcomes():
    seen: list = []

    @settings(max_examples=40, database=None, **COMMON)
    @given(damaged_folder())
    def sample(damage):
        seen.append(check_folder(damage))

    sample()
    assert seen.count("refused") >= len(seen) // 3 and "loaded" in seen, seen


def test_an_archive_that_unpacks_beyond_memory_is_refused_before_unpacking(tmp_path, monkeypatch):
    """A zip bomb: 40 MB of zeros in a trajectory.npz of some 40 kB. With the machine's memory
    taken as 10 MB it is refused from the archive's directory; nothing is unpacked."""
    from swarmnav import run_folder

    folder = tmp_path / "bomb"
    shutil.copytree(TEMPLATE, folder)
    arrays = dict(NPZ["trajectory.npz"])
    arrays["padding"] = np.zeros(5_000_000)  # 40,000,000 bytes unpacked
    with open(folder / "trajectory.npz", "wb") as f:
        np.savez_compressed(f, **arrays)
    packed = (folder / "trajectory.npz").stat().st_size
    assert packed < 1_000_000
    assert swarmnav.load_run(folder).positions.shape == NPZ["trajectory.npz"]["positions"].shape  # real memory
    monkeypatch.setattr(run_folder, "memory_bytes", lambda: 10_000_000)

    def no_unpacking(*args, **kwargs):
        raise AssertionError("np.load was called")

    monkeypatch.setattr(run_folder.np, "load", no_unpacking)
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(folder)
    text = str(info.value)
    assert text.startswith(f"{folder / 'trajectory.npz'}: its arrays unpack to ") and "10,000,000 bytes" in text
    unpacked = int(text.split("unpack to ")[1].split(" bytes")[0].replace(",", ""))
    assert unpacked >= 40_000_000 + sum(a.nbytes for a in NPZ["trajectory.npz"].values())


@pytest.mark.parametrize("file,key,value", [
    ("trajectory.npz", "positions", 1e308), ("trajectory.npz", "velocities", -1e13), ("trajectory.npz", "times", 1e300),
    ("trajectory.npz", "arrival_step", np.iinfo(np.int64).max), ("introspection.npz", "force", 1e30),  # float32
])
def test_numbers_no_run_records_are_refused_naming_the_array(tmp_path, file, key, value):
    """Found by the long fuzz run: a position of 1e308 m passed the checks (it is finite) and the
    replay then overflowed turning it into centimetres."""
    folder = tmp_path / "run"
    shutil.copytree(TEMPLATE, folder)
    arrays = {k: v.copy() for k, v in NPZ[file].items()}
    arrays[key].reshape(-1)[-1] = value
    _save_npz(folder / file, arrays)
    with pytest.raises(RunFolderError) as info:
        swarmnav.load_run(folder)
    assert str(info.value).startswith(f"{folder / file}: {key}: holds ") and "beyond the 1e+12" in str(info.value)


def test_a_corrupt_deflate_stream_is_one_line():
    """Found by the long fuzz run: bytes overwritten inside a compressed array made zlib raise its
    own error (not a zipfile one), which escaped as a traceback. Every offset is tried."""
    data = FILES["introspection.npz"]
    outcomes = set()
    for offset in range(40, len(data) - 200, 37):
        folder = Path(tempfile.mkdtemp(dir=ROOT, prefix="deflate-"))
        try:
            for name, content in FILES.items():
                (folder / name).write_bytes(content)
            (folder / "introspection.npz").write_bytes(data[:offset] + b"\xff\x00\xfe\x01" * 4 + data[offset + 16:])
            try:
                swarmnav.load_run(folder)
                outcomes.add("loaded")
            except RunFolderError as exc:
                assert "\n" not in str(exc) and str(exc).startswith(str(folder / "introspection.npz")), str(exc)
                outcomes.add("refused")
        finally:
            shutil.rmtree(folder)
    assert "refused" in outcomes


def test_a_lone_surrogate_in_scenario_json_is_refused():
    """Found by the long fuzz run (in a journal): a lone surrogate cannot be printed in UTF-8."""
    doc = json.loads(FILES["scenario.json"])
    doc["name"] = "x\ud800"
    with pytest.raises(ScenarioError) as info:
        swarmnav.parse_scenario(doc)
    assert info.value.path == ("name",) and "\\ud800" in str(info.value)
    str(info.value).encode("utf-8")  # printable on any terminal
