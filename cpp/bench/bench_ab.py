#!/usr/bin/env python3
"""Compares two swarm_bench binaries (A = before, B = after) on the same arguments, or one binary
with and without extra arguments (``--b-extra``: B is A's binary, unless --b names another, run
with them added).

Runs alternate A, B, A, B, ... so that both see the same host; each run can wait for an idle
host first. Prints the medians, the spreads and the median of the paired ratios B/A.

    python3 cpp/bench/bench_ab.py --a OLD/swarm_bench --b NEW/swarm_bench --runs 5 --quiet 0.9 \\
        -- --robots 10000 --steps 150 --threads 1
    python3 cpp/bench/bench_ab.py --a build/bench/cpp/swarm_bench --b-extra="--safety on" --runs 7 \\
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
    ap.add_argument("--b", help="swarm_bench after (default: the --a binary)")
    ap.add_argument("--b-extra", default="", help="arguments B runs with besides the shared ones")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--quiet", type=float, default=0.0, help="wait for this idle share before each run (0: no)")
    ap.add_argument("--patience", type=float, default=600)
    ap.add_argument("args", nargs=argparse.REMAINDER, help="-- then the swarm_bench arguments")
    a = ap.parse_args()
    args = [x for x in a.args if x != "--"]
    if a.b is None and not a.b_extra:
        ap.error("give --b, --b-extra or both")
    runs = ((a.a, args, []), (a.b or a.a, args + a.b_extra.split(), []))
    for _ in range(a.runs):
        for binary, arguments, out in runs:
            if a.quiet > 0:
                wait_for_quiet(a.quiet, a.patience)
            out.append(rate(binary, arguments))
    ra, rb = runs[0][2], runs[1][2]
    pairs = [y / x for x, y in zip(ra, rb)]
    print(f"{' '.join(args)}{' (B: ' + a.b_extra + ')' if a.b_extra else ''}: A {statistics.median(ra):.3g} ({min(ra):.3g}–{max(ra):.3g})  "
          f"B {statistics.median(rb):.3g} ({min(rb):.3g}–{max(rb):.3g})  "
          f"B/A {statistics.median(pairs):.2f} (paired, {min(pairs):.2f}–{max(pairs):.2f})")


if __name__ == "__main__":
    main()
