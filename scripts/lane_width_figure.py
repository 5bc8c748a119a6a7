#!/usr/bin/env python3
"""Lane width against success, each controller kind: docs/comparison.md, "Narrow lanes".

    python scripts/lane_width_figure.py --seeds 5 --workers 2 --out docs/images/lane_width.png

Shelving across the way: four shelves 8 m long and 0.6 m deep with three aisles between them
(clear width 1.5 to 4 robot diameters), the outer shelves joined to a barrier 30 m across, so the
only way is along an aisle; twelve robots of radius 0.25 m start 8 m before them (3 columns, 1.2 m
apart, 0.3 m jitter) and head for a goal 8 m past them. Seed s jitters the starts. Prints a Markdown table
(successes and the share of robots arrived) and draws the success rate against the width.
"""
from __future__ import annotations

import argparse
import multiprocessing

WIDTHS = (1.5, 2.0, 2.5, 3.0, 3.5, 4.0)  # robot diameters
KINDS = ("paper", "orca", "social_force", "bug2", "potential_field")
RADIUS = 0.25


def document(width_in_diameters: float, kind: str, seed: int) -> dict:
    """Shelving: three aisles of the width between four shelves (8 m long, 0.6 m deep), the
    outer shelves joined to a barrier 30 m across, so the only way is along an aisle."""
    clear = width_in_diameters * 2 * RADIUS
    depth, length, span, t = 0.6, 8.0, 15.0, 0.2
    pitch = clear + depth
    ys = [(k - 1.5) * pitch for k in range(4)]  # the shelves' centre lines
    shelves = [{"box": {"center": [0.0, round(y, 4)], "size": [length, depth]}} for y in ys]
    top, bottom = ys[-1] + depth / 2, ys[0] - depth / 2
    walls = [{"wall": {"points": [[-length / 2 + t / 2, round(top - t / 2, 4)], [-length / 2 + t / 2, span]], "thickness": t}},
             {"wall": {"points": [[-length / 2 + t / 2, round(bottom + t / 2, 4)], [-length / 2 + t / 2, -span]], "thickness": t}}]
    return {"name": f"aisles-{width_in_diameters:g}d", "world": {"dt": 0.03, "duration": 180, "seed": seed},
            "robot": {"radius": RADIUS},
            "controller": {"kind": kind},
            "groups": [{"name": "swarm", "count": 12, "target": [12.0, 0.0], "goal_radius": 2.0,
                        "start": {"grid": {"center": [-12.0, 0.0], "spacing": 1.2, "columns": 3}, "jitter": 0.3}}],
            "obstacles": shelves + walls}


def run_one(job: tuple[float, str, int]) -> tuple[float, str, int, bool, int, int]:
    import swarmnav
    from swarmnav.scenario import parse_scenario

    width, kind, seed = job
    m = swarmnav.run(parse_scenario(document(width, kind, seed)), threads=1, progress=False).metrics
    return width, kind, seed, bool(m["success"]), m["arrived"], m["robots"]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="docs/images/lane_width.png")
    args = ap.parse_args(argv)
    jobs = [(w, k, s) for w in WIDTHS for k in KINDS for s in range(args.seeds)]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs, chunksize=4)
    success = {(w, k): 0 for w in WIDTHS for k in KINDS}
    arrived = {(w, k): [0, 0] for w in WIDTHS for k in KINDS}
    for w, k, _, ok, a, n in results:
        success[(w, k)] += ok
        arrived[(w, k)][0] += a
        arrived[(w, k)][1] += n
    print("| lane width [robot diameters] | " + " | ".join(KINDS) + " |")
    print("|---|" + "---|" * len(KINDS))
    for w in WIDTHS:
        cells = [f"{success[(w, k)]}/{args.seeds} ({arrived[(w, k)][0] / arrived[(w, k)][1]:.0%})" for k in KINDS]
        print(f"| {w:g} ({w * 2 * RADIUS:.2f} m) | " + " | ".join(cells) + " |")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=120)
    for k in KINDS:
        ax.plot(WIDTHS, [success[(w, k)] / args.seeds for w in WIDTHS], marker="o", label=k)
    ax.set_xlabel("lane width [robot diameters]")
    ax.set_ylabel(f"success rate ({args.seeds} seeds)")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title("12 robots through 8 m aisles between shelves")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
