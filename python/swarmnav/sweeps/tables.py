"""The run table (parquet, CSV) and the summary (CSV, Markdown) with Wilson intervals."""
from __future__ import annotations

import collections
import csv
import io
import json
import math
from pathlib import Path
from typing import Any, Sequence

from .. import atomic

STATUSES = ("ok", "invalid", "diverged", "error")
#: 95 % two-sided normal quantile, for the Wilson interval.
Z95 = 1.959963984540054

#: Columns every results table has, in order; the grid keys come after ``variant``.
KEY_COLUMNS = ("scenario", "variant")
RESULT_COLUMNS = (
    "seed", "status", "message", "success", "arrived", "robots",
    "collisions_robot_robot", "collisions_robot_obstacle", "time_to_goal_mean", "time_to_goal_max",
    "min_clearance_robot_robot", "min_clearance_robot_obstacle", "steps", "sim_time", "wall_time", "task_time",
)
INT_COLUMNS = {"seed", "arrived", "robots", "collisions_robot_robot", "collisions_robot_obstacle", "steps"}
FLOAT_COLUMNS = {"time_to_goal_mean", "time_to_goal_max", "min_clearance_robot_robot",
                  "min_clearance_robot_obstacle", "sim_time", "wall_time", "task_time"}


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


def grid_kind(values: list) -> str:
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


def results_table(rows: Sequence[dict], grid_keys: Sequence[str]):
    """The run table as a pyarrow Table with fixed column types (nullable where a run has no value)."""
    import pyarrow as pa

    columns, fields = {}, []
    for name in KEY_COLUMNS:
        columns[name] = [r[name] for r in rows]
        fields.append(pa.field(name, pa.string()))
    for name in grid_keys:
        values = [r.get(name) for r in rows]
        kind = grid_kind(values)
        if kind == "json":
            values = [None if v is None else json.dumps(v) for v in values]
        columns[name] = values
        fields.append(pa.field(name, {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64(),
                                      "str": pa.string(), "json": pa.string()}[kind]))
    for name in RESULT_COLUMNS:
        columns[name] = [r.get(name) for r in rows]
        if name in INT_COLUMNS:
            typ = pa.int64()
        elif name in FLOAT_COLUMNS:
            typ = pa.float64()
            columns[name] = [None if v is None else float(v) for v in columns[name]]
        elif name == "success":
            typ = pa.bool_()
        else:
            typ = pa.string()
        fields.append(pa.field(name, typ))
    schema = pa.schema(fields)
    return pa.table({f.name: pa.array(columns[f.name], type=f.type) for f in fields}, schema=schema)


def to_pandas(table):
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


def write_outputs(out: Path, rows: Sequence[dict], grid_keys: Sequence[str]):
    """results.parquet, results.csv, summary.csv, summary.md, each replaced atomically."""
    import pyarrow.parquet as pq

    table = results_table(rows, grid_keys)
    with atomic.atomic_open(out / "results.parquet", "wb") as f:
        pq.write_table(table, f)
    df = to_pandas(table)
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
