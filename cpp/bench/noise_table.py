#!/usr/bin/env python3
"""What each robot model (sensor noise, actuation, kinematics) costs: swarm_bench --model KEY=VALUE.

    python3 cpp/bench/noise_table.py --bench build/bench/cpp/swarm_bench --robots 10000 --steps 150 --runs 5

Every model alone at a typical value, then all the sensing noise together, round-robin with the
plain run (a busy spell of the host hits them alike); one thread, the paper controller, the
standard scene. Each row's cost is the median of the paired ratios plain / with the model (each
ratio from two runs made back to back), so it holds even when the host's speed drifts.
"""
import argparse
import json
import os
import statistics
import subprocess

# (row name, --model arguments)
MODELS = [
    ("none (the truth)", []),
    ("ray_noise 0.02 m", ["ray_noise=0.02"]),
    ("ray_noise_relative 0.01", ["ray_noise_relative=0.01"]),
    ("ray_dropout 0.1", ["ray_dropout=0.1"]),
    ("ray_spurious 0.01", ["ray_spurious=0.01"]),
    ("neighbour_position_noise 0.05 m", ["neighbour_position_noise=0.05"]),
    ("neighbour_velocity_noise 0.05 m/s", ["neighbour_velocity_noise=0.05"]),
    ("neighbour_miss 0.1", ["neighbour_miss=0.1"]),
    ("latency_steps 3", ["latency_steps=3"]),
    ("field_of_view 120°", ["field_of_view=120"]),
    ("self_position_noise 0.02 m", ["self_position_noise=0.02"]),
    ("self_velocity_noise 0.02 m/s", ["self_velocity_noise=0.02"]),
    ("odometry_drift 0.01 m/√s", ["odometry_drift=0.01"]),
    ("rays_hit_robots", ["rays_hit_robots=1"]),
    ("velocity_noise 0.05 m/s", ["velocity_noise=0.05"]),
    ("max_acceleration 4 m/s²", ["max_acceleration=4"]),
    ("lag 0.1 s", ["lag=0.1"]),
    ("kinematics unicycle", ["kinematics=unicycle"]),
    ("all sensing noise above (not rays_hit_robots)",
     ["ray_noise=0.02", "ray_noise_relative=0.01", "ray_dropout=0.1", "ray_spurious=0.01",
      "neighbour_position_noise=0.05", "neighbour_velocity_noise=0.05", "neighbour_miss=0.1", "latency_steps=3",
      "self_position_noise=0.02", "self_velocity_noise=0.02", "odometry_drift=0.01"]),
]


def run(bench, args, models):
    cmd = [bench, *args, "--json"]
    for m in models:
        cmd += ["--model", m]
    return json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", required=True, help="path of the swarm_bench binary")
    ap.add_argument("--robots", type=int, default=10000)
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    args = ["--robots", str(a.robots), "--steps", str(a.steps), "--threads", "1"]
    results = {name: [] for name, _ in MODELS}
    load_start = os.getloadavg()
    for _ in range(a.runs):
        for name, models in MODELS:
            results[name].append(run(a.bench, args, models))
    load = os.getloadavg()
    plain = results[MODELS[0][0]]
    print(f"swarm_bench {' '.join(args)} [--model ...], median of {a.runs} runs; load average "
          f"{load_start[0]:.1f} at the start, {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} at the end")
    print()
    print("| model | robot-steps/s (median) | CPU robot-steps/s | cost × (paired, min–max) | ns per robot-step added |")
    print("|---|---:|---:|---:|---:|")
    for name, _ in MODELS:
        rs = results[name]
        rate = statistics.median(r["robot_steps_per_second"] for r in rs)
        cpu = statistics.median(r["robot_steps_per_cpu_second"] for r in rs)
        pairs = [p["robot_steps_per_second"] / r["robot_steps_per_second"] for p, r in zip(plain, rs)]
        added = statistics.median(1e9 / r["robot_steps_per_second"] - 1e9 / p["robot_steps_per_second"]
                                  for p, r in zip(plain, rs))
        cost = f"{statistics.median(pairs):.2f} ({min(pairs):.2f}–{max(pairs):.2f})" if rs is not plain else "1"
        print(f"| {name} | {rate:.3g} | {cpu:.3g} | {cost} | {added:.0f} |" if rs is not plain else
              f"| {name} | {rate:.3g} | {cpu:.3g} | 1 | 0 |")


if __name__ == "__main__":
    main()
