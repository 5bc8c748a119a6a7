"""The leaderboard: every controller kind on the paper's scenarios, the project's own scenarios and
every random trap family, over many seeds, on a process pool; one table, one figure.

Seed s of a scenario file runs with ``world.seed=s`` and every group's start jittered by 0.3 m;
seed s of a trap family is the layout ``traps.document(family, s)``. Robot-steps per second come
from ``swarm_bench --controller KIND`` (its standard scene) when a binary is given.

>>> from swarmnav.sweeps.compare import compare
>>> board = compare(seeds=2, out="runs/compare")          # doctest: +SKIP
>>> print(board.markdown)                                 # doctest: +SKIP
"""
from __future__ import annotations

import concurrent.futures as cf
import csv
import dataclasses
import io
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Optional, Sequence

from .. import atomic
from .tables import wilson_interval

#: The paper's three scenarios (Fig. 4); every other file in scenarios/ is one of the project's own.
PAPER = ("paper-wall", "paper-corridor", "paper-c-shape")
JITTER = 0.3
#: Columns of runs.csv, one row per run.
RUN_COLUMNS = ("kind", "set", "scenario", "seed", "success", "arrived", "robots", "collisions_robot_robot",
               "collisions_robot_obstacle", "time_all_arrived", "path_ratio", "min_clearance", "steps",
               "wall_time", "error")


@dataclasses.dataclass
class Leaderboard:
    """What ``compare`` produced: every run, the summary rows, the Markdown and the files written."""

    runs: list
    rows: list
    markdown: str
    written: list


def plan(kinds: Sequence[str], scenario_dir: Path, seeds: int, families: Sequence[str]) -> list:
    """Every (kind, set, source, seed) to run: scenario files first, then trap families."""
    files = sorted(scenario_dir.glob("*.yaml"))
    tasks = []
    for kind in kinds:
        for path in files:
            group = "paper" if path.stem in PAPER else "own"
            tasks += [(kind, group, str(path), seed) for seed in range(seeds)]
        for family in families:
            tasks += [(kind, f"trap:{family}", f"trap:{family}", seed) for seed in range(seeds)]
    return tasks


def path_ratio(result) -> Optional[float]:
    """Mean over arrived robots of path length until arrival over the straight line to the goal disc."""
    import numpy as np

    positions = np.asarray(result.positions)
    arrival = np.asarray(result.arrival_step)
    if positions.shape[0] < 2 or not (arrival >= 0).any():
        return None
    every = max(1, int(round((result.times[1] - result.times[0]) / result.scenario.world.dt)))
    table = result.scenario.robot_table()
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=-1)
    ratios = []
    for i, a in enumerate(arrival):
        if a < 0:
            continue
        straight = np.linalg.norm(positions[0, i] - table.target[i]) - table.goal_radius[i]
        if straight > 0.5:  # robots that start (almost) inside the goal say nothing about paths
            ratios.append(steps[: max(1, a // every), i].sum() / straight)
    return float(np.mean(ratios)) if ratios else None


def run_one(task: tuple) -> dict:
    """One run of the leaderboard (in a worker process): its row of runs.csv."""
    import swarmnav
    from swarmnav.scenario import traps

    kind, group, source, seed = task
    row = {"kind": kind, "set": group, "scenario": Path(source).stem if group != source else source, "seed": seed}
    try:
        kind_override = [] if kind == "paper" else [f"controller.kind={kind}"]
        if source.startswith("trap:"):
            s = swarmnav.parse_scenario(traps.document(source[5:], seed), source=source, overrides=kind_override)
        else:
            base = swarmnav.load_scenario(source)
            jitter = [f"groups.{g}.start.jitter={JITTER}" for g in range(len(base.groups))]
            s = swarmnav.load_scenario(source, [f"world.seed={seed}", *jitter, *kind_override])
        r = swarmnav.run(s, threads=1, progress=False)
        m = r.metrics
        clear = [c for c in m["min_clearance"].values() if c is not None]
        row.update(success=bool(m["success"]), arrived=m["arrived"], robots=m["robots"],
                   collisions_robot_robot=m["collisions"]["robot_robot"],
                   collisions_robot_obstacle=m["collisions"]["robot_obstacle"],
                   time_all_arrived=m["time_to_goal"]["max"] if m["arrived"] == m["robots"] else None,
                   path_ratio=path_ratio(r), min_clearance=min(clear) if clear else None,
                   steps=m["steps"], wall_time=m["wall_time"], error="")
    except Exception as exc:  # a run that fails is a row that says why, not a lost leaderboard
        row.update(success=False, error=f"{type(exc).__name__}: {exc}")
    return row


def bench_rates(binary: str, kinds: Sequence[str], robots: int = 1000, steps: int = 60) -> dict:
    """Robot-steps per second of each kind from ``swarm_bench --controller KIND --json`` (one thread)."""
    rates = {}
    for kind in kinds:
        out = subprocess.run([binary, "--controller", kind, "--robots", str(robots), "--steps", str(steps),
                              "--threads", "1", "--json"], capture_output=True, text=True, check=True)
        rates[kind] = json.loads(out.stdout)["robot_steps_per_second"]
    return rates


def summarize(runs: Sequence[dict], kinds: Sequence[str], sets: Sequence[str], rates: dict) -> list:
    """One row per (set, kind): success with its Wilson interval and the other columns."""
    rows = []
    for group in sets:
        for kind in kinds:
            rs = [r for r in runs if r["kind"] == kind and (r["set"] == group or
                                                            (group == "traps" and r["set"].startswith("trap:")))]
            if not rs:
                continue
            n = len(rs)
            ok = sum(bool(r["success"]) for r in rs)
            lo, hi = wilson_interval(ok, n)
            valid = [r for r in rs if not r.get("error")]
            coll = [r["collisions_robot_robot"] + r["collisions_robot_obstacle"] for r in valid]
            times = [r["time_all_arrived"] for r in valid if r.get("time_all_arrived") is not None]
            paths = [r["path_ratio"] for r in valid if r.get("path_ratio") is not None]
            clear = [r["min_clearance"] for r in valid if r.get("min_clearance") is not None]
            rows.append({
                "set": group, "kind": kind, "runs": n, "success": ok, "ci_low": lo, "ci_high": hi,
                "runs_with_collisions": sum(c > 0 for c in coll),
                "collisions_per_run": sum(coll) / len(coll) if coll else None,
                "time_all_arrived": sum(times) / len(times) if times else None, "all_arrived_runs": len(times),
                "path_ratio": sum(paths) / len(paths) if paths else None,
                "min_clearance": min(clear) if clear else None,
                "robot_steps_per_second": rates.get(kind), "errors": n - len(valid),
            })
    return rows


def _f(x, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def markdown(rows: Sequence[dict], per_scenario: Sequence[dict], seeds: int, command: str) -> str:
    """The leaderboard table, then success per scenario and kind."""
    lines = [f"Produced by `{command}` ({seeds} seeds or layouts per scenario and trap family).", "",
             "| scenarios | kind | success (95 % Wilson) | runs with collisions | collisions per run "
             "| time to all arrived [s] | path / straight line | smallest clearance [m] | robot-steps/s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ci = f"{100 * r['ci_low']:.0f}–{100 * r['ci_high']:.0f} %"
        rate = "-" if r["robot_steps_per_second"] is None else f"{r['robot_steps_per_second']:.3g}"
        time_all = "-" if r["time_all_arrived"] is None else f"{r['time_all_arrived']:.1f} ({r['all_arrived_runs']})"
        lines.append(f"| {r['set']} | {r['kind']} | {r['success']}/{r['runs']} ({ci}) | {r['runs_with_collisions']} "
                     f"| {_f(r['collisions_per_run'], '.2f')} | {time_all} | {_f(r['path_ratio'], '.2f')} "
                     f"| {_f(r['min_clearance'], '.3f')} | {rate} |")
    errors = sum(r["errors"] for r in rows)
    lines += ["", "Time to all arrived: mean over the runs in which every robot arrived (their count in "
              "brackets). Path / straight line: mean over arrived robots of the path until arrival over "
              "the distance from the start to the goal disc. Smallest clearance: the smallest surface gap "
              "(robot–robot or robot–obstacle) of any run, negative = overlap depth. Robot-steps/s: "
              "`swarm_bench --controller KIND` (1,000 robots, one thread)."]
    if errors:
        lines += ["", f"{errors} runs raised an error (counted as failures): see runs.csv."]
    kinds = list(dict.fromkeys(r["kind"] for r in per_scenario))
    names = list(dict.fromkeys(r["set"] for r in per_scenario))
    cell = {(r["set"], r["kind"]): r for r in per_scenario}
    lines += ["", "Success per scenario:", "", "| scenario | " + " | ".join(kinds) + " |",
              "|---|" + "---|" * len(kinds)]
    for name in names:
        lines.append(f"| {name} | " + " | ".join(
            f"{cell[(name, k)]['success']}/{cell[(name, k)]['runs']}" if (name, k) in cell else "-" for k in kinds) + " |")
    return "\n".join(lines) + "\n"


def chart(rows: Sequence[dict], path: Path) -> None:
    """Grouped bars: success rate with Wilson error bars, one group per scenario set, one bar per kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    sets = list(dict.fromkeys(r["set"] for r in rows))
    kinds = list(dict.fromkeys(r["kind"] for r in rows))
    cell = {(r["set"], r["kind"]): r for r in rows}
    width = 0.8 / len(kinds)
    fig, ax = plt.subplots(figsize=(8, 4.2), dpi=120)
    cmap = plt.get_cmap("tab10")
    colors = [cmap(i % 10) for i in range(len(kinds))]  # tab10's own colours, in order
    for i, kind in enumerate(kinds):
        rate, low, high = [], [], []
        for group in sets:
            r = cell.get((group, kind))
            p = r["success"] / r["runs"] if r else np.nan
            rate.append(p)
            low.append(0.0 if r is None else max(0.0, p - r["ci_low"]))
            high.append(0.0 if r is None else max(0.0, r["ci_high"] - p))
        at = np.arange(len(sets)) - 0.4 + width * (i + 0.5)
        ax.bar(at, rate, width, yerr=[low, high], capsize=2, label=kind, color=colors[i % 10])
        for x, p in zip(at, rate):
            if not np.isnan(p):
                ax.text(x, 0.01, f"{100 * p:.0f}", ha="center", va="bottom", fontsize=7,
                        color="white" if p > 0.08 else "black")
    ax.set_xticks(np.arange(len(sets)), sets)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate (all arrived, no collision)")
    ax.legend(ncols=len(kinds), fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.08))
    ax.set_title("Success with 95 % Wilson intervals")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def compare(*, seeds: int = 50, out: str | os.PathLike = "runs/compare", kinds: Optional[Sequence[str]] = None,
            scenario_dir: str | os.PathLike = "scenarios", families: Optional[Sequence[str]] = None,
            workers: int = 2, bench: Optional[str] = None, doc: Optional[str | os.PathLike] = None,
            command: str = "swarmnav compare", progress: bool = True) -> Leaderboard:
    """Runs the leaderboard and writes OUT/runs.csv, OUT/leaderboard.md, OUT/leaderboard.png (and,
    with ``doc``, the table between the leaderboard markers of that page and the figure next to it)."""
    from ..scenario import traps

    families = list(traps.FAMILIES if families is None else families)
    kinds = list(main_kinds() if kinds is None else kinds)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tasks = plan(kinds, Path(scenario_dir), seeds, families)
    runs, started = [], time.perf_counter()
    with cf.ProcessPoolExecutor(max(1, workers)) as pool:
        for k, row in enumerate(pool.map(run_one, tasks, chunksize=1)):
            runs.append(row)
            if progress and (k + 1) % 50 == 0:
                print(f"compare: {k + 1}/{len(tasks)} runs, {time.perf_counter() - started:.0f} s", file=sys.stderr)
    rates = bench_rates(bench, kinds) if bench else {}
    sets = ["paper", "own", "traps"]
    rows = summarize(runs, kinds, sets, rates)
    per_scenario = summarize([{**r, "set": r["scenario"]} for r in runs], kinds,
                             list(dict.fromkeys(r["scenario"] for r in runs)), rates)
    text = markdown(rows, per_scenario, seeds, command)
    written = []
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=RUN_COLUMNS, extrasaction="ignore")
    w.writeheader()
    w.writerows(runs)
    atomic.write_bytes(out / "runs.csv", buf.getvalue().encode())
    written.append(out / "runs.csv")
    atomic.write_bytes(out / "leaderboard.md", text.encode())
    atomic.write_json(out / "leaderboard.json", {"rows": rows, "per_scenario": per_scenario, "bench": rates,
                                                 "seeds": seeds})
    chart(rows, out / "leaderboard.png")
    written += [out / "leaderboard.md", out / "leaderboard.json", out / "leaderboard.png"]
    if doc is not None:
        written += _into_doc(Path(doc), text, out / "leaderboard.png")
    return Leaderboard(runs=runs, rows=rows, markdown=text, written=written)


def _into_doc(doc: Path, text: str, figure: Path) -> list:
    """Replaces the block between the leaderboard markers of ``doc``; the figure goes to images/."""
    begin, end = "<!-- leaderboard:begin -->", "<!-- leaderboard:end -->"
    page = doc.read_text()
    if begin not in page or end not in page:
        raise ValueError(f"{doc}: no {begin} … {end} block to replace")
    head, rest = page.split(begin, 1)
    _, tail = rest.split(end, 1)
    doc.write_text(head + begin + "\n" + text + end + tail)
    image = doc.parent / "images" / "comparison.png"
    image.parent.mkdir(exist_ok=True)
    image.write_bytes(figure.read_bytes())
    return [doc, image]


def main_kinds() -> tuple:
    """The kinds on the leaderboard by default: every kind of the engine's registry except
    target_only (a sanity check, not a method)."""
    from .._engine import core

    return tuple(k for k in core.controller_kinds() if k != "target_only")
