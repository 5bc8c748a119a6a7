"""The ``swarmnav sweep`` and ``swarmnav study`` commands (registered by cli.py).

Exit codes as in cli.py: 0 done, 1 the executor failed (rows kept), 2 bad input,
130 interrupted by Ctrl-C, 143 by SIGTERM (every finished row kept; finish with ``--resume``).
"""
from __future__ import annotations

import argparse
import shlex
import socket
import sys
import threading
from pathlib import Path
from typing import Optional

from ..interrupts import exit_code
from .common import EXIT_FAILED, EXIT_OK, UsageError, check_out


def _say(message: str) -> None:
    # Messages quote the spec and the journal (engine names, keys): never let them drive the terminal.
    from ..scenario.errors import printable

    print(printable(message, keep="\n"), file=sys.stderr, flush=True)


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of processes (got {text!r})") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (got {value}; 0 runs in this process)")
    return value


def _seeds(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number (got {text!r})") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1 (got {value})")
    return value


def connect(address: str, wait: float = 8.0):
    """A ``distributed.Client`` for an existing scheduler; UsageError within a few seconds when
    ``address`` is not a Dask scheduler (nothing listening, a web server, a silent port)."""
    try:
        import distributed
    except ImportError:
        raise UsageError("--scheduler needs Dask distributed: pip install 'swarmnav[dask]'") from None
    from ..sweeps.dask_cluster import one_line_dask_logs

    one_line_dask_logs()
    scheme, sep, rest = address.partition("://")
    if not sep:
        raise UsageError(f"--scheduler takes an address like tcp://HOST:PORT (got {address!r})")
    if scheme.lower() in ("http", "https"):
        raise UsageError(f"--scheduler {address}: a web address (the dashboard?); a Dask scheduler's address "
                         "looks like tcp://HOST:8786")
    if scheme.lower() not in ("tcp", "tls", "ws", "wss", "ucx", "inproc"):
        raise UsageError(f"--scheduler {address}: unknown protocol {scheme!r}; use tcp://HOST:PORT")
    if scheme.lower() in ("tcp", "tls"):
        _probe(address, rest)
    box: dict = {}

    def make():
        try:
            box["client"] = distributed.Client(address, timeout=f"{wait:g}s", set_as_default=False)
        except BaseException as exc:  # reported below as one line
            box["error"] = exc

    t = threading.Thread(target=make, name="swarmnav-connect", daemon=True)
    t.start()
    t.join(wait + 2.0)
    if "client" in box:
        return box["client"]
    if "error" in box:
        reason = " ".join(str(box["error"]).split())[:200] or type(box["error"]).__name__
        raise UsageError(f"cannot reach the Dask scheduler at {address}: {reason}")
    raise UsageError(f"no Dask scheduler answered at {address} within {wait + 2:g} s (is it a Dask scheduler?)")


def _probe(address: str, rest: str) -> None:
    """Fails fast (one line) when nothing listens at HOST:PORT."""
    host, _, port = rest.rstrip("/").rpartition(":")
    host = host.strip("[]") or "127.0.0.1"
    if not port.isdigit() or not 0 < int(port) < 65536:
        raise UsageError(f"--scheduler {address}: needs a port, like tcp://{host or 'HOST'}:8786")
    try:
        conn = socket.create_connection((host, int(port)), timeout=3.0)
    except OSError as exc:
        raise UsageError(f"cannot reach the Dask scheduler at {address}: {exc.strerror or exc}") from None
    if address.lower().startswith("tls://"):
        conn.close()  # TLS: the client speaks first; the Client's own timeout decides
        return
    # A Dask scheduler greets every connection at once with its handshake (msgpack frames naming
    # compression and pickle-protocol); a web server or any other service waits for the client.
    got = b""
    try:
        conn.settimeout(3.0)
        while len(got) < 512 and b"pickle-protocol" not in got:
            chunk = conn.recv(512)
            if not chunk:
                break
            got += chunk
    except OSError:
        pass
    finally:
        conn.close()
    if b"compression" not in got and b"pickle-protocol" not in got:
        what = "sends nothing" if not got else f"answers {got[:16]!r}"
        raise UsageError(f"--scheduler {address}: the port accepts connections but {what}: "
                         "not a Dask scheduler (its address is tcp://HOST:8786 by default)")


def _executor(args) -> tuple:
    client = connect(args.scheduler) if args.scheduler else None
    where = (f"on the Dask cluster at {args.scheduler}" if client is not None
             else "in this process" if args.workers == 0
             else f"on {args.workers or 'all'} local worker process(es)")
    return client, where


def _progress(args) -> Optional[bool]:
    return False if args.quiet else None  # None: a bar only on a terminal


def _executor_argv(args) -> list:
    if args.scheduler:
        return ["--scheduler", args.scheduler]
    return [] if args.workers is None else ["--workers", str(args.workers)]


def _resume_hint(argv: list) -> str:
    return " ".join(shlex.quote(a) for a in ["swarmnav", *argv, *([] if "--resume" in argv else ["--resume"])])


def _on_executor(args, argv: list, work, *, interrupted: str, stopped: str) -> tuple:
    """Runs ``work(client, where)`` on the executor the arguments ask for (local worker processes
    or a Dask cluster, closed afterwards). Ctrl-C (or SIGTERM) and a failed executor become one line
    on stderr that says how to continue (``interrupted`` and ``stopped``, with ``{exc}`` and ``{again}``,
    the command with --resume) and their exit codes (130 or 143; 1). Returns (exit code, what
    ``work`` returned or None)."""
    from ..sweeps import SweepAborted, SweepInterrupted

    client, where = _executor(args)
    again = _resume_hint(argv)
    try:
        return EXIT_OK, work(client, where)
    except SweepInterrupted as exc:
        _say("swarmnav: " + interrupted.format(exc=exc, again=again))
        return exit_code(exc), None
    except SweepAborted as exc:
        _say("swarmnav: " + stopped.format(exc=exc, again=again))
        return EXIT_FAILED, None
    finally:
        if client is not None:
            from ..sweeps.dask_cluster import close_client

            close_client(client)  # without Dask's tracebacks when the scheduler is gone


def cmd_sweep(args) -> int:
    from ..sweeps import load_spec, run_sweep

    spec = load_spec(args.spec)
    check_out(args.out)  # now, not after the runs
    argv = ["sweep", args.spec, "--out", args.out] + _executor_argv(args)
    runs = len(spec.scenarios) * len(spec.variants) * len(spec.seeds)
    for values in spec.grid.values():
        runs *= len(values)

    def work(client, where):
        if not args.quiet:
            _say(f"sweep {spec.name}: {runs} runs {where}, into {args.out}")
        return run_sweep(spec, args.out, workers=args.workers, client=client, resume=args.resume,
                         progress=_progress(args), say=_say)

    code, outcome = _on_executor(args, argv, work, interrupted="{exc}; finish with: {again}",
                                 stopped="sweep stopped: {exc}; the finished rows are kept, finish with: {again}")
    if outcome is None:
        return code
    _report(outcome, list(spec.grid), args.out, args.quiet)
    return EXIT_OK


def _warn_engines(outcome) -> None:
    if len(outcome.engines) > 1:
        _say(f"swarmnav: warning: the rows come from {len(outcome.engines)} different builds of the engine "
             f"({', '.join(outcome.engines)}; the journal's engine field says which): was it rebuilt mid-sweep?")


def _report(outcome, grid_keys, out, quiet: bool) -> None:
    from ..sweeps import summary_markdown

    if not quiet:
        print(summary_markdown(outcome.summary, grid_keys), end="")
    bad = sum(s["invalid"] + s["diverged"] + s["error"] for s in outcome.summary)
    _warn_engines(outcome)
    print(f"{outcome.planned} runs ({outcome.ran} run now, {outcome.reused} from the journal) in "
          f"{outcome.elapsed:.1f} s{f'; {bad} not ok (see the status and message columns)' if bad else ''}; "
          f"wrote {out}/results.parquet, results.csv, summary.csv, summary.md")
    if outcome.overhead is not None and outcome.ran:
        print(f"engine time {outcome.engine_time:.1f} s over {outcome.workers} worker(s): the sweep took "
              f"{100 * outcome.overhead:+.0f} % over engine time / workers")


def cmd_study(args) -> int:
    from ..sweeps import run_study

    if _is_robustness(args.spec):  # a study of noise levels (swarmnav.robustness), not a sweep spec
        from ..sweeps.robustness import run_robustness

        done = run_robustness(args.spec, args.out, seeds=args.seeds, workers=args.workers or 2, docs=args.docs,
                              progress=not args.quiet)
        print(f"{done['runs']} runs; wrote " + ", ".join(str(p) for p in done["written"]))
        return EXIT_OK

    argv = (["study", "--spec", args.spec, "--out", args.out] + (["--seeds", str(args.seeds)] if args.seeds else [])
            + (["--docs", args.docs] if args.docs != "docs" else []) + _executor_argv(args))

    def work(client, where):
        return run_study(args.spec, args.out, seeds=args.seeds, workers=args.workers, client=client,
                         docs=args.docs, resume=args.resume, progress=_progress(args),
                         say=None if args.quiet else _say, where=where)

    code, study = _on_executor(args, argv, work, interrupted="{exc}; finish with: {again}",
                               stopped="study stopped: {exc}; finish with: {again}")
    if study is None:
        return code
    _warn_engines(study.outcome)
    if not args.quiet:
        print(study.markdown, end="")
    print(f"{study.outcome.planned} runs in {study.outcome.elapsed:.1f} s; wrote "
          + ", ".join(str(p) for p in study.written))
    return EXIT_OK


def _is_robustness(spec) -> bool:
    """A robustness study file has a top-level noise: section (a file that cannot be read as
    YAML is left to the sweep spec's loader, which says why)."""
    from ..scenario import ScenarioError
    from ..scenario.strict_yaml import load_yaml_file

    try:
        doc = load_yaml_file(str(spec), ScenarioError, "spec")
    except ScenarioError:
        return False
    return isinstance(doc, dict) and "noise" in doc


def _add_executor(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=_workers, default=None, metavar="N",
                   help="local worker processes, one engine thread each (default: the number of cores; "
                        "0: run in this process)")
    g.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="send the runs to this Dask distributed scheduler instead (pip install 'swarmnav[dask]')")
    p.add_argument("--resume", action="store_true",
                   help="keep the finished rows in --out and run only the missing ones")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary table")


def register(subparsers) -> None:
    """Adds ``sweep`` and ``study`` to the ``swarmnav`` command line."""
    p = subparsers.add_parser(
        "sweep", help="run many seeds x parameter values; rows in DIR/results.parquet and results.csv",
        description="Run every (scenario, variant, grid point, seed) of a sweep spec on a local process "
                    "pool or a Dask cluster. Rows are journalled in DIR/rows.jsonl as they finish; "
                    "Ctrl-C keeps them and --resume runs only the missing ones.")
    p.add_argument("spec", metavar="SWEEP.yaml", help="the sweep spec (see docs/experiments.md)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    _add_executor(p)
    p.set_defaults(func=cmd_sweep)

    p = subparsers.add_parser(
        "study", help="the paper-claims study: success rates of the method and its ablations, table and chart",
        description="Run the study spec (default studies/paper-claims.yaml), then write its table and "
                    "bar chart into the docs.")
    p.add_argument("--spec", default="studies/paper-claims.yaml", metavar="STUDY.yaml",
                   help="the study's sweep spec (default: studies/paper-claims.yaml)")
    p.add_argument("--seeds", type=_seeds, default=None, metavar="N", help="seeds 0..N-1 instead of the spec's")
    p.add_argument("--out", default="runs/study", metavar="DIR", help="the sweep's folder (default: runs/study)")
    p.add_argument("--docs", default="docs", metavar="DIR",
                   help="where the chart (DIR/study/NAME.png) and table go; DIR/experiments.md is updated "
                        "between its study markers (default: docs)")
    _add_executor(p)
    p.set_defaults(func=cmd_study)
