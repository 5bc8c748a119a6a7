#!/usr/bin/env python3
"""The paper kind's time until every robot has arrived over ORCA's, where the way is open.

    python scripts/efficiency_table.py runs/compare/runs.csv [--seeds 5]

Reads the leaderboard's runs (``swarmnav compare``: seed s is world.seed s with 0.3 m start
jitter) and prints, per open scenario, the median over seeds 0..N-1 of the paired ratio
paper / ORCA of the time until every robot arrived, over the seeds where both succeed, and each
kind's mean path over the straight line (docs/comparison.md, "Efficiency").
"""
from __future__ import annotations

import argparse
import csv
import statistics
from collections import defaultdict

OPEN = ("open-field", "crossing-groups", "funnel-corridor", "head-on-swap", "paper-corridor", "cylinder-forest",
        "swarm-100")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", help="runs.csv of swarmnav compare")
    ap.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 (default 5)")
    args = ap.parse_args(argv)
    runs: dict = defaultdict(dict)  # (scenario, seed) -> kind -> row
    with open(args.runs, newline="") as f:
        for row in csv.DictReader(f):
            if row["scenario"] in OPEN and int(row["seed"]) < args.seeds:
                runs[(row["scenario"], int(row["seed"]))][row["kind"]] = row
    print(f"| scenario | paper / ORCA, time to all arrived (median, seeds 0-{args.seeds - 1} both succeed) "
          "| seeds | paper path / straight | ORCA path / straight |")
    print("|---|---:|---:|---:|---:|")
    for name in OPEN:
        ratios, paths = [], defaultdict(list)
        for seed in range(args.seeds):
            kinds = runs.get((name, seed), {})
            for kind in ("paper", "orca"):
                if kind in kinds and kinds[kind]["path_ratio"]:
                    paths[kind].append(float(kinds[kind]["path_ratio"]))
            if all(k in kinds and kinds[k]["success"] == "True" and kinds[k]["time_all_arrived"] for k in ("paper", "orca")):
                ratios.append(float(kinds["paper"]["time_all_arrived"]) / float(kinds["orca"]["time_all_arrived"]))
        ratio = f"{statistics.median(ratios):.2f}" if ratios else "-"
        mean = {k: f"{statistics.fmean(v):.2f}" if v else "-" for k, v in ((k, paths[k]) for k in ("paper", "orca"))}
        print(f"| {name} | {ratio} | {len(ratios)} | {mean['paper']} | {mean['orca']} |")


if __name__ == "__main__":
    main()
