#!/usr/bin/env python3
"""The safety layer's proof by test at any size: randomized dense scenes, contacts counted.

    python3 cpp/bench/safety_scenes.py --scenes 1000 --seed 0            # the CI set (seed 0, 0-999)
    python3 cpp/bench/safety_scenes.py --scenes 5000 --seed 1 --jobs 2   # a longer run
    python3 cpp/bench/safety_scenes.py --scenes 200 --compare-off        # what the layer is worth
    python3 cpp/bench/safety_scenes.py --scenes 1000 --noise 1 --jobs 2  # with sensing noise (NOISE below)

Each scene is ``swarmnav.scenario.dense_scenes.document(index, seed)``. A scene counts as bad when
any contact was recorded (robot-robot or robot-obstacle) or its minimum clearance is negative; the
bad ones are listed with what they are, so that each can be replayed with ``--only INDEX``.
``--compare-off`` runs every scene a second time with the layer off and prints both tallies.
``--noise L`` adds sensing noise to every scene, L times NOISE (the layer's margin grows with it,
docs/controller.md: graceful degradation, not a guarantee). Scenes whose starts the loader refuses (a trap layout drawn for smaller robots) are skipped and
counted.
"""
from __future__ import annotations

import argparse
import multiprocessing
import sys
import time

import swarmnav
from swarmnav.scenario import ScenarioError, dense_scenes, parse_scenario


#: The sensing noise of --noise 1: a good lidar's range noise, neighbour estimates of 5 cm and
#: 5 cm/s, and the robot's own velocity known to 2 cm/s.
NOISE = {"ray_noise": 0.02, "neighbour_position_noise": 0.05, "neighbour_velocity_noise": 0.05,
         "self_velocity_noise": 0.02}


def run_scene(job: tuple[int, int, float, bool, float]) -> dict:
    """One scene's outcome: contacts, clearances and arrivals, or why it was skipped."""
    index, seed, duration, safety, noise = job
    doc = dense_scenes.document(index, seed=seed, duration=duration)
    doc["controller"]["safety"] = safety
    if noise > 0:
        doc["sensing"] = {key: round(value * noise, 6) for key, value in NOISE.items()}
    try:
        scenario = parse_scenario(doc)
    except ScenarioError as e:
        return {"index": index, "name": doc["name"], "skipped": str(e).splitlines()[0]}
    m = swarmnav.run(scenario, threads=1, progress=False).metrics
    contacts = m["collisions"]["robot_robot"] + m["collisions"]["robot_obstacle"]
    clearance = min((v for v in m["min_clearance"].values() if v is not None), default=float("inf"))
    return {"index": index, "name": doc["name"], "controller": doc["controller"]["kind"],
            "robot": doc["robot"], "acceleration": doc.get("actuation", {}).get("max_acceleration"),
            "contacts": contacts, "clearance": clearance, "arrived": m["arrived"], "robots": m["robots"]}


def is_bad(outcome: dict) -> bool:
    return "skipped" not in outcome and (outcome["contacts"] > 0 or outcome["clearance"] < 0)


def run_set(indices, seed: int, duration: float, safety: bool, jobs: int, noise: float = 0.0) -> list[dict]:
    work = [(i, seed, duration, safety, noise) for i in indices]
    if jobs <= 1:
        return [run_scene(w) for w in work]
    with multiprocessing.get_context("spawn").Pool(jobs) as pool:
        return pool.map(run_scene, work, chunksize=8)


def tally(outcomes: list[dict]) -> str:
    ran = [o for o in outcomes if "skipped" not in o]
    bad = [o for o in ran if is_bad(o)]
    contacts = sum(o["contacts"] for o in ran)
    clearance = min((o["clearance"] for o in ran), default=float("nan"))
    return (f"{len(ran)} scenes ran ({len(outcomes) - len(ran)} skipped), {len(bad)} with a contact or an "
            f"overlap, {contacts} contacts in all, least clearance {clearance:.4f} m")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=1000, help="how many scenes (indices 0..N-1)")
    ap.add_argument("--seed", type=int, default=0, help="the set's seed")
    ap.add_argument("--duration", type=float, default=8.0, help="simulated seconds per scene")
    ap.add_argument("--jobs", type=int, default=1, help="scenes run in parallel processes")
    ap.add_argument("--only", type=int, nargs="*", help="run just these indices, each listed")
    ap.add_argument("--compare-off", action="store_true", help="also run every scene with the layer off")
    ap.add_argument("--noise", type=float, default=0.0, help="sensing noise, this many times NOISE (default 0)")
    args = ap.parse_args(argv)
    indices = args.only if args.only else range(args.scenes)
    start = time.perf_counter()
    outcomes = run_set(indices, args.seed, args.duration, True, args.jobs, args.noise)
    print(f"safety on:  {tally(outcomes)}  ({time.perf_counter() - start:.0f} s)")
    for o in outcomes:
        if is_bad(o) or args.only:
            print("  ", o)
    if args.compare_off:
        off = run_set(indices, args.seed, args.duration, False, args.jobs, args.noise)
        print(f"safety off: {tally(off)}")
    return 1 if any(is_bad(o) for o in outcomes) else 0


if __name__ == "__main__":
    sys.exit(main())
