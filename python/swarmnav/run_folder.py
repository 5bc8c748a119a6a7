"""Reading a run folder back, trusting nothing in it.

Run folders are shared between people and may be damaged (a truncated copy, a disk that filled
up) or made by hand. Every file is checked before anything uses it: ``metrics.json`` against the
types ``compose_metrics`` writes, the arrays of ``trajectory.npz`` and ``introspection.npz`` for
their shapes, dtypes and finiteness, and both against the scenario and against each other (one
frame count, one robot count). A problem raises ``RunFolderError`` (a ``ValueError``) with one
line: ``"<folder>/<file>: <key>: <what is wrong>"``.
"""
from __future__ import annotations

import json
import math
import os
import zipfile
import zlib
from pathlib import Path
from typing import Optional

import numpy as np

RUN_FILES = ("metrics.json", "scenario.json", "trajectory.npz")
#: What marks a folder as a sweep's (``swarmnav sweep``, ``study``): its journal and manifest
#: (``swarmnav.sweeps.JOURNAL`` and ``MANIFEST``, not imported: that would load the sweep machinery
#: into every run) and its tables.
SWEEP_FILES = ("rows.jsonl", "sweep.json", "results.parquet", "results.csv")
MAX_JSON_BYTES = 64 * 1024 * 1024
#: No recorded number is larger (the world holds ±1e6 m, the engine counts 2**31 steps); larger
#: ones would overflow the pictures' fixed-point arithmetic (centimetres as 64-bit integers).
MAX_MAGNITUDE = 1e12  # metrics.json / scenario.json: far more than any run writes


class RunFolderError(ValueError):
    """A run folder's file is missing, damaged or disagrees with the rest of the folder."""

    def __init__(self, path, key: Optional[str], reason: str):
        self.path, self.key, self.reason = Path(path), key, reason
        super().__init__(f"{path}: {key + ': ' if key else ''}{reason}")


def present(folder, names) -> list:
    """Those of ``names`` that are files in ``folder``: a run and a sweep never share a folder
    (``swarmnav run`` refuses a folder with ``SWEEP_FILES``, ``swarmnav sweep`` one with a run's
    metrics.json or trajectory.npz): one would read the other's files as its own."""
    return [name for name in names if (Path(folder) / name).is_file()]


# --- metrics.json -------------------------------------------------------------------------

def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v) -> bool:
    return (isinstance(v, (int, float)) and not isinstance(v, bool)) and math.isfinite(v)


def _count(v) -> bool:
    return _is_int(v) and v >= 0


def _num_or_none(v) -> bool:
    return v is None or _is_num(v)


def _int_or_none(v) -> bool:
    return v is None or _is_int(v)


# key: (check, what it must be, required)
_METRICS = {
    "scenario": (lambda v: isinstance(v, str), "text", True),
    "robots": (_count, "an integer >= 0", True),
    "arrived": (_count, "an integer >= 0", True),
    "success": (lambda v: isinstance(v, bool), "true or false", True),
    "steps": (_count, "an integer >= 0", True),
    "sim_time": (lambda v: _is_num(v) and v >= 0, "a finite number >= 0", True),
    "wall_time": (_num_or_none, "a finite number or null", False),
    "interrupted": (lambda v: isinstance(v, bool), "true or false", False),
    "seed": (_int_or_none, "an integer or null", False),
    "threads": (_count, "an integer >= 0", False),
    "controller": (lambda v: isinstance(v, str), "text", False),
}
_PAIRS = {
    "collisions": (("robot_robot", "robot_obstacle"), _count, "an integer >= 0", True),
    "time_to_goal": (("mean", "max"), _num_or_none, "a finite number or null", False),
    "min_clearance": (("robot_robot", "robot_obstacle"), _num_or_none, "a finite number or null", False),
}


def check_metrics(m, source) -> dict:
    """``m`` (parsed metrics.json) if every key the product reads has its type, else RunFolderError."""
    if not isinstance(m, dict):
        raise RunFolderError(source, None, f"must be a JSON object (got {type(m).__name__})")
    for key, (ok, what, required) in _METRICS.items():
        if key not in m:
            if required:
                raise RunFolderError(source, key, "required key is missing")
            continue
        if not ok(m[key]):
            raise RunFolderError(source, key, f"must be {what} (got {_show(m[key])})")
    for key, (subkeys, ok, what, required) in _PAIRS.items():
        if key not in m:
            if required:
                raise RunFolderError(source, key, "required key is missing")
            continue
        if not isinstance(m[key], dict):
            raise RunFolderError(source, key, f"must be an object (got {_show(m[key])})")
        for sub in subkeys:
            if sub not in m[key] and required:
                raise RunFolderError(source, f"{key}.{sub}", "required key is missing")
            if sub in m[key] and not ok(m[key][sub]):
                raise RunFolderError(source, f"{key}.{sub}", f"must be {what} (got {_show(m[key][sub])})")
    if m["arrived"] > m["robots"]:
        raise RunFolderError(source, "arrived", f"more robots arrived ({m['arrived']}) than ran ({m['robots']})")
    groups = m.get("groups", [])
    if not isinstance(groups, list):
        raise RunFolderError(source, "groups", f"must be a list (got {_show(groups)})")
    for g, entry in enumerate(groups):
        if not isinstance(entry, dict):
            raise RunFolderError(source, f"groups[{g}]", f"must be an object (got {_show(entry)})")
        if not isinstance(entry.get("name"), str):
            raise RunFolderError(source, f"groups[{g}].name", f"must be text (got {_show(entry.get('name'))})")
        for k in ("robots", "arrived"):
            if not _count(entry.get(k)):
                raise RunFolderError(source, f"groups[{g}].{k}", f"must be an integer >= 0 (got {_show(entry.get(k))})")
    return m


def _show(v) -> str:
    """A short, printable rendering of a bad value (no control characters, at most 40 chars)."""
    text = json.dumps(v, ensure_ascii=True, allow_nan=True) if not isinstance(v, bytes) else repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def read_json(path: Path, what: str):
    """Parsed JSON of a run file, or RunFolderError naming the file and the problem."""
    try:
        size = path.stat().st_size
        if size > MAX_JSON_BYTES:
            raise RunFolderError(path, None, f"{size:,} bytes, more than the {MAX_JSON_BYTES:,} a {what} may have")
        if size == 0:
            raise RunFolderError(path, None, "empty file (the run that wrote it did not finish)")
        text = path.read_bytes().decode("utf-8")
        return json.loads(text, parse_constant=_no_constant)
    except UnicodeDecodeError as exc:
        raise RunFolderError(path, None, f"not UTF-8 text (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise RunFolderError(path, None, f"not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    except RecursionError:
        raise RunFolderError(path, None, "nested too deeply") from None
    except OSError as exc:
        raise RunFolderError(path, None, f"cannot read: {exc.strerror or exc}") from None


def _no_constant(name):
    raise json.JSONDecodeError(f"{name} is not a number", name, 0)


# --- the arrays ---------------------------------------------------------------------------

def read_npz(path: Path) -> dict:
    """Every array of an .npz file (no pickled objects), or RunFolderError if it is damaged."""
    try:
        with open(path, "rb") as f:  # closed even when np.load fails
            _check_unpacked_size(f, path)
            z = np.load(f, allow_pickle=False)
            if not hasattr(z, "files"):
                raise ValueError("a single .npy array, not an .npz archive")
            with z:
                return {k: z[k] for k in z.files}
    except RunFolderError:  # a ValueError of its own, already one line
        raise
    except (zipfile.BadZipFile, EOFError, ValueError, KeyError, TypeError, zipfile.LargeZipFile, zlib.error) as exc:
        raise RunFolderError(path, None, f"damaged (truncated or not an .npz archive: {_one_line(exc)})") from None
    except OSError as exc:
        raise RunFolderError(path, None, f"cannot read: {exc.strerror or _one_line(exc)}") from None
    except MemoryError:
        raise RunFolderError(path, None, "an array is too large for memory") from None
    except Exception as exc:  # zipfile and numpy raise more kinds for damaged bytes (NotImplementedError, ...)
        raise RunFolderError(path, None, f"damaged ({type(exc).__name__}: {_one_line(exc)})") from None


def memory_bytes() -> int:
    """This machine's physical memory (0 when it cannot be told)."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return 0


def _check_unpacked_size(f, path: Path) -> None:
    """A compressed .npz can unpack to far more than its own size (zeros compress 1000:1): refuse
    one whose arrays would not fit in memory, from the archive's directory, before unpacking.
    The directory's sizes bound what is unpacked (zipfile reads no more than each entry says)."""
    if not zipfile.is_zipfile(f):
        f.seek(0)
        return  # np.load says what it is
    f.seek(0)
    with zipfile.ZipFile(f) as archive:
        unpacked = sum(info.file_size for info in archive.infolist())
    f.seek(0)
    memory = memory_bytes()
    if memory and unpacked > memory:
        raise RunFolderError(path, None, f"its arrays unpack to {unpacked:,} bytes, more than this machine's "
                                         f"{memory:,} bytes of memory (a damaged or hostile archive?)")


def _one_line(exc) -> str:
    return " ".join(str(exc).split())[:160] or type(exc).__name__


def _array(z: dict, path: Path, key: str, shape: tuple, kind: str, finite: bool = True) -> np.ndarray:
    """z[key] checked: its shape (None = any length), dtype kind ('f' float, 'i' integer) and finiteness."""
    if key not in z:
        raise RunFolderError(path, key, "array is missing")
    a = z[key]
    if a.ndim != len(shape) or any(want is not None and got != want for got, want in zip(a.shape, shape)):
        want = " x ".join("*" if s is None else str(s) for s in shape) or "a scalar"
        raise RunFolderError(path, key, f"has shape {tuple(a.shape)}, expected {want}")
    if kind == "f" and a.dtype.kind not in "fiu" or kind == "i" and a.dtype.kind not in "iu":
        raise RunFolderError(path, key, f"has dtype {a.dtype}, expected {'numbers' if kind == 'f' else 'integers'}")
    if finite and a.dtype.kind == "f" and not np.isfinite(a).all():
        raise RunFolderError(path, key, "holds NaN or infinite values")
    if a.dtype.kind in "fiu" and a.size and float(np.abs(a.astype(np.float64)).max()) > MAX_MAGNITUDE:
        raise RunFolderError(path, key, f"holds {float(np.abs(a.astype(np.float64)).max()):g}, beyond the "
                                        f"{MAX_MAGNITUDE:g} no run records (positions, speeds, times, steps)")
    return a


def check_trajectory(z: dict, path: Path, robots: int) -> dict:
    """trajectory.npz's arrays, checked against each other and the scenario's robot count."""
    pos = _array(z, path, "positions", (None, None, 2), "f")
    frames, n = pos.shape[:2]
    if n != robots:
        raise RunFolderError(path, "positions", f"holds {n} robots, the scenario has {robots}")
    if frames < 1:
        raise RunFolderError(path, "positions", "holds no frame (every run records at least its start)")
    times = _array(z, path, "times", (frames,), "f")
    if frames > 1 and not (np.diff(times) > 0).all():
        raise RunFolderError(path, "times", "frame times are not increasing")
    out = {"positions": pos, "times": times,
           "arrival_step": _array(z, path, "arrival_step", (n,), "i"),
           "collisions": _array(z, path, "collisions", (None, 4), "i")}
    if "velocities" in z:
        out["velocities"] = _array(z, path, "velocities", (frames, n, 2), "f")
    if "headings" in z:
        out["headings"] = _array(z, path, "headings", (frames, n), "f")
    return out


def check_introspection(z: dict, path: Path, frames: int, robots: int, default_signs=None) -> dict:
    """introspection.npz's arrays, with the trajectory's frame and robot counts. ``default_signs``:
    the term signs of a file written before they were saved (the controller kind's)."""
    names = z.get("event_names")
    if names is None or names.ndim != 1 or names.dtype.kind not in "US":
        raise RunFolderError(path, "event_names", "must be a list of names")
    event = _array(z, path, "event", (None, robots), "i")
    if event.shape[0] != frames:
        raise RunFolderError(path, "event", f"holds {event.shape[0]} frames, trajectory.npz holds {frames}: "
                                            "the two files are not of the same run")
    if event.size and (event.min() < 0 or event.max() >= len(names)):
        raise RunFolderError(path, "event", f"holds event numbers outside 0..{len(names) - 1}")
    terms = z.get("term_names")
    if terms is None or terms.ndim != 1 or (terms.size and terms.dtype.kind not in "US"):
        raise RunFolderError(path, "term_names", "must be a list of names (the controller's force terms)")
    t = len(terms)
    signs = _array(z, path, "term_signs", (t,), "f") if "term_signs" in z else default_signs
    if signs is None or len(signs) != t:
        raise RunFolderError(path, "term_signs", f"must hold one sign per force term ({t})")
    out = {"event": event, "event_names": names, "term_names": terms, "term_signs": np.asarray(signs, np.float64),
           "weights": _array(z, path, "weights", (frames, robots, t), "f"),
           "terms": _array(z, path, "terms", (frames, robots, t, 2), "f"),
           "force": _array(z, path, "force", (frames, robots, 2), "f")}
    return out


def check_steps(metrics: dict, times: np.ndarray, record_every: int, dt: float, folder: Path) -> None:
    """metrics.json's step count against the trajectory: the engine records the start and every
    ``record_every``-th state, so ``steps`` steps leave ``steps // record_every + 1`` frames, the
    last at ``(frames - 1) * record_every * dt`` s. Anything else is two runs in one folder."""
    steps, frames = metrics["steps"], len(times)
    expected = steps // record_every + 1
    if frames != expected:
        every = f" at world.record_every {record_every}" if record_every != 1 else ""
        raise RunFolderError(folder / "metrics.json", "steps",
                             f"says {steps:,} steps, which record {expected:,} frames{every}, but trajectory.npz "
                             f"holds {frames:,}: the files are not of the same run")
    last = (frames - 1) * record_every * dt
    if not math.isclose(float(times[-1]), last, rel_tol=1e-9, abs_tol=1e-9):
        raise RunFolderError(folder / "trajectory.npz", "times",
                             f"the last frame is at {float(times[-1]):g} s, but {steps:,} steps of world.dt {dt:g} s "
                             f"(metrics.json, scenario.json) end at {last:g} s: the files are not of the same run")


__all__ = ["RUN_FILES", "SWEEP_FILES", "RunFolderError", "check_introspection", "check_metrics", "check_steps",
           "check_trajectory", "present", "read_json", "read_npz"]
