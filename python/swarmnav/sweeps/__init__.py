"""Parameter sweeps: many independent runs on a local process pool or a Dask cluster.

The rooms of a sweep, in the order a run passes through them: ``spec`` (read and validate
the sweep spec), ``plan`` (every run with its journal key), ``executors`` (the ``Executor``
protocol; ``process_pool`` and ``dask_cluster`` implement it), ``task`` (one run in a
worker), ``journal`` (``rows.jsonl``), ``tables`` (results and summary), ``runner`` (the loop
that ties them together) and ``study`` (the paper-claims study on top). See
``swarmnav.sweeps.runner`` for the spec format.
"""
from __future__ import annotations

from .errors import SweepAborted, SweepError, SweepInterrupted
from .executors import Executor, SerialExecutor, Stop, default_workers, executor_for
from .journal import JOURNAL, Journal, read_journal
from .plan import Run, plan, run_key
from .spec import ScenarioEntry, SweepSpec, load_spec, parse_spec
from .study import Study, run_study
from .dask_cluster import DaskExecutor
from .process_pool import ProcessPoolExecutor
from .runner import MANIFEST, Outcome, run_sweep, sweep
from .tables import KEY_COLUMNS, RESULT_COLUMNS, STATUSES, results_table, summarize, summary_markdown, wilson_interval
from .task import engine_build, run_task

__all__ = [
    "JOURNAL",
    "KEY_COLUMNS",
    "MANIFEST",
    "RESULT_COLUMNS",
    "STATUSES",
    "DaskExecutor",
    "Executor",
    "Journal",
    "Outcome",
    "ProcessPoolExecutor",
    "Run",
    "ScenarioEntry",
    "SerialExecutor",
    "Stop",
    "Study",
    "SweepAborted",
    "SweepError",
    "SweepInterrupted",
    "SweepSpec",
    "default_workers",
    "engine_build",
    "executor_for",
    "load_spec",
    "parse_spec",
    "plan",
    "read_journal",
    "results_table",
    "run_key",
    "run_sweep",
    "run_study",
    "run_task",
    "summarize",
    "summary_markdown",
    "sweep",
    "wilson_interval",
]
