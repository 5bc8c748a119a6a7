#!/usr/bin/env python3
"""Success and collisions over seeds for every scenario, any controller kinds (default: paper and the ablation).

    python scripts/scenario_table.py --seeds 20 --jitter 0.3 [--workers 2] [SCENARIO ...]

Prints a Markdown table (the one in docs/scenarios.md). Seed s runs with world.seed=s and
every group's start jitter set to --jitter (seed 0 with --jitter 0 is the file as written).
``--traps u,v,nested,room,comb,spiral`` adds random trap families (swarmnav.traps): there
seed s is the layout itself (trap-FAMILY-s); ``--traps all`` is every family, ``--traps harder``
the long wall, maze, bay, counterflow, crowd and slit families. ``--layouts N`` runs trap
families over N layouts (default: --seeds). ``--failures DIR`` saves every failing run of the
first controller into DIR/NAME (``swarmnav plot DIR/NAME`` draws it).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import sys
from pathlib import Path

from swarmnav import _core

# Every kind of the engine's registry, and the ablation.
CONTROLLERS = {k: ([] if k == "paper" else [f"controller.kind={k}"]) for k in _core.controller_kinds()}
# The paper's controller with clustering, F_perp, F_g and the priority system off.
CONTROLLERS["ablation"] = ["controller.use_clustering=false", "controller.use_perpendicular=false",
                           "controller.use_gyroscopic=false", "controller.use_priority=false",
                           "controller.use_sensed_map=false"]


def one(job):
    path, seed, jitter, controller, extra, failures = job
    import swarmnav

    if path.startswith("trap:"):  # a random trap family: seed picks the layout
        from swarmnav import traps

        s = swarmnav.parse_scenario(traps.document(path[5:], seed), source=path,
                                    overrides=CONTROLLERS[controller] + list(extra))
    else:
        s0 = swarmnav.load_scenario(path)
        overrides = [f"world.seed={seed}"] + [f"groups.{g}.start.jitter={jitter}" for g in range(len(s0.groups))]
        s = swarmnav.load_scenario(path, overrides + CONTROLLERS[controller] + list(extra))
    r = swarmnav.run(s, threads=1, progress=False)
    if failures and not r.metrics["success"]:
        r.save(Path(failures) / f"{Path(path).stem if not path.startswith('trap:') else path[5:]}-{controller}-{seed}")
    return path, controller, seed, r.metrics


def families(spec: str) -> list[str]:
    """The trap families named by --traps (comma list, or 'all', 'classic', 'harder')."""
    from swarmnav import traps

    named = {"all": traps.FAMILIES, "classic": traps.CLASSIC, "harder": traps.HARDER}
    return [f for part in spec.split(",") if part for f in named.get(part, (part,))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--jitter", type=float, default=0.3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--controllers", default="paper,ablation",
                    help="comma-separated: paper, ablation (paper minus clustering, F_perp, F_g, priority), or a kind")
    ap.add_argument("--set", dest="extra", action="append", default=[])
    ap.add_argument("--traps", default="", help="also random trap families, e.g. u,v,room (swarmnav.traps)")
    ap.add_argument("--layouts", type=int, default=None, help="layouts per trap family (default: --seeds)")
    ap.add_argument("--failures", default="", help="save failing runs of the first controller here")
    ap.add_argument("--only-traps", action="store_true", help="no scenario files, only the --traps families")
    ap.add_argument("--verbose", action="store_true", help="print every failing run")
    a = ap.parse_args()
    paths = a.scenarios or ([] if a.only_traps else sorted(str(p) for p in Path("scenarios").glob("*.yaml")))
    paths += [f"trap:{f}" for f in families(a.traps)]
    controllers = a.controllers.split(",")
    layouts = a.seeds if a.layouts is None else a.layouts
    jobs = [(p, s, a.jitter, c, a.extra, a.failures if c == controllers[0] else "")
            for p in paths for c in controllers for s in range(layouts if p.startswith("trap:") else a.seeds)]
    rows: dict = {}
    with cf.ProcessPoolExecutor(a.workers) as pool:
        for path, c, seed, m in pool.map(one, jobs, chunksize=1):
            rows.setdefault((path, c), []).append((seed, m))
            if a.verbose and not m["success"]:
                print(f"  fail {Path(path).stem} {c} seed {seed}: {m['arrived']}/{m['robots']} arrived, "
                      f"collisions {m['collisions']}, clearance {m['min_clearance']}", file=sys.stderr)
    print(f"| scenario | robots | controller | success | robots arrived | runs with collisions | collisions (r-r / r-o) | min clearance r-r / r-o [m] | mean last arrival [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in paths:
        for c in controllers:
            ms = [m for _, m in sorted(rows[(path, c)], key=lambda r: r[0])]
            n = len(ms)
            succ = sum(m["success"] for m in ms)
            arrived = 100.0 * sum(m["arrived"] for m in ms) / sum(m["robots"] for m in ms)
            rr = sum(m["collisions"]["robot_robot"] for m in ms)
            ro = sum(m["collisions"]["robot_obstacle"] for m in ms)
            bad = sum((m["collisions"]["robot_robot"] + m["collisions"]["robot_obstacle"]) > 0 for m in ms)
            crr = min((m["min_clearance"]["robot_robot"] for m in ms if m["min_clearance"]["robot_robot"] is not None), default=None)
            cro = min((m["min_clearance"]["robot_obstacle"] for m in ms if m["min_clearance"]["robot_obstacle"] is not None), default=None)
            last = [m["time_to_goal"]["max"] for m in ms if m["arrived"] == m["robots"]]
            fmt = lambda x: "-" if x is None else f"{x:.2f}"
            print(f"| {Path(path).stem if not path.startswith('trap:') else path} | {ms[0]['robots']} | {c} | {succ}/{n} | {arrived:.0f} % | {bad}/{n} | {rr} / {ro} "
                  f"| {fmt(crr)} / {fmt(cro)} | {fmt(sum(last)/len(last)) if last else '-'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
