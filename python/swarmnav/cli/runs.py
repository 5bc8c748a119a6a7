"""The scenario sub-commands of ``swarmnav``: validate, run, demo, params."""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Optional, Sequence

from ..scenario.controller import engine_kinds
from .common import EXIT_OK, UsageError, add_set, check_out, thread_count


def _summary_line(m: dict) -> str:
    c = m["collisions"]
    ttg = m["time_to_goal"]["max"]
    return (f"{m['scenario']}: {m['arrived']}/{m['robots']} arrived"
            f"{f' (last at {ttg:.1f} s)' if ttg is not None else ''}, "
            f"collisions {c['robot_robot']} robot-robot / {c['robot_obstacle']} robot-obstacle, "
            f"{'SUCCESS' if m['success'] else 'no success'}"
            f"{' [interrupted]' if m.get('interrupted') else ''}; {m['steps']} steps in {m['wall_time']:.2f} s")


def cmd_validate(args) -> int:
    from ..scenario import load_scenario

    s = load_scenario(args.scenario, args.overrides)
    from ..engine import build_world

    build_world(s, threads=1, record_every=0)  # the engine's own checks too
    from ..scenario import estimates

    steps = estimates.steps_of(s.world.duration, s.world.dt)
    est = estimates.run_memory(s, estimates.start_neighbours(s), steps, introspection=False)
    need = est["robots"] + est["sight"] + est["recording"]
    print(f"ok: {s.name}: {len(s.robot_table())} robots in {len(s.groups)} group(s), "
          f"{len(s.obstacles)} obstacle(s), {s.world.duration:g} s at dt {s.world.dt:g} s; "
          f"about {need / 2**20:,.0f} MiB of memory and "
          f"{estimates.step_seconds(len(s.robot_table()), est['neighbours']) * steps:,.1f} s on one core (rough)")
    return EXIT_OK


def run_one(scenario_path: str, out: Path, overrides: Sequence[str], *, threads: Optional[int],
            introspection: bool, plot: bool, quiet: bool) -> dict:
    """Runs one scenario into ``out``; on Ctrl-C writes the partial run, then re-raises."""
    from ..atomic import folder_lock
    from ..engine import run
    from ..run_folder import SWEEP_FILES, present
    from ..scenario import load_scenario

    s = load_scenario(scenario_path, overrides)
    check_out(out)  # an --out that cannot be written is found now, not after the run
    with folder_lock(out):  # one writer per run folder: a second run into it at once is refused
        sweep = present(out, SWEEP_FILES)
        if sweep:  # the sweep's tables would sit beside a run that is not one of their rows
            raise UsageError(f"--out {out}: already holds a sweep ({', '.join(sweep)}); a run would mix its files "
                             "into it: choose another --out")
        try:
            result = run(s, threads=threads, introspection=introspection, progress=None if not quiet else False)
        except KeyboardInterrupt as exc:
            partial = getattr(exc, "result", None)
            if partial is not None:
                partial.save(out)
                print(f"interrupted: partial run written to {out}", file=sys.stderr)
            raise
        result.save(out)  # removes an older run's pictures before the new files go in
        if plot:
            from ..pictures.cost import PictureTooCostly
            from ..pictures.plot import save_trajectories

            try:
                save_trajectories(result, out / "trajectories.png")
            except PictureTooCostly as exc:  # the run is saved; only its picture would take hours
                print(f"swarmnav: no picture: {exc}; draw it with: swarmnav plot {out} --no-sight", file=sys.stderr)
    if not quiet:
        print(_summary_line(result.metrics))
    return result.metrics


def cmd_run(args) -> int:
    run_one(args.scenario, Path(args.out), args.overrides, threads=args.threads,
            introspection=args.introspection, plot=not args.no_plot, quiet=args.quiet)
    return EXIT_OK


def cmd_demo(args) -> int:
    """Runs every scenario (default: all of scenarios/) into OUT/<name>/ and writes OUT/summary.md."""
    paths = [Path(p) for p in args.scenarios] or sorted(Path(args.scenario_dir).glob("*.yaml"))
    if not paths:
        raise UsageError(f"no scenario files found in {args.scenario_dir}")
    out = Path(args.out)
    rows = []
    for path in paths:
        metrics = run_one(str(path), out / path.stem, args.overrides, threads=args.threads,
                          introspection=args.introspection, plot=True, quiet=False)
        rows.append(metrics)
    lines = ["| scenario | robots | arrived | collisions (r-r / r-o) | last arrival [s] | success | wall [s] |",
             "|---|---|---|---|---|---|---|"]
    for m in rows:
        c = m["collisions"]
        last = m["time_to_goal"]["max"]
        lines.append(f"| {m['scenario']} | {m['robots']} | {m['arrived']} | {c['robot_robot']} / {c['robot_obstacle']}"
                     f" | {'-' if last is None else f'{last:.1f}'} | {'yes' if m['success'] else 'no'}"
                     f" | {m['wall_time']:.2f} |")
    from ..atomic import write_bytes

    write_bytes(out / "summary.md", ("\n".join(lines) + "\n").encode())
    print(f"\nwrote {len(rows)} runs to {out}/ (pictures: {out}/<scenario>/trajectories.png, table: {out}/summary.md)")
    return EXIT_OK


def cmd_params(args) -> int:
    from .._engine import core

    params = core.controller_parameters(args.kind)
    if args.json:
        print(json.dumps(params, indent=2))
        return EXIT_OK
    if not params:
        print(f"{args.kind}: no engine parameters")
        return EXIT_OK
    width = max(len(p["name"]) for p in params)
    for p in params:
        print(f"{p['name']:<{width}}  {str(p['default']):>8}  {p['unit']:<7}  {p['description']}")
    return EXIT_OK


def register(sub) -> None:
    """Adds validate, run, demo and params to the ``swarmnav`` sub-command parser."""

    p = sub.add_parser("validate", help="check a scenario file and say what is wrong")
    p.add_argument("scenario")
    add_set(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("run", help="run a scenario; write metrics.json, trajectory.npz, trajectories.png")
    p.add_argument("scenario")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--threads", type=thread_count, default=None,
                   help="engine threads, 0 = all cores (default: world.threads or all cores)")
    p.add_argument("--introspection", action="store_true", help="record events, weights and force terms")
    p.add_argument("--no-plot", action="store_true", help="skip the trajectories picture")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary line")
    add_set(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("demo", help="run every scenario into OUT/<name>/ with pictures and a summary table")
    p.add_argument("scenarios", nargs="*", help="scenario files (default: every file in --scenario-dir)")
    p.add_argument("--out", default="runs", help="output folder (default: runs)")
    p.add_argument("--scenario-dir", default="scenarios")
    p.add_argument("--threads", type=thread_count, default=None)
    p.add_argument("--introspection", action="store_true")
    add_set(p)
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("params", help="list the controller parameters with units and defaults")
    p.add_argument("--kind", default="paper", choices=engine_kinds())
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_params)
