#!/usr/bin/env python3
"""Runs swarm_bench --controller KIND for every controller kind and prints the BENCHMARKS.md table.

    python3 cpp/bench/kinds_table.py --bench build/bench/cpp/swarm_bench --robots 1000 --runs 5

Round-robin over the kinds (a busy spell of the host hits them alike); medians of wall-clock and of
process-CPU robot-steps/s (the CPU figure is steadier on a shared host), one thread.
"""
import argparse
import json
import os
import statistics
import subprocess

KINDS = ["paper", "orca", "social_force", "bug2", "potential_field", "target"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", required=True, help="path of the swarm_bench binary")
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    results = {k: [] for k in KINDS}
    for _ in range(a.runs):
        for kind in KINDS:
            out = subprocess.run([a.bench, "--controller", kind, "--robots", str(a.robots), "--steps", str(a.steps),
                                  "--threads", str(a.threads), "--json"], capture_output=True, text=True, check=True)
            results[kind].append(json.loads(out.stdout))
    load = os.getloadavg()
    print(f"{a.robots} robots, {a.steps} steps, {a.threads} thread(s), median of {a.runs} runs; "
          f"load average at the end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}")
    print()
    print("| controller | robot-steps/s (wall) | robot-steps/s (CPU) | decide share | collisions in the run |")
    print("|---|---:|---:|---:|---:|")
    for kind in KINDS:
        rs = results[kind]
        wall = statistics.median(r["robot_steps_per_second"] for r in rs)
        cpu = statistics.median(r["robot_steps_per_cpu_second"] for r in rs)
        decide = statistics.median(r["phase_shares"]["decide"] for r in rs)
        coll = rs[0]["collisions"]["robot_robot"] + rs[0]["collisions"]["robot_obstacle"]
        print(f"| `{kind}` | {wall:.3g} | {cpu:.3g} | {100 * decide:.0f} % | {coll} |")


if __name__ == "__main__":
    main()
