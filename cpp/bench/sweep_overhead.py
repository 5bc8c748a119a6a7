#!/usr/bin/env python3
"""The per-run overhead of a sweep over its runs' own engine time, and where it goes.

    python3 cpp/bench/sweep_overhead.py --spec studies/benchmark-paper.yaml --workers 2 --repeat 3
    python3 cpp/bench/sweep_overhead.py --site A=/tmp/old-site --site B=python --repeat 3   # paired A/B

Definitions (the ones ``swarmnav sweep`` prints, ``Outcome.overhead``):

- elapsed E: ``Outcome.elapsed``, from the moment the sweep starts its executor (the pool's
  start included) to the moment the tables are written. ``E_call`` is the whole
  ``run_sweep`` call (reading the spec, planning, the journal, the tables): reported beside it,
  so that work moved before the executor starts cannot hide.
- engine time S: the sum over runs of the engine's ``wall_time`` metric (the time inside the
  world's step loop, as ``swarmnav.run`` reports it; building the world is not in it).
- overhead = E / (S / W) - 1 for W workers (and E_call / (S / W) - 1).

Its parts, in seconds per worker (each worker's timeline from the executor's start, averaged over
the W workers; they add up to E - S / W exactly):

- pool start: until the worker's first run begins;
- in-worker: per run, the time of the run's task function minus its engine time (preparing the
  scenario, building the world, the metrics), summed;
- gaps: between the end of one of its runs and the start of its next (the result going back, the
  next task coming, anything the worker does between tasks);
- tail: after its last run until E ends (the other worker's last run, the tables).

The runs' CPU seconds (their task function's, in the workers) beside their wall time: on a busy
host the difference is the time the runs waited for a core, which inflates the engine time too.

Beside them, the CPU seconds of the sweep's own process during the call (journal, progress, the
tables and their imports): on a host with as many cores as workers it takes them from the runs.

The per-run stamps come from a task function that wraps ``swarmnav.sweeps.task.run_task`` and
appends one line per run to a file per worker (``--plain``: the production function, no parts).
With ``--site LABEL=DIR`` each repeat runs each package (DIR on PYTHONPATH, a folder that holds
``swarmnav/`` with its built ``_core``) in a fresh process, alternating the order (ABBA), and the
paired ratios of their overheads are printed: the host is shared, compare within one repeat.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

STAMPS = "SWEEP_OVERHEAD_STAMPS"


_stamps: dict = {}  # pid -> the open stamp file's descriptor (one open per worker, not per run)


def timed_run(task: dict) -> dict:
    """``run_task`` with its start and end on the host's monotonic clock, one line per run."""
    from swarmnav.sweeps.task import run_task

    c0, t0 = time.process_time(), time.monotonic()
    result = run_task(task)
    t1, c1 = time.monotonic(), time.process_time()
    fd = _stamps.get(os.getpid())
    if fd is None:
        fd = _stamps[os.getpid()] = os.open(os.path.join(os.environ[STAMPS], f"{os.getpid()}.txt"),
                                             os.O_WRONLY | os.O_CREAT | os.O_APPEND)
    os.write(fd, f"{t0!r} {t1!r} {result.get('wall_time') or 0.0!r} {c1 - c0!r}\n".encode())
    return result


def measure(spec: str, workers: int, plain: bool) -> dict:
    """One sweep into a fresh folder; its figures as a dict."""
    from swarmnav.sweeps import run_sweep
    from swarmnav.sweeps.executors import executor_for

    with tempfile.TemporaryDirectory(prefix="sweep-overhead-") as tmp:
        stamps = os.path.join(tmp, "stamps")
        os.mkdir(stamps)
        os.environ[STAMPS] = stamps
        marks: dict = {}
        executor = None
        if not plain:
            executor = executor_for(workers, None, timed_run)
            inner, inner_start = executor.run, getattr(executor, "start", None)

            def run(tasks, emit, stop):
                marks.setdefault("run", time.monotonic())
                return inner(tasks, emit, stop)

            def start():  # the pool's start, where the sweep calls it before run
                marks.setdefault("run", time.monotonic())
                inner_start()

            executor.run = run  # type: ignore[method-assign]
            if inner_start is not None:
                executor.start = start  # type: ignore[method-assign]
        cpu0, t_call = time.process_time(), time.monotonic()
        outcome = run_sweep(spec, os.path.join(tmp, "out"), workers=workers, executor=executor)
        t_ret, cpu1 = time.monotonic(), time.process_time()
        lanes = []
        for name in os.listdir(stamps):
            with open(os.path.join(stamps, name)) as f:
                lanes.append(sorted(tuple(map(float, line.split())) for line in f))
    ran, S, E, W = outcome.ran, outcome.engine_time, outcome.elapsed, workers
    ideal = S / W
    out = {"runs": ran, "workers": W, "elapsed": E, "elapsed_call": t_ret - t_call, "engine": S,
           "overhead": E / ideal - 1, "overhead_call": (t_ret - t_call) / ideal - 1,
           "parent_cpu": cpu1 - cpu0, "load": os.getloadavg()[0]}
    if lanes:
        start = marks["run"]
        first = [lane[0][0] - start for lane in lanes] + [E] * (W - len(lanes))  # a worker that ran nothing
        inworker = sum(t1 - t0 - wall for lane in lanes for t0, t1, wall, _ in lane)
        out["run_cpu"] = sum(cpu for lane in lanes for *_, cpu in lane)
        each = sorted(b[0] - a[1] for lane in lanes for a, b in zip(lane, lane[1:]))
        gaps = sum(each)
        tail = sum(start + E - lane[-1][1] for lane in lanes)
        out.update(pool_start=sum(first) / W, inworker=inworker / W, gaps=gaps / W, tail=tail / W,
                   inworker_ms_per_run=1e3 * inworker / ran, gap_ms_per_run=1e3 * gaps / max(1, ran - len(lanes)),
                   gap_ms_median=1e3 * statistics.median(each) if each else 0.0,
                   gap_ms_p90=1e3 * each[int(0.9 * (len(each) - 1))] if each else 0.0)
    return out


def show(label: str, m: dict) -> str:
    ideal = m["engine"] / m["workers"]
    text = (f"{label}{m['runs']} runs, {m['workers']} workers: E {m['elapsed']:.2f} s (call {m['elapsed_call']:.2f} s), "
            f"engine {m['engine']:.2f} s -> overhead {100 * m['overhead']:+.1f} % (call {100 * m['overhead_call']:+.1f} %)")
    if "pool_start" in m:
        parts = ", ".join(f"{name} {m[key]:.2f} s ({100 * m[key] / ideal:.1f} %)" for name, key in
                          (("pool start", "pool_start"), ("in-worker", "inworker"), ("gaps", "gaps"), ("tail", "tail")))
        text += (f"\n{' ' * len(label)}  {parts}; per run: in-worker {m['inworker_ms_per_run']:.2f} ms, "
                 f"gap {m['gap_ms_per_run']:.2f} ms (median {m['gap_ms_median']:.2f}, p90 {m['gap_ms_p90']:.2f}); "
                 f"the runs' CPU {m['run_cpu']:.2f} s (their wall {m['engine'] + m['inworker'] * m['workers']:.2f} s); "
                 f"the sweep's own process {m['parent_cpu']:.2f} CPU-s; load {m['load']:.2f}")
    return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default="studies/benchmark-paper.yaml")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--plain", action="store_true", help="the production task function (no parts)")
    ap.add_argument("--site", action="append", default=[], metavar="LABEL=DIR",
                    help="a package to compare (DIR on PYTHONPATH); give two or more")
    ap.add_argument("--one", action="store_true", help=argparse.SUPPRESS)  # one sweep, its JSON line
    a = ap.parse_args()
    if a.one:
        print(json.dumps(measure(a.spec, a.workers, a.plain)), flush=True)
        return
    # Each sweep in a fresh process: a second sweep in one process would find its forkserver running.
    sites = [s.split("=", 1) for s in a.site] or [["", os.environ.get("PYTHONPATH", "")]]
    got: dict = {label: [] for label, _ in sites}
    for r in range(a.repeat):
        for label, path in (sites if r % 2 == 0 else sites[::-1]):
            env = dict(os.environ, PYTHONPATH=os.path.abspath(path) if path else "")
            cmd = [sys.executable, os.path.abspath(__file__), "--spec", a.spec, "--workers", str(a.workers), "--one"]
            cmd += ["--plain"] if a.plain else []
            line = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
            m = json.loads(line)
            got[label].append(m)
            print(show(f"[{r}] {label + ': ' if label else ''}", m), flush=True)
    base = sites[0][0]
    for label, _ in sites[1:]:
        for key in ("overhead", "overhead_call"):
            pairs = [(1 + b[key]) / (1 + x[key]) for x, b in zip(got[base], got[label])]
            print(f"{label}/{base} (1 + {key}), paired: median {statistics.median(pairs):.3f} "
                  f"({min(pairs):.3f}-{max(pairs):.3f}); {key} {base} median "
                  f"{100 * statistics.median(x[key] for x in got[base]):+.1f} %, {label} "
                  f"{100 * statistics.median(x[key] for x in got[label]):+.1f} %")


if __name__ == "__main__":
    main()
