#!/usr/bin/env python3
"""swarm_bench against RVO2 (ORCA) on the same scene, interleaved in one run.

    python3 cpp/bench/rvo_table.py --bench build/bench/cpp/swarm_bench --rvo SCRATCH/rvo_bench \\
        [--rvo-omp SCRATCH/rvo_bench_omp] --robots 10000 --steps 150 --runs 5

The RVO2 driver is not part of the project (it is built from a snapshot of RVO2 outside the
repository; see BENCHMARKS.md): `rvo_bench N steps spacing density seed` prints robot-steps/s on
swarm_bench's standard scene. With --rvo-omp (RVO2 built with OpenMP) the two-thread rows run
it with OMP_NUM_THREADS=2. Runs alternate swarm_bench, RVO2, swarm_bench, ... per thread count,
so each ratio compares two runs made back to back; the table gives the medians and the median of
those paired ratios, with the load average before and after.
"""
import argparse
import json
import os
import re
import statistics
import subprocess


def swarm(bench, n, steps, threads):
    out = subprocess.run([bench, "--robots", str(n), "--steps", str(steps), "--threads", str(threads), "--json"],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)["robot_steps_per_second"]


def rvo(binary, n, steps, threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out = subprocess.run([binary, str(n), str(steps), "2.5", "1", "1"], capture_output=True, text=True, check=True,
                         env=env).stdout
    return float(re.search(r"robot-steps/s=([0-9.e+]+)", out).group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", required=True)
    ap.add_argument("--rvo", required=True, help="rvo_bench built against RVO2 without OpenMP")
    ap.add_argument("--rvo-omp", help="rvo_bench built against RVO2 with OpenMP (for the 2-thread rows)")
    ap.add_argument("--robots", type=int, nargs="*", default=[10000])
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    configs = [(n, 1, a.rvo) for n in a.robots] + ([(n, 2, a.rvo_omp) for n in a.robots] if a.rvo_omp else [])
    res = {c: ([], []) for c in configs}
    load0 = os.getloadavg()
    for _ in range(a.runs):
        for c in configs:
            n, t, binary = c
            steps = max(a.steps, a.steps * 10000 // n)
            res[c][0].append(swarm(a.bench, n, steps, t))
            res[c][1].append(rvo(binary, n, steps, t))
    load1 = os.getloadavg()
    print(f"median of {a.runs} interleaved runs; load average {load0[0]:.1f} before, "
          f"{load1[0]:.1f} / {load1[1]:.1f} / {load1[2]:.1f} after")
    print()
    print("| N | threads | swarm_bench robot-steps/s | RVO2 robot-steps/s | swarm_bench / RVO2 (paired, min–max) |")
    print("|---:|---:|---:|---:|---:|")
    for c in configs:
        s, r = res[c]
        pairs = [x / y for x, y in zip(s, r)]
        print(f"| {c[0]:,} | {c[1]} | {statistics.median(s):.3g} ({min(s):.3g}–{max(s):.3g}) | "
              f"{statistics.median(r):.3g} ({min(r):.3g}–{max(r):.3g}) | "
              f"{statistics.median(pairs):.2f} ({min(pairs):.2f}–{max(pairs):.2f}) |")


if __name__ == "__main__":
    main()
