#!/usr/bin/env python3
"""Runs swarm_bench over the BENCHMARKS.md grid and prints the table.

For every robot count N and thread count T (and, with --bodies both, with and without the Box2D
robot mirror) it runs swarm_bench --json K times, round-robin over the configurations so that a
busy spell of the host hits all of them alike, and reports the median robot-steps/s, the spread,
the phase shares of the median run and the ratios the targets are stated in.

    python3 cpp/bench/bench_table.py --bench build/bench/cpp/swarm_bench --runs 5 > table.md

Every run's JSON goes to --raw (one object per line) for later checking.
"""
import argparse
import json
import statistics
import subprocess
import sys
import time

# Steps per run: each run lasts at least about a second on this class of machine (2 cores),
# except N = 1e5, where fewer steps are enough (and memory, not time, is the point).
STEPS = {100: 15000, 1000: 1500, 10000: 150, 100000: 20}


def idle_fraction(seconds=1.0):
    """Share of the host's CPU time that was idle over the next `seconds` (from /proc/stat)."""
    def sample():
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        return v[3] + v[4], sum(v)  # idle + iowait, total
    i0, t0 = sample()
    time.sleep(seconds)
    i1, t1 = sample()
    return (i1 - i0) / max(1, t1 - t0)


def wait_for_quiet(threshold, patience):
    """Waits until the host has been at least `threshold` idle over one second (at most `patience` s)."""
    start = time.time()
    while time.time() - start < patience:
        if idle_fraction() >= threshold:
            return True
    return False


def run(bench, n, threads, bodies, seed):
    cmd = [bench, "--robots", str(n), "--steps", str(STEPS[n]), "--threads", str(threads), "--seed", str(seed), "--json"]
    if not bodies:
        cmd.append("--no-bodies")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return " ".join(cmd[1:]), json.loads(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", required=True, help="path of the swarm_bench binary")
    ap.add_argument("--runs", type=int, default=5, help="runs per configuration (median of these)")
    ap.add_argument("--robots", type=int, nargs="*", default=sorted(STEPS), choices=sorted(STEPS))
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--bodies", choices=["on", "off", "both"], default="both")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--raw", help="append every run's JSON here")
    ap.add_argument("--quiet", type=float, default=0.0,
                    help="before each run, wait until the host was this idle over a second (0.9: other "
                         "jobs share the machine); 0 = do not wait")
    ap.add_argument("--patience", type=float, default=600, help="longest wait for a quiet host, s")
    a = ap.parse_args()
    bodies = {"on": [True], "off": [False], "both": [True, False]}[a.bodies]
    configs = [(n, t, b) for b in bodies for n in a.robots for t in a.threads]
    results = {c: [] for c in configs}
    commands = {}
    raw = open(a.raw, "a") if a.raw else None
    noisy = 0
    for k in range(a.runs):
        for c in configs:
            if a.quiet > 0 and not wait_for_quiet(a.quiet, a.patience):
                noisy += 1
            cmd, d = run(a.bench, *c, a.seed)
            commands[c] = cmd
            results[c].append(d)
            if raw:
                raw.write(json.dumps(d) + "\n")
                raw.flush()
            print(f"run {k + 1}/{a.runs}: N={c[0]} T={c[1]} bodies={'on' if c[2] else 'off'}: "
                  f"{d['robot_steps_per_second']:.3g} robot-steps/s", file=sys.stderr)

    def median_run(c):
        runs = sorted(results[c], key=lambda d: d["robot_steps_per_second"])
        return runs[len(runs) // 2]

    def med(c):
        return statistics.median(d["robot_steps_per_second"] for d in results[c])

    print("| mirror | N | threads | steps | robot-steps/s (median) | min–max | ms/step | ns/robot-step | "
          "sense / decide / commit / monitor | neighbours | ray hits | vs 1 thread (paired) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|")
    for c in configs:
        n, t, b = c
        d = median_run(c)
        rates = [x["robot_steps_per_second"] for x in results[c]]
        s = d["phase_shares"]
        one = (n, 1, b)
        speedup = ""
        if one in results and t != 1:
            # Paired: the k-th run of each thread count ran back to back, so their ratio sees
            # the same host; the median of those ratios is steadier than a ratio of medians.
            pairs = [x["robot_steps_per_second"] / y["robot_steps_per_second"] for x, y in zip(results[c], results[one])]
            speedup = f"{statistics.median(pairs):.2f}× ({min(pairs):.2f}–{max(pairs):.2f})"
        print(f"| {'on' if b else 'off'} | {n:,} | {t} | {d['steps']} | {med(c):.3g} | {min(rates):.3g}–{max(rates):.3g} | "
              f"{d['ms_per_step']:.3g} | {1e9 / med(c):.0f} | "
              f"{100 * s['sense']:.0f} / {100 * s['decide']:.0f} / {100 * s['commit']:.0f} / {100 * s['monitor']:.0f} % | "
              f"{d['neighbours_per_robot']:.2f} | {d['ray_hits_per_robot']:.2f} | {speedup} |")
    print()
    for b in bodies:
        if (1000, 1, b) in results and (100000, 1, b) in results:
            ratio = med((1000, 1, b)) / med((100000, 1, b))
            print(f"- mirror {'on' if b else 'off'}: per-robot cost at N = 100,000 / at N = 1,000 (1 thread): {ratio:.2f}")
    if a.quiet > 0:
        print(f"- each run started once the host had been ≥ {100 * a.quiet:.0f} % idle for a second"
              + (f" ({noisy} runs started without, after {a.patience:.0f} s of waiting)" if noisy else ""))
    print()
    print("Commands (each run K times):")
    print()
    for c in configs:
        print(f"    swarm_bench {commands[c]}")


if __name__ == "__main__":
    main()
