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

>>> from swarmnav.sweeps import sweep
>>> df = sweep({"scenarios": ["scenarios/open-field.yaml"], "seeds": 2,
...             "grid": {"controller.d_formation": [3.5, 4.0]}}, out="runs/demo-sweep", workers=2)
>>> df.groupby("controller.d_formation")["success"].mean().to_dict()
{3.5: 1.0, 4.0: 1.0}
"""
from __future__ import annotations

import collections
import contextlib
import dataclasses
import importlib.util
import json
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable, Optional

from .. import arguments, atomic
from ..atomic import in_words
from ..run_folder import present
from .errors import SweepAborted, SweepError, SweepInterrupted
from .executors import Executor, Stop, default_workers, executor_for
from .journal import JOURNAL, Journal, read_journal
from .plan import Run, plan
from .spec import SweepSpec, as_spec
from .tables import RESULT_COLUMNS, STATUSES, write_outputs
from .task import run_task

MANIFEST = "sweep.json"


def _manifest(spec: SweepSpec) -> dict:
    from .. import __version__

    return {"format": 1, "swarmnav": __version__, "spec": spec.to_dict(),
            "scenarios": {s.name: {"source": s.source, "sha256": s.digest} for s in spec.scenarios}}


def _check_resume(out: Path, spec: SweepSpec) -> None:
    path = out / MANIFEST
    if not path.is_file():
        return
    try:
        old = json.loads(path.read_text())["scenarios"]
        if not isinstance(old, dict) or not all(isinstance(v, dict) for v in old.values()):
            raise TypeError("not a mapping of scenario records")
    except (ValueError, KeyError, TypeError, OSError):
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
              executor: Optional[Executor] = None, _fn: Callable = run_task) -> Outcome:
    """Runs a sweep into ``out`` and returns an Outcome (see ``sweep`` for the short form).

    ``workers``: local pool size (default: the cores; 0: in this process). ``progress``: a tqdm
    bar with runs done and the time left (None: only on a terminal). ``client``: a
    ``distributed.Client``; then the runs go to its cluster. Raises SweepInterrupted (with
    ``.outcome``) on Ctrl-C, SweepAborted when the executor fails; both after writing the tables.
    ``executor``: any ``swarmnav.sweeps.Executor`` instead of the one ``workers``/``client`` pick.
    """
    where = "swarmnav.sweep"
    if not isinstance(spec, (str, os.PathLike, dict, SweepSpec)):
        raise TypeError(f"{where}: spec must be a spec file's path, a dict or a SweepSpec, got {arguments.shown(spec)}")
    out = arguments.path(where, "out", out)
    workers = arguments.integer(where, "workers", workers, lo=0, hi=4096, none=True)
    arguments.flag(where, "resume", resume)
    if client is not None and not callable(getattr(client, "submit", None)):
        raise TypeError(f"{where}: client must be a distributed.Client, got {arguments.shown(client)}")
    spec = as_spec(spec)
    missing = [m for m in ("pandas", "pyarrow") if importlib.util.find_spec(m) is None]
    if missing:
        raise SweepAborted(f"sweeps need pandas and pyarrow ({' and '.join(missing)} missing): "
                           "pip install 'swarmnav[sweep]'")
    out = Path(out)
    runs = plan(spec)
    by_key = {r.key: r for r in runs}
    # One sweep per folder at a time: a second one into it would run every run again beside the first.
    with atomic.folder_lock(out, what="sweep"):
        run_files = present(out, ("metrics.json", "trajectory.npz"))
        if run_files:  # a run's folder: its files would be read as the sweep's, and the reverse
            raise SweepError(str(out), (), f"already holds a run ({', '.join(run_files)}); a sweep would mix its "
                                           "files into it: choose another output folder (--out)")
        journal_path = out / JOURNAL
        if journal_path.is_file() and journal_path.stat().st_size and not resume:
            raise SweepError(str(out), (), f"already holds a sweep ({JOURNAL}); resume it with --resume "
                                           "(resume=True) or choose a new output folder")
        if resume:
            _check_resume(out, spec)
        finished = read_journal(journal_path, repair=True)
        initial = len(finished)
        stale = sum(1 for k in finished if k not in by_key)
        atomic.write_json(out / MANIFEST, _manifest(spec))
        todo = [r for r in runs if r.key not in finished]
        reused = len(runs) - len(todo)
        if resume and (reused or stale):
            say(f"resuming: {reused} of {len(runs)} runs already done"
                + (f"; {stale} journal rows are not in this spec (kept in {JOURNAL}, left out of the tables)" if stale else ""))

        pool_size = None if client is not None else (workers if workers is not None else default_workers())
        if executor is None:
            executor = executor_for(pool_size, client, _fn)
        journal = Journal(journal_path).open()
        started = time.perf_counter()
        # The local pool's workers start before this process starts threads of its own (the bar's
        # monitor, the imports below): then they can be forked from it (see process_pool.py).
        start, start_failed = getattr(executor, "start", None), None
        if callable(start) and todo:
            try:
                start()
            except SweepAborted as failure:  # raised below, once the tables are written as for any abort
                start_failed = failure
        bar = None
        if progress is not False:
            from tqdm import tqdm

            bar = tqdm(total=len(runs), initial=reused, unit="run", desc=spec.name, dynamic_ncols=True,
                       smoothing=0.05, disable=None if progress is None else False)
        counts = collections.Counter(r.get("status") for k, r in finished.items() if k in by_key)
        engine_time = [0.0]
        journal_failed = []  # the journal could not be written (a full disk): the sweep stops
        # The tables need pandas and pyarrow at the end: import them while the runs go.
        importer = threading.Thread(target=_import_table_modules, name="swarmnav-sweep-imports", daemon=True)

        def emit(task: dict, result: dict) -> None:
            run_ = by_key[task["key"]]
            if run_.key in finished:  # cannot happen with one emit per future; never write a key twice
                return
            row = journal_row(run_, result)
            try:
                journal.append(row)
            except OSError as exc:  # what is in the journal stays; --resume runs the rest
                journal_failed.append(exc)
                raise SweepAborted(f"cannot write {journal_path}: {in_words(exc, journal_path)}") from None
            finished[run_.key] = row
            counts[row["status"]] += 1
            engine_time[0] += row.get("wall_time") or 0.0
            if not importer.is_alive() and not importer.ident:  # once the workers are busy, not before
                importer.start()
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(", ".join(f"{counts[s]} {s}" for s in STATUSES if counts[s]), refresh=False)

        interrupted = False
        tasks = [r.task for r in todo]
        # The handler stays in place while the tables are written: a Ctrl-C then only sets the flag.
        with Stop(lambda msg: (bar.write(msg, file=sys.stderr) if bar is not None else say(msg))) as stop:
            try:
                if start_failed is not None:
                    raise start_failed
                executor.run(tasks, emit, stop)
            except KeyboardInterrupt:  # the second Ctrl-C: runs in flight are dropped
                stop.requested = True
            finally:
                journal.close()
                if bar is not None:
                    bar.close()
                rows = [_row_from_journal(finished[r.key], r) for r in runs if r.key in finished]
                try:
                    df, summary = write_outputs(out, rows, list(spec.grid))
                except OSError:
                    if not journal_failed:
                        raise
                    # The disk that refused the journal refuses the tables too: the abort above
                    # says what happened, and --resume writes the tables once there is room.
                    df, summary = None, None
            interrupted = stop.requested
        outcome = Outcome(table=df, summary=summary, planned=len(runs), ran=len(finished) - initial,
                          reused=reused, stale=stale, elapsed=time.perf_counter() - started, interrupted=interrupted,
                          engines=tuple(sorted({r.get("engine") for r in rows if r.get("engine")})),
                          engine_time=engine_time[0], workers=max(1, pool_size) if pool_size is not None else None)
        if interrupted:
            exc = SweepInterrupted(f"interrupted: {len(rows)} of {len(runs)} runs recorded in {out}")
            exc.outcome = outcome
            exc.signum = stop.signum
            raise exc
        return outcome


def journal_row(run_: Run, result: dict) -> dict:
    row = dict(run_.labels)
    for col in RESULT_COLUMNS:
        if col not in row:
            row[col] = result.get(col)
    row["key"] = run_.key
    row["worker"] = result.get("worker", "")
    row["engine"] = result.get("engine", "")
    return row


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

    >>> from swarmnav.sweeps import sweep
    >>> df = sweep({"scenarios": ["scenarios/open-field.yaml"], "seeds": 2}, out="runs/s", workers=0)
    >>> df[["scenario", "seed", "status", "success"]].values.tolist()
    [['open-field', 0, 'ok', True], ['open-field', 1, 'ok', True]]
    """
    return run_sweep(spec, out, workers=workers, client=client, resume=resume, progress=progress).table
