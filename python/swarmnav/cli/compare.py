"""``swarmnav compare``: the leaderboard of every controller kind (docs/comparison.md)."""
from __future__ import annotations

import shlex

from .common import EXIT_OK, UsageError


def cmd_compare(args) -> int:
    from ..scenario import traps
    from .._engine import core
    from ..sweeps.compare import compare, main_kinds

    kinds = args.kinds.split(",") if args.kinds else list(main_kinds())
    known = set(core.controller_kinds())
    bad = [k for k in kinds if k not in known]
    if bad:
        raise UsageError(f"--kinds: unknown controller kind {bad[0]!r}; known: {', '.join(sorted(known))}")
    families = args.traps.split(",") if args.traps is not None else list(traps.FAMILIES)
    families = [f for f in families if f]
    unknown = [f for f in families if f not in traps.FAMILIES]
    if unknown:
        raise UsageError(f"--traps: unknown trap family {unknown[0]!r}; known: {', '.join(traps.FAMILIES)}")
    if args.seeds < 1:
        raise UsageError("--seeds: must be at least 1")
    # The command as it can be typed again (the table says what produced it).
    parts = ["swarmnav", "compare", "--seeds", str(args.seeds), "--workers", str(args.workers)]
    if args.kinds:
        parts += ["--kinds", args.kinds]
    if args.traps is not None:
        parts += ["--traps", args.traps]
    if args.scenario_dir != "scenarios":
        parts += ["--scenario-dir", args.scenario_dir]
    if args.bench:
        parts += ["--bench", args.bench]
    parts += ["--out", str(args.out)] + (["--doc", str(args.doc)] if args.doc else [])
    command = " ".join(shlex.quote(p) for p in parts)
    board = compare(seeds=args.seeds, out=args.out, kinds=kinds, scenario_dir=args.scenario_dir, families=families,
                    workers=args.workers, bench=args.bench, doc=args.doc, command=command,
                    progress=not args.quiet)
    if not args.quiet:
        print(board.markdown)
        print("wrote " + ", ".join(str(p) for p in board.written))
    return EXIT_OK


def register(sub) -> None:
    """Adds ``compare`` to the ``swarmnav`` sub-command parser."""
    p = sub.add_parser("compare", help="every controller kind on every scenario and trap family: one table, one figure",
                       description="Runs every controller kind on the paper's scenarios, the project's own "
                                   "scenarios and every random trap family over --seeds seeds (layouts), on a "
                                   "process pool, and writes OUT/runs.csv, OUT/leaderboard.md/.json/.png.")
    p.add_argument("--out", default="runs/compare", help="output folder (default: runs/compare)")
    p.add_argument("--seeds", type=int, default=50, help="seeds per scenario and layouts per trap family (default 50)")
    p.add_argument("--kinds", default="", help="comma-separated controller kinds (default: every kind but target_only)")
    p.add_argument("--traps", default=None, help="comma-separated trap families (default: all; '' for none)")
    p.add_argument("--scenario-dir", default="scenarios")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--bench", default=None, metavar="SWARM_BENCH",
                   help="a swarm_bench binary: adds each kind's robot-steps/s (swarm_bench --controller KIND)")
    p.add_argument("--doc", default=None, help="also write the table into this page's leaderboard block "
                                               "(e.g. docs/comparison.md) and the figure to its images/")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_compare)
