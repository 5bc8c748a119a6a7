#!/usr/bin/env python3
"""Compares two swarm_bench binaries (A = before, B = after) on the same arguments.

Runs alternate A, B, A, B, ... so that both see the same host; each run can wait for an idle
host first. Prints the medians, the spreads and the median of the paired ratios B/A.

    python3 cpp/bench/bench_ab.py --a OLD/swarm_bench --b NEW/swarm_bench --runs 5 --quiet 0.9 \\
        -- --robots 10000 --steps 150 --threads 1
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_table import wait_for_quiet  # noqa: E402


def rate(binary, args):
    out = subprocess.run([binary, *args, "--json"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["robot_steps_per_second"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", required=True, help="swarm_bench before")
    ap.add_argument("--b", required=True, help="swarm_bench after")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--quiet", type=float, default=0.0, help="wait for this idle share before each run (0: no)")
    ap.add_argument("--patience", type=float, default=600)
    ap.add_argument("args", nargs=argparse.REMAINDER, help="-- then the swarm_bench arguments")
    a = ap.parse_args()
    args = [x for x in a.args if x != "--"]
    ra, rb = [], []
    for _ in range(a.runs):
        for binary, out in ((a.a, ra), (a.b, rb)):
            if a.quiet > 0:
                wait_for_quiet(a.quiet, a.patience)
            out.append(rate(binary, args))
    pairs = [y / x for x, y in zip(ra, rb)]
    print(f"{' '.join(args)}: A {statistics.median(ra):.3g} ({min(ra):.3g}–{max(ra):.3g})  "
          f"B {statistics.median(rb):.3g} ({min(rb):.3g}–{max(rb):.3g})  "
          f"B/A {statistics.median(pairs):.2f} (paired, {min(pairs):.2f}–{max(pairs):.2f})")


if __name__ == "__main__":
    main()
