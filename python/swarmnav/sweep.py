"""Parameter sweeps: many independent runs on a local process pool or a Dask cluster.

A sweep spec (YAML or a dict) names scenario files, seeds, and overrides to cross:

.. code-block:: yaml

    scenarios: [scenarios/paper-wall.yaml, scenarios/paper-c-shape.yaml]  # globs allowed
    seeds: 20                          # seeds 0..19, or an explicit list [3, 7, 11]
    grid:                              # optional: the full cross product of these overrides
      controller.d_formation: [3.0, 4.0]
      robot.rays: [16, 32]
    overrides:                         # optional: applied to every run
      groups.*.start.jitter: 0.3       # '*' = every entry of that list, per scenario
    variants:                          # optional: named override sets, crossed with the grid
      full: {}
      no_clustering: {controller.use_clustering: false}

Every run is one (scenario, variant, grid point, seed). Its seed is the spec's (set as
``world.seed``), so results depend neither on the number of workers nor on the order in
which runs finish. Precedence: the scenario file < ``overrides`` < the variant < the grid
point < the seed. Relative paths in a spec file are relative to the spec file's folder.

The output folder holds ``rows.jsonl`` (the journal: one JSON line per finished run,
flushed and fsynced as it arrives), ``sweep.json`` (the spec and the scenario files'
digests), and, rewritten atomically from the journal at the end and on interrupt,
``results.parquet``, ``results.csv``, ``summary.csv`` and ``summary.md``. ``resume=True``
runs only the keys missing from the journal.

A run's status is ``ok``, ``invalid`` (the overrides make the scenario invalid),
``diverged`` (the engine's NaN guard stopped it) or ``error`` (anything else, with its
message; also a run that killed its worker process).

>>> from swarmnav.sweep import sweep
>>> df = sweep({"scenarios": ["scenarios/open-field.yaml"], "seeds": 4,
...             "grid": {"controller.d_formation": [3.5, 4.0]}}, out="runs/demo-sweep")  # doctest: +SKIP
>>> df.groupby("controller.d_formation")["success"].mean()                             # doctest: +SKIP
"""
from __future__ import annotations

import collections
import concurrent.futures as cf
import contextlib
import csv
import dataclasses
import functools
import glob
import hashlib
import importlib.util
import io
import itertools
import json
import math
import multiprocessing
import os
import re
import signal
import socket
import sys
import types
import threading
import time
import traceback
from pathlib import Path
from typing import Any, Callable, Iterable, Optional, Sequence

import yaml

from . import atomic
from .runner import run
# The scenario loader's strict YAML reading (duplicate keys are errors) serves sweep specs too.
from .scenario import ScenarioError, _StrictLoader, _yaml_error_reason, parse_scenario

__all__ = [
    "JOURNAL",
    "RESULT_COLUMNS",
    "SweepAborted",
    "SweepError",
    "SweepInterrupted",
    "SweepSpec",
    "load_spec",
    "parse_spec",
    "plan",
    "read_journal",
    "results_table",
    "run_task",
    "summarize",
    "sweep",
    "wilson_interval",
]

JOURNAL = "rows.jsonl"
MANIFEST = "sweep.json"
STATUSES = ("ok", "invalid", "diverged", "error")
SPEC_KEYS = ("name", "description", "scenarios", "exclude", "seeds", "overrides", "grid", "variants")
DEFAULT_VARIANT = "default"
#: 95 % two-sided normal quantile, for the Wilson interval.
Z95 = 1.959963984540054

#: Columns every results table has, in order; the grid keys come after ``variant``.
KEY_COLUMNS = ("scenario", "variant")
RESULT_COLUMNS = (
    "seed", "status", "message", "success", "arrived", "robots",
    "collisions_robot_robot", "collisions_robot_obstacle", "time_to_goal_mean", "time_to_goal_max",
    "min_clearance_robot_robot", "min_clearance_robot_obstacle", "steps", "sim_time", "wall_time", "task_time",
)
_INT_COLUMNS = {"seed", "arrived", "robots", "collisions_robot_robot", "collisions_robot_obstacle", "steps"}
_FLOAT_COLUMNS = {"time_to_goal_mean", "time_to_goal_max", "min_clearance_robot_robot",
                  "min_clearance_robot_obstacle", "sim_time", "wall_time", "task_time"}


class SweepError(ScenarioError):
    """A sweep spec (or output folder) that cannot run: ``"<source>: <key.path>: <reason>"``."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) stopped the sweep; every finished row was kept. ``.table`` holds them."""


class SweepAborted(RuntimeError):
    """The executor failed (cluster gone, worker cannot import swarmnav); finished rows were kept."""


# --- the spec ---------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class ScenarioEntry:
    """One scenario file of a sweep, read once by the parent and shipped to the workers."""

    name: str
    source: str  # as the spec gave it (for messages and the run directory), never absolute
    doc: dict
    digest: str


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A validated sweep spec. ``variants`` always has at least one entry."""

    source: str
    name: str
    description: str
    scenarios: tuple
    seeds: tuple
    overrides: dict
    grid: dict
    variants: dict

    def to_dict(self) -> dict:
        return {"name": self.name, "description": self.description,
                "scenarios": [s.source for s in self.scenarios], "seeds": list(self.seeds),
                "overrides": self.overrides, "grid": self.grid, "variants": self.variants}


@dataclasses.dataclass(frozen=True)
class Run:
    """One planned run: its place in the plan, its journal key, and the task a worker runs."""

    index: int
    key: str
    labels: dict  # scenario, variant, grid values, seed: the row's leading columns
    task: dict


_KEY_PART = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*|\d+|\*")


def _normal_key(key: Any, source: str, where: tuple) -> str:
    """``'groups[0].start.jitter'`` -> ``'groups.0.start.jitter'``; rejects what cannot be a key path."""
    if not isinstance(key, str) or not key.strip():
        raise SweepError(source, where, f"a key path must be text like controller.d_formation (got {key!r})")
    text = re.sub(r"\[(\d+|\*)\]", r".\1", key.strip())
    parts = text.split(".")
    if not all(_KEY_PART.fullmatch(p) for p in parts) or not re.match(r"[A-Za-z_]", parts[0]):
        raise SweepError(source, where, f"{key!r} is not a key path (write e.g. controller.d_formation, "
                                        f"groups.0.count or groups.*.start.jitter)")
    if parts[:2] == ["world", "seed"]:
        raise SweepError(source, where, "world.seed comes from the spec's seeds:, it cannot be overridden")
    return ".".join(parts)


def _plain_value(value: Any, source: str, where: tuple) -> Any:
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, list):
        return [_plain_value(v, source, where) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain_value(v, source, where) for k, v in value.items()}
    raise SweepError(source, where, f"values must be numbers, text, true/false, lists or mappings "
                                    f"(got {type(value).__name__}: {value!r}; quote it to pass text)")


def _override_map(value: Any, source: str, where: tuple) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SweepError(source, where, f"must be a mapping of KEY.PATH: VALUE (got {type(value).__name__})")
    out: dict = {}
    for k, v in value.items():
        key = _normal_key(k, source, where + (str(k),))
        if key in out:
            raise SweepError(source, where + (str(k),), f"the key path {key} is given twice")
        out[key] = _plain_value(v, source, where + (str(k),))
    return out


def _seeds(value: Any, source: str) -> tuple:
    where = ("seeds",)
    if isinstance(value, bool) or value is None:
        raise SweepError(source, where, f"must be a count (seeds 0..N-1) or a list of seeds (got {value!r})")
    if isinstance(value, int):
        if value < 1:
            raise SweepError(source, where, f"must be at least 1 (got {value})")
        return tuple(range(value))
    if isinstance(value, list):
        if not value:
            raise SweepError(source, where, "needs at least one seed")
        for i, s in enumerate(value):
            if isinstance(s, bool) or not isinstance(s, int) or s < 0:
                raise SweepError(source, where + (i,), f"a seed is an integer >= 0 (got {s!r})")
        dupes = sorted({s for s in value if value.count(s) > 1})
        if dupes:
            raise SweepError(source, where, f"seeds given twice: {', '.join(map(str, dupes))}")
        return tuple(value)
    hint = " (YAML 1.1 reads 1e3 as text: write 1000)" if isinstance(value, str) else ""
    raise SweepError(source, where, f"must be a count or a list of seeds (got {value!r}){hint}")


def _expand_paths(entries: Any, base: Path, source: str, key: str) -> list:
    """(path, as shown, index in the spec's list) for a list of file names and glob patterns."""
    if isinstance(entries, str):
        entries = [entries]
    if not isinstance(entries, list) or (key == "scenarios" and not entries):
        raise SweepError(source, (key,), "must be a list of scenario files (glob patterns allowed)")
    out = []
    for i, entry in enumerate(entries):
        if not isinstance(entry, str) or not entry.strip():
            raise SweepError(source, (key, i), f"must be a file name or a glob pattern (got {entry!r})")
        path = Path(entry)
        full = path if path.is_absolute() else base / path
        if glob.has_magic(entry):
            matches = sorted(glob.glob(str(full)))
            if not matches and key == "scenarios":
                raise SweepError(source, (key, i), f"the pattern {entry!r} matches no file "
                                                   f"(paths are relative to the spec's folder {base})")
            shown = [m if path.is_absolute() else os.path.relpath(m, base) if base != Path(".") else m
                     for m in matches]
            out += [(Path(m), s, i) for m, s in zip(matches, shown)]
        else:
            if key == "scenarios" and not full.is_file():
                raise SweepError(source, (key, i), f"no such scenario file: {full} "
                                                   f"(paths are relative to the spec's folder)")
            out.append((full, entry, i))
    return out


def _read_scenario(path: Path, shown: str, source: str, where: tuple) -> ScenarioEntry:
    try:
        data = path.read_bytes()
        doc = yaml.load(data.decode("utf-8"), Loader=_StrictLoader)
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(source, where, f"cannot read {shown}: {exc}") from None
    except yaml.YAMLError as exc:
        raise SweepError(source, where, f"{shown}: {_yaml_error_reason(exc)}") from None
    try:  # fail now, not once per run, when the file itself is broken
        scenario = parse_scenario(doc, source=shown)
    except ScenarioError as exc:
        raise SweepError(source, where, f"the scenario does not load: {exc}") from None
    return ScenarioEntry(name=scenario.name, source=shown, doc=doc, digest=hashlib.sha256(data).hexdigest())


def parse_spec(doc: Any, source: str = "<spec>", base: str | os.PathLike = ".") -> SweepSpec:
    """Validates a sweep spec (a dict as read from YAML); relative paths are taken from ``base``.

    >>> spec = parse_spec({"scenarios": ["scenarios/open-field.yaml"], "seeds": 3})  # doctest: +SKIP
    >>> spec.seeds, [s.name for s in spec.scenarios]                                  # doctest: +SKIP
    ((0, 1, 2), ['open-field'])
    """
    source = str(source)
    base = Path(base)
    if not isinstance(doc, dict):
        raise SweepError(source, (), "a sweep spec is a mapping with scenarios:, seeds: and optionally "
                                     f"grid:, overrides:, variants: (got {type(doc).__name__})")
    for key in doc:
        if key not in SPEC_KEYS:
            import difflib

            close = difflib.get_close_matches(str(key), SPEC_KEYS, n=1)
            hint = f"did you mean {close[0]!r}?" if close else f"allowed: {', '.join(SPEC_KEYS)}"
            raise SweepError(source, (str(key),), f"unknown key {key!r}; {hint}")
    for key in ("scenarios", "seeds"):
        if key not in doc:
            raise SweepError(source, (key,), "is required")
    for key in ("name", "description"):
        if key in doc and not isinstance(doc[key], str):
            raise SweepError(source, (key,), f"must be text (got {doc[key]!r})")

    excluded = {p.resolve() for p, _, _ in _expand_paths(doc.get("exclude") or [], base, source, "exclude")}
    scenarios, seen = [], {}
    for path, shown, i in _expand_paths(doc["scenarios"], base, source, "scenarios"):
        if path.resolve() in excluded or path.resolve() in {p for p in seen.values()}:
            continue
        entry = _read_scenario(path, shown, source, ("scenarios", i))
        if entry.name in seen:
            raise SweepError(source, ("scenarios", i), f"{shown} and another file are both named {entry.name!r}; "
                                                       "a sweep tells scenarios apart by name")
        seen[entry.name] = path.resolve()
        scenarios.append(entry)
    if not scenarios:
        raise SweepError(source, ("scenarios",), "no scenario left after exclude:")

    seeds = _seeds(doc["seeds"], source)
    overrides = _override_map(doc.get("overrides"), source, ("overrides",))

    grid_doc = doc.get("grid") or {}
    if not isinstance(grid_doc, dict):
        raise SweepError(source, ("grid",), f"must be a mapping of KEY.PATH: [values] (got {type(grid_doc).__name__})")
    grid: dict = {}
    reserved = set(KEY_COLUMNS) | set(RESULT_COLUMNS)
    for k, values in grid_doc.items():
        key = _normal_key(k, source, ("grid", str(k)))
        if key in grid:
            raise SweepError(source, ("grid", str(k)), f"the key path {key} is given twice")
        if key in reserved:
            raise SweepError(source, ("grid", str(k)), f"{key!r} is a column of the results table; "
                                                       "it cannot be a grid key")
        if "*" in key.split("."):
            raise SweepError(source, ("grid", str(k)), "'*' is allowed in overrides: and variants:, "
                                                       "not in grid keys (they name a column)")
        if not isinstance(values, list) or not values:
            raise SweepError(source, ("grid", str(k)), f"needs a non-empty list of values (got {values!r})")
        values = [_plain_value(v, source, ("grid", str(k))) for v in values]
        dupes = [v for i, v in enumerate(values) if v in values[:i]]
        if dupes:
            raise SweepError(source, ("grid", str(k)), f"the value {dupes[0]!r} is given twice")
        grid[key] = values

    variants_doc = doc.get("variants")
    if variants_doc is None:
        variants = {DEFAULT_VARIANT: {}}
    else:
        if not isinstance(variants_doc, dict) or not variants_doc:
            raise SweepError(source, ("variants",), "must be a mapping of name: {KEY.PATH: VALUE, ...}")
        variants = {}
        for name, ov in variants_doc.items():
            if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
                raise SweepError(source, ("variants", str(name)), "a variant name is letters, digits and _.+-")
            variants[name] = _override_map(ov, source, ("variants", name))
            clash = sorted(set(variants[name]) & set(grid))
            if clash:
                raise SweepError(source, ("variants", name, clash[0]), "is also a grid key; set it in one place")
    for key in overrides:
        if key in grid:
            raise SweepError(source, ("overrides", key), "is also a grid key; set it in one place")

    return SweepSpec(source=source, name=doc.get("name") or Path(source).stem, description=doc.get("description", ""),
                     scenarios=tuple(scenarios), seeds=seeds, overrides=overrides, grid=grid, variants=variants)


def load_spec(path: str | os.PathLike) -> SweepSpec:
    """Reads and validates a sweep spec file; its relative paths are relative to its folder."""
    source = os.fspath(path)
    try:
        text = Path(source).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(source, (), f"cannot read the sweep spec: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        doc = yaml.load(text, Loader=_StrictLoader)
    except yaml.YAMLError as exc:
        raise SweepError(source, (), _yaml_error_reason(exc)) from None
    return parse_spec(doc, source=source, base=Path(source).parent)


def _as_spec(spec: Any) -> SweepSpec:
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        return load_spec(spec)
    return parse_spec(spec)


# --- the plan ---------------------------------------------------------------------------------


def _yaml_text(value: Any) -> str:
    """``value`` as YAML text that reads back as the same value (an override's right side)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=math.inf, allow_unicode=True)
    return text[: -len("\n...\n")] if text.endswith("\n...\n") else text.rstrip("\n")


def _concrete_paths(doc: Any, key: str, entry: ScenarioEntry, spec: SweepSpec, where: tuple) -> list:
    """Expands every ``*`` of ``key`` to the indices of that list in this scenario's document."""
    paths = [([], doc)]
    for part in key.split("."):
        nxt = []
        for prefix, node in paths:
            if part == "*":
                if not isinstance(node, list):
                    raise SweepError(spec.source, where, f"{entry.source}: {'.'.join(prefix) or 'the top level'} "
                                                         f"is not a list, so {key} has nothing to expand")
                nxt += [(prefix + [str(i)], v) for i, v in enumerate(node)]
            else:
                if isinstance(node, dict):
                    child = node.get(part)
                elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
                    child = node[int(part)]
                else:
                    child = None
                nxt.append((prefix + [part], child))
        paths = nxt
    return [".".join(p) for p, _ in paths]


def _overrides_for(entry: ScenarioEntry, spec: SweepSpec, layers: Sequence[tuple]) -> list:
    out = []
    for section, mapping in layers:
        for key, value in mapping.items():
            for path in _concrete_paths(entry.doc, key, entry, spec, section + (key,)):
                out.append(f"{path}={_yaml_text(value)}")
    return out


def run_key(scenario: str, variant: str, point: dict, seed: int) -> str:
    """The journal key of a run: what makes it unique in a sweep."""
    return json.dumps({"scenario": scenario, "variant": variant, "grid": point, "seed": seed},
                      sort_keys=True, separators=(",", ":"))


def plan(spec: Any) -> list:
    """Every run of the sweep, in a fixed order (scenario, variant, grid point, seed)."""
    spec = _as_spec(spec)
    keys = list(spec.grid)
    points = [dict(zip(keys, values)) for values in itertools.product(*(spec.grid[k] for k in keys))]
    runs = []
    for entry in spec.scenarios:
        for variant, variant_overrides in spec.variants.items():
            for point in points:
                base = _overrides_for(entry, spec, [(("overrides",), spec.overrides),
                                                    (("variants", variant), variant_overrides),
                                                    (("grid",), point)])
                for seed in spec.seeds:
                    labels = {"scenario": entry.name, "variant": variant, **point, "seed": seed}
                    key = run_key(entry.name, variant, point, seed)
                    task = {"key": key, "source": entry.source, "doc": entry.doc,
                            "overrides": base + [f"world.seed={seed}"]}
                    runs.append(Run(index=len(runs), key=key, labels=labels, task=task))
    return runs


# --- one run (in a worker) --------------------------------------------------------------------


def run_task(task: dict) -> dict:
    """Runs one planned run and returns its result fields. Never raises for a bad run.

    Runs in the worker process (local pool or Dask worker) with one engine thread.
    """
    started = time.perf_counter()
    out: dict = {"key": task["key"], "status": "ok", "message": "",
                 "worker": f"{socket.gethostname()}:{os.getpid()}", "engine": engine_build()}
    try:
        scenario = parse_scenario(task["doc"], source=task["source"], overrides=task["overrides"])
        m = run(scenario, threads=1, progress=False).metrics
        out.update(
            success=bool(m["success"]), arrived=m["arrived"], robots=m["robots"],
            collisions_robot_robot=m["collisions"]["robot_robot"],
            collisions_robot_obstacle=m["collisions"]["robot_obstacle"],
            time_to_goal_mean=m["time_to_goal"]["mean"], time_to_goal_max=m["time_to_goal"]["max"],
            min_clearance_robot_robot=m["min_clearance"]["robot_robot"],
            min_clearance_robot_obstacle=m["min_clearance"]["robot_obstacle"],
            steps=m["steps"], sim_time=m["sim_time"], wall_time=m["wall_time"],
        )
    except ScenarioError as exc:
        out.update(status="invalid", message=str(exc))
    except RuntimeError as exc:
        if type(exc) is RuntimeError:  # the engine's NaN guard; subclasses (RecursionError, ...) are bugs
            out.update(status="diverged", success=False, message=str(exc))
        else:
            out.update(status="error", message=_error_text(exc))
    except Exception as exc:  # a bad run records its status; the sweep goes on
        out.update(status="error", message=_error_text(exc))
    out["task_time"] = round(time.perf_counter() - started, 6)
    return out


@functools.lru_cache(maxsize=None)
def engine_build() -> str:
    """A short digest of the engine binary this process loaded: rows from different builds
    of ``swarmnav._core`` (a rebuild in the middle of a sweep) can be told apart."""
    from ._engine import core

    try:
        return hashlib.sha256(Path(core.__file__).read_bytes()).hexdigest()[:12]
    except (OSError, AttributeError, TypeError):
        return "unknown"


def _error_text(exc: BaseException) -> str:
    where = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
    at = f" (at {Path(where[0].filename).name}:{where[0].lineno})" if where else ""
    return f"{type(exc).__name__}: {exc}{at}"


def _crashed(task: dict, why: str) -> dict:
    return {"key": task["key"], "status": "error", "message": why, "worker": "", "engine": "", "task_time": None}


def _worker_init() -> None:
    # Ctrl-C in a terminal reaches the whole process group; only the parent decides what to do.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


# --- stopping on Ctrl-C -----------------------------------------------------------------------


class _Stop:
    """SIGINT/SIGTERM set a flag the loops poll; a second Ctrl-C raises KeyboardInterrupt at once."""

    def __init__(self, say: Callable[[str], None]):
        self.requested = False
        self._say = say
        self._saved: dict = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._saved[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc):
        for sig, handler in self._saved.items():
            signal.signal(sig, handler)
        return False

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        self._say("stopping: no new runs start; finished runs are kept (Ctrl-C again to stop at once)")

    def interrupt(self) -> None:
        """What a KeyboardInterrupt raised inside a run means: stop after this."""
        self.requested = True


# --- executors: each calls emit(task, result) in the parent as runs finish --------------------


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _run_serial(tasks: Iterable[dict], emit, stop: _Stop, fn=run_task) -> None:
    for task in tasks:
        if stop.requested:
            return
        try:
            result = fn(task)
        except KeyboardInterrupt:
            stop.interrupt()
            return
        emit(task, result)


def _ping() -> int:
    return os.getpid()


def _pool_context():
    """'forkserver' where there is one: a clean single-threaded server that has imported swarmnav
    once forks the workers (fast, and safe whatever threads this process runs: tqdm's, Dask's,
    the caller's); elsewhere 'spawn' (fresh interpreters). Never plain 'fork' from here."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload([__name__])
        return ctx
    return multiprocessing.get_context("spawn")


def _new_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A started pool; SweepAborted when worker processes cannot start at all (then no run is to blame)."""
    pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context(), initializer=_worker_init)
    try:
        pool.submit(_ping).result(timeout=300)
    except (cf.process.BrokenProcessPool, cf.TimeoutError) as exc:
        pool.shutdown(wait=False, cancel_futures=True)
        main = getattr(sys.modules.get("__main__"), "__file__", None)
        hint = (f"; the main script {main!r} is not a file the workers can import (a script read from "
                "standard input?): run it from a file, or use workers=0" if main and not os.path.isfile(main) else "")
        raise SweepAborted(f"cannot start worker processes ({type(exc).__name__}){hint}") from None
    return pool


def _terminate(pool: cf.ProcessPoolExecutor) -> None:
    kill = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if kill is not None:
        kill()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            proc.terminate()


def _run_local(tasks: Sequence[dict], workers: int, emit, stop: _Stop, fn=run_task) -> None:
    """A process pool of ``workers``; a run that kills its worker is found and recorded as an error."""
    queue = collections.deque(tasks)
    isolate: collections.deque = collections.deque()  # in flight when a worker died: rerun alone
    # Enough submitted that the pool's own thread refills its workers without waiting for this
    # thread (which journals each row); the ones not yet started are cancelled on Ctrl-C.
    window = 8 * workers
    while (queue or isolate) and not stop.requested:
        if isolate:
            task = isolate.popleft()
            pool = _new_pool(1)
            try:
                future = pool.submit(fn, task)
                while not (stop.requested and future.cancel()):
                    try:
                        result = future.result(timeout=0.2)
                    except cf.TimeoutError:
                        continue
                    except cf.process.BrokenProcessPool:
                        result = _crashed(task, "the run killed its worker process (a crash or an abort in the engine)")
                    emit(task, result)
                    break
            finally:
                pool.shutdown(wait=True, cancel_futures=True)
            continue
        pool = _new_pool(workers)
        inflight: dict = {}
        clean = False
        try:
            while queue or inflight:
                while queue and len(inflight) < window and not stop.requested:
                    task = queue.popleft()
                    inflight[pool.submit(fn, task)] = task
                if stop.requested:
                    for future in [f for f in inflight if f.cancel()]:
                        inflight.pop(future)
                    if not inflight:
                        break
                done, _ = cf.wait(inflight, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                broken = False
                for future in done:
                    task = inflight.pop(future)
                    if future.cancelled():
                        continue
                    exc = future.exception()
                    if isinstance(exc, cf.process.BrokenProcessPool):
                        isolate.append(task)
                        broken = True
                    elif exc is not None:
                        raise SweepAborted(f"the process pool failed: {type(exc).__name__}: {exc}") from exc
                    else:
                        emit(task, future.result())
                if broken:  # every other run in flight failed with it: find the culprit one by one
                    isolate.extend(inflight.values())
                    inflight.clear()
                    break
            clean = True
        finally:
            if not clean:
                _terminate(pool)
            pool.shutdown(wait=clean, cancel_futures=True)


def _run_dask(tasks: Sequence[dict], client, emit, stop: _Stop, fn=run_task) -> None:
    """Sends the runs to a Dask distributed cluster, a window at a time; a killed worker's runs
    are rerun by the scheduler (or resubmitted here when their result was lost with it), and
    each finished future is read exactly once."""
    queue = collections.deque(tasks)
    tag = hashlib.sha1(f"{os.getpid()}-{time.time()}".encode()).hexdigest()[:8]
    submitted = itertools.count()
    nthreads = sum(client.nthreads().values()) or 1
    window = max(8, 4 * nthreads)
    inflight: dict = {}
    resubmitted: collections.Counter = collections.Counter()  # by id(task): reruns after a loss
    wake = threading.Event()  # set from the client's thread when any future finishes
    try:
        while queue or inflight:
            while queue and len(inflight) < window and not stop.requested:
                task = queue.popleft()
                future = client.submit(fn, task, key=f"swarmnav-run-{tag}-{next(submitted)}", pure=False)
                future.add_done_callback(lambda _: wake.set())
                inflight[future] = task
            wake.clear()
            done = [f for f in inflight if f.done()]
            if not done:
                if stop.requested:
                    break
                wake.wait(0.2)
                continue
            for future in done:
                task = inflight.pop(future)
                if future.status == "finished":
                    emit(task, future.result())
                    continue
                exc = future.exception() if future.status == "error" else None
                if exc is not None and type(exc).__name__ == "KilledWorker":
                    emit(task, _crashed(task, f"the run killed every worker that tried it ({exc})"))
                elif future.status in ("lost", "cancelled") and resubmitted[id(task)] < 3:
                    # A worker died holding the finished result (or the scheduler dropped the
                    # key): the run is pure in its spec, so run it again under a new key.
                    resubmitted[id(task)] += 1
                    queue.appendleft(task)
                else:
                    raise SweepAborted(f"the Dask cluster failed a run ({future.status}): {exc!r}")
            if stop.requested:  # the finished ones are in; drop the rest
                break
    finally:
        if inflight:
            client.cancel(list(inflight))


# --- the journal ------------------------------------------------------------------------------


class Journal:
    """``rows.jsonl``: one JSON line per finished run, flushed and fsynced before the next."""

    def __init__(self, path: Path):
        self.path = path
        self._f = None

    def open(self) -> "Journal":
        self._f = open(self.path, "a", encoding="utf-8")
        return self

    def append(self, row: dict) -> None:
        self._f.write(json.dumps(row, allow_nan=False, separators=(",", ":")) + "\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None


def read_journal(path: str | os.PathLike, *, repair: bool = False) -> dict:
    """The journal's rows by key, in the order written. A torn last line (a crash while writing)
    is dropped, and cut from the file when ``repair``; a key written twice keeps its first row."""
    path = Path(path)
    rows: dict = {}
    if not path.is_file():
        return rows
    data = path.read_bytes()
    good = 0
    lines = data.split(b"\n")
    for number, line in enumerate(lines, 1):
        last = number == len(lines)
        if not line.strip():
            good += len(line) + (0 if last else 1)
            continue
        try:
            row = json.loads(line)
            if not isinstance(row, dict) or "key" not in row:
                raise ValueError("not a row")
        except ValueError:
            if last or (number == len(lines) - 1 and not lines[-1]):
                break  # the torn tail of an interrupted write
            raise SweepError(str(path), (), f"line {number} is not a journal row; fix or delete that line") from None
        if last:  # a complete JSON object without its newline: keep it, add the newline
            rows.setdefault(row["key"], row)
            good = len(data)
            if repair:
                with open(path, "ab") as f:
                    f.write(b"\n")
            return rows
        rows.setdefault(row["key"], row)
        good += len(line) + 1
    if repair and good < len(data):
        with open(path, "r+b") as f:
            f.truncate(good)
    return rows


# --- tables -----------------------------------------------------------------------------------


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple:
    """The Wilson score interval of a binomial proportion (95 % by default); (None, None) for n = 0.

    >>> [round(x, 4) for x in wilson_interval(10, 10)]
    [0.7225, 1.0]
    """
    if n <= 0:
        return (None, None)
    p = successes / n
    denom = 1 + z * z / n
    center = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # Exactly 0 and 1 at the ends (rounding would leave 0.9999999999999999).
    low = 0.0 if successes == 0 else max(0.0, center - half)
    high = 1.0 if successes == n else min(1.0, center + half)
    return (low, high)


def _grid_kind(values: list) -> str:
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return "bool"
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return "int"
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return "float"
    if all(isinstance(v, str) for v in present):
        return "str"
    return "json"


def _row(run_: Run, result: dict) -> dict:
    row = dict(run_.labels)
    for col in RESULT_COLUMNS:
        if col not in row:
            row[col] = result.get(col)
    row["key"] = run_.key
    row["worker"] = result.get("worker", "")
    row["engine"] = result.get("engine", "")
    return row


def results_table(rows: Sequence[dict], grid_keys: Sequence[str]):
    """The run table as a pyarrow Table with fixed column types (nullable where a run has no value)."""
    import pyarrow as pa

    columns, fields = {}, []
    for name in KEY_COLUMNS:
        columns[name] = [r[name] for r in rows]
        fields.append(pa.field(name, pa.string()))
    for name in grid_keys:
        values = [r.get(name) for r in rows]
        kind = _grid_kind(values)
        if kind == "json":
            values = [None if v is None else json.dumps(v) for v in values]
        columns[name] = values
        fields.append(pa.field(name, {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64(),
                                      "str": pa.string(), "json": pa.string()}[kind]))
    for name in RESULT_COLUMNS:
        columns[name] = [r.get(name) for r in rows]
        if name in _INT_COLUMNS:
            typ = pa.int64()
        elif name in _FLOAT_COLUMNS:
            typ = pa.float64()
            columns[name] = [None if v is None else float(v) for v in columns[name]]
        elif name == "success":
            typ = pa.bool_()
        else:
            typ = pa.string()
        fields.append(pa.field(name, typ))
    schema = pa.schema(fields)
    return pa.table({f.name: pa.array(columns[f.name], type=f.type) for f in fields}, schema=schema)


def _to_pandas(table):
    import pandas as pd
    import pyarrow as pa

    mapping = {pa.int64(): pd.Int64Dtype(), pa.bool_(): pd.BooleanDtype()}
    return table.to_pandas(types_mapper=mapping.get)


def summarize(rows: Sequence[dict], grid_keys: Sequence[str] = ()) -> list:
    """Per scenario x variant x grid point: runs, statuses, success rate with a 95 % Wilson
    interval, mean time to goal (time the last robot arrived, over successful runs), collisions.

    The rate counts the runs that ran (ok or diverged: a diverged run is a failure); invalid and
    error runs are reported, not counted.
    """
    groups: dict = {}
    for r in rows:
        label = (r["scenario"], r["variant"]) + tuple(json.dumps(r.get(k), sort_keys=True) for k in grid_keys)
        groups.setdefault(label, []).append(r)
    out = []
    for label, members in groups.items():
        first = members[0]
        counts = collections.Counter(r["status"] for r in members)
        ran = counts["ok"] + counts["diverged"]
        wins = sum(1 for r in members if r["status"] == "ok" and r.get("success"))
        low, high = wilson_interval(wins, ran)
        times = [r["time_to_goal_max"] for r in members if r["status"] == "ok" and r.get("success")
                 and r.get("time_to_goal_max") is not None]
        collisions = sum((r.get("collisions_robot_robot") or 0) + (r.get("collisions_robot_obstacle") or 0)
                         for r in members if r["status"] == "ok")
        entry = {"scenario": first["scenario"], "variant": first["variant"]}
        entry.update({k: first.get(k) for k in grid_keys})
        entry.update(runs=len(members), ok=counts["ok"], invalid=counts["invalid"], diverged=counts["diverged"],
                     error=counts["error"], successes=wins, success_rate=(wins / ran) if ran else None,
                     ci_low=low, ci_high=high,
                     mean_time_to_goal=(sum(times) / len(times)) if times else None, collisions=collisions)
        out.append(entry)
    return out


def _fmt(value: Any) -> str:
    """A grid value as the spec wrote it (floats keep their point: 4.0, not 4)."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return repr(value) if isinstance(value, float) else str(value)


def summary_markdown(summary: Sequence[dict], grid_keys: Sequence[str] = ()) -> str:
    """The summary as an aligned Markdown table (also what the CLI prints)."""
    head = ["scenario", "variant", *grid_keys, "runs", "success", "95 % CI", "mean time to goal [s]",
            "collisions", "not ok"]
    body = []
    for s in summary:
        rate = "-" if s["success_rate"] is None else f"{100 * s['success_rate']:.0f} % ({s['successes']}/{s['ok'] + s['diverged']})"
        ci = "-" if s["ci_low"] is None else f"{100 * s['ci_low']:.0f}–{100 * s['ci_high']:.0f} %"
        bad = ", ".join(f"{s[k]} {k}" for k in ("invalid", "diverged", "error") if s[k]) or "-"
        ttg = "-" if s["mean_time_to_goal"] is None else f"{s['mean_time_to_goal']:.1f}"
        body.append([s["scenario"], s["variant"], *(_fmt(s[k]) for k in grid_keys), str(s["runs"]), rate, ci, ttg,
                     str(s["collisions"]), bad])
    widths = [max(len(row[i]) for row in [head] + body) for i in range(len(head))]
    def line(cells):
        return "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths)) + " |"
    return "\n".join([line(head), "|" + "|".join("-" * (w + 2) for w in widths) + "|", *map(line, body)]) + "\n"


def _write_outputs(out: Path, rows: Sequence[dict], grid_keys: Sequence[str]):
    """results.parquet, results.csv, summary.csv, summary.md, each replaced atomically."""
    import pyarrow.parquet as pq

    table = results_table(rows, grid_keys)
    with atomic.atomic_open(out / "results.parquet", "wb") as f:
        pq.write_table(table, f)
    df = _to_pandas(table)
    with atomic.atomic_open(out / "results.csv", "w") as f:
        df.to_csv(f, index=False, lineterminator="\n")
    summary = summarize(rows, grid_keys)
    buf = io.StringIO()
    if summary:
        writer = csv.DictWriter(buf, fieldnames=list(summary[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows({k: ("" if v is None else v) for k, v in s.items()} for s in summary)
    with atomic.atomic_open(out / "summary.csv", "w") as f:
        f.write(buf.getvalue())
    with atomic.atomic_open(out / "summary.md", "w") as f:
        f.write(summary_markdown(summary, grid_keys))
    return df, summary


# --- the sweep --------------------------------------------------------------------------------


def _manifest(spec: SweepSpec) -> dict:
    from . import __version__

    return {"format": 1, "swarmnav": __version__, "spec": spec.to_dict(),
            "scenarios": {s.name: {"source": s.source, "sha256": s.digest} for s in spec.scenarios}}


def _check_resume(out: Path, spec: SweepSpec) -> None:
    path = out / MANIFEST
    if not path.is_file():
        return
    try:
        old = json.loads(path.read_text())["scenarios"]
    except (ValueError, KeyError, TypeError):
        raise SweepError(str(path), (), "is damaged; cannot tell what this sweep ran") from None
    for s in spec.scenarios:
        before = old.get(s.name)
        if before is not None and before.get("sha256") != s.digest:
            raise SweepError(str(path), ("scenarios", s.name),
                             f"{s.source} changed since this sweep started, so its finished rows no longer "
                             "match it; sweep into a new --out folder")


@dataclasses.dataclass
class Outcome:
    """What ``run_sweep`` did: the table, the summary, and how many runs it ran now."""

    table: Any
    summary: list
    planned: int
    ran: int
    reused: int
    stale: int
    elapsed: float
    interrupted: bool = False
    engines: tuple = ()  # distinct engine builds in the rows (more than one: a rebuild mid-sweep)
    engine_time: float = 0.0  # the wall_time of the runs run now, summed (the engine's own time)
    workers: Optional[int] = None  # local pool size (None: Dask)

    @property
    def overhead(self) -> Optional[float]:
        """Elapsed time over the ideal (engine time / workers), minus 1; None without a local pool."""
        if not self.workers or self.engine_time <= 0:
            return None
        return self.elapsed / (self.engine_time / self.workers) - 1


def run_sweep(spec: Any, out: str | os.PathLike, *, workers: Optional[int] = None, client=None,
              resume: bool = False, progress: Optional[bool] = False, say: Callable[[str], None] = lambda s: None,
              _fn: Callable = run_task) -> Outcome:
    """Runs a sweep into ``out`` and returns an Outcome (see ``sweep`` for the short form).

    ``workers``: local pool size (default: the cores; 0: in this process). ``progress``: a tqdm
    bar with runs done and the time left (None: only on a terminal). ``client``: a
    ``distributed.Client``; then the runs go to its cluster. Raises SweepInterrupted (with
    ``.outcome``) on Ctrl-C, SweepAborted when the executor fails; both after writing the tables.
    """
    spec = _as_spec(spec)
    missing = [m for m in ("pandas", "pyarrow") if importlib.util.find_spec(m) is None]
    if missing:
        raise SweepAborted(f"sweeps need pandas and pyarrow ({' and '.join(missing)} missing): "
                           "pip install 'swarmnav[sweep]'")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise SweepError("workers", (), f"must be an integer >= 0 (got {workers!r})")
    out = Path(out)
    runs = plan(spec)
    by_key = {r.key: r for r in runs}
    journal_path = out / JOURNAL
    if journal_path.is_file() and journal_path.stat().st_size and not resume:
        raise SweepError(str(out), (), f"already holds a sweep ({JOURNAL}); resume it with --resume "
                                       "(resume=True) or choose a new output folder")
    if resume:
        _check_resume(out, spec)
    out.mkdir(parents=True, exist_ok=True)
    finished = read_journal(journal_path, repair=True)
    initial = len(finished)
    stale = sum(1 for k in finished if k not in by_key)
    atomic.write_json(out / MANIFEST, _manifest(spec))
    todo = [r for r in runs if r.key not in finished]
    reused = len(runs) - len(todo)
    if resume and (reused or stale):
        say(f"resuming: {reused} of {len(runs)} runs already done"
            + (f"; {stale} journal rows are not in this spec (kept in {JOURNAL}, left out of the tables)" if stale else ""))

    bar = None
    if progress is not False:
        from tqdm import tqdm

        bar = tqdm(total=len(runs), initial=reused, unit="run", desc=spec.name, dynamic_ncols=True,
                   smoothing=0.05, disable=None if progress is None else False)
    counts = collections.Counter(r.get("status") for k, r in finished.items() if k in by_key)
    journal = Journal(journal_path).open()
    engine_time = [0.0]
    # The tables need pandas and pyarrow at the end: import them while the runs go.
    importer = threading.Thread(target=_import_table_modules, name="swarmnav-sweep-imports", daemon=True)
    pool_size = None if client is not None else (workers if workers is not None else default_workers())

    def emit(task: dict, result: dict) -> None:
        run_ = by_key[task["key"]]
        if run_.key in finished:  # cannot happen with one emit per future; never write a key twice
            return
        row = _row(run_, result)
        journal.append(row)
        finished[run_.key] = row
        counts[row["status"]] += 1
        engine_time[0] += row.get("wall_time") or 0.0
        if not importer.is_alive() and not importer.ident:  # once the workers are busy, not before
            importer.start()
        if bar is not None:
            bar.update(1)
            bar.set_postfix_str(", ".join(f"{counts[s]} {s}" for s in STATUSES if counts[s]), refresh=False)

    started = time.perf_counter()
    interrupted = False
    tasks = [r.task for r in todo]
    # The handler stays in place while the tables are written: a Ctrl-C then only sets the flag.
    with _Stop(lambda msg: (bar.write(msg, file=sys.stderr) if bar is not None else say(msg))) as stop:
        try:
            if client is not None:
                _run_dask(tasks, client, emit, stop, _fn)
            elif pool_size == 0:
                _run_serial(tasks, emit, stop, _fn)
            else:
                _run_local(tasks, pool_size, emit, stop, _fn)
        except KeyboardInterrupt:  # the second Ctrl-C: runs in flight are dropped
            stop.requested = True
        finally:
            journal.close()
            if bar is not None:
                bar.close()
            rows = [_row_from_journal(finished[r.key], r) for r in runs if r.key in finished]
            df, summary = _write_outputs(out, rows, list(spec.grid))
        interrupted = stop.requested
    outcome = Outcome(table=df, summary=summary, planned=len(runs), ran=len(finished) - initial,
                      reused=reused, stale=stale, elapsed=time.perf_counter() - started, interrupted=interrupted,
                      engines=tuple(sorted({r.get("engine") for r in rows if r.get("engine")})),
                      engine_time=engine_time[0], workers=max(1, pool_size) if pool_size is not None else None)
    if interrupted:
        exc = SweepInterrupted(f"interrupted: {len(rows)} of {len(runs)} runs recorded in {out}")
        exc.outcome = outcome
        raise exc
    return outcome


def _import_table_modules() -> None:
    with contextlib.suppress(Exception):
        import pandas  # noqa: F401
        import pyarrow.parquet  # noqa: F401


def _row_from_journal(row: dict, run_: Run) -> dict:
    # The labels come from the plan (the journal key matched), the results from the journal.
    merged = dict(row)
    merged.update(run_.labels)
    return merged


def sweep(spec: Any, out: str | os.PathLike, client=None, *, workers: Optional[int] = None,
          resume: bool = False, progress: bool = False):
    """Runs a sweep (a spec file, a dict or a SweepSpec) into ``out`` and returns its run table
    as a pandas DataFrame, one row per run, in plan order.

    ``client``: a ``distributed.Client`` to run on a Dask cluster; else a local process pool of
    ``workers`` (default: the number of cores; 0 runs in this process).

    >>> from swarmnav.sweep import sweep
    >>> df = sweep({"scenarios": ["scenarios/open-field.yaml"], "seeds": 2}, out="runs/s")  # doctest: +SKIP
    >>> df[["scenario", "seed", "status", "success"]].values.tolist()                     # doctest: +SKIP
    [['open-field', 0, 'ok', True], ['open-field', 1, 'ok', True]]
    """
    return run_sweep(spec, out, workers=workers, client=client, resume=resume, progress=progress).table



class _CallableModule(types.ModuleType):
    """Importing ``swarmnav.sweep`` rebinds the package attribute to this module; keep
    ``swarmnav.sweep(spec, out=...)`` working either way."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
