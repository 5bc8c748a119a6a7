"""The picture sub-commands of ``swarmnav``: plot, animate, replay, report.

Each reads a run directory written by ``swarmnav run`` and writes one file (by default
inside the run directory); ``register(subparsers)`` adds them to the main parser.
"""
from __future__ import annotations

from pathlib import Path

from .common import UsageError, os_error_line


def _usage_error(message: str) -> UsageError:
    return UsageError(message)


def load_run_dir(run_dir: str):
    """The run in ``run_dir``, or a one-line UsageError saying what is wrong with it."""
    from ..result import load_run

    d = Path(run_dir)
    if not d.exists():
        raise _usage_error(f"{run_dir}: no such run directory (make one with `swarmnav run SCENARIO --out DIR`)")
    if not d.is_dir():
        raise _usage_error(f"{run_dir}: not a directory (expected a run directory from `swarmnav run`)")
    try:
        return load_run(d)
    except FileNotFoundError as exc:
        raise _usage_error(f"{exc} (make one with `swarmnav run SCENARIO --out DIR`)") from None
    except (ValueError, KeyError, OSError, EOFError) as exc:
        text = os_error_line(exc) if isinstance(exc, OSError) else str(exc) or type(exc).__name__
        text = text.splitlines()[0] if text else type(exc).__name__
        raise _usage_error(f"{run_dir}: not a readable swarmnav run directory: {text}") from None


def _out(args, run_dir: str, default_name: str) -> Path:
    return Path(args.out) if args.out else Path(run_dir) / default_name


def _done(path: Path, what: str) -> None:
    size = path.stat().st_size
    unit = f"{size / 1e6:.1f} MB" if size >= 1e6 else f"{size / 1e3:.0f} kB"
    print(f"wrote {what}: {path} ({unit})")


def _too_costly(run_dir: str, exc: Exception) -> UsageError:
    return _usage_error(f"{run_dir}: {exc}")


def cmd_plot(args) -> int:
    from ..pictures import plot
    from ..pictures.cost import PictureTooCostly

    if args.snapshots is not None and not 1 <= args.snapshots <= 48:
        raise _usage_error(f"--snapshots must be between 1 and 48 (got {args.snapshots})")
    result = load_run_dir(args.run_dir)
    try:
        if args.snapshots:
            path = _out(args, args.run_dir, "snapshots.png")
            plot.save_snapshots(result, path, args.snapshots, vision=args.vision, sight=not args.no_sight)
            _done(path, f"{args.snapshots} snapshots")
        else:
            path = _out(args, args.run_dir, "trajectories.png")
            plot.save_trajectories(result, path, sight=not args.no_sight)
            _done(path, "trajectories (Fig. 4 style)")
    except PictureTooCostly as exc:
        raise _too_costly(args.run_dir, exc) from None
    return 0


def cmd_animate(args) -> int:
    from ..pictures.animate import AnimationError, animate, format_for
    from ..pictures.cost import PictureTooCostly

    if args.fps <= 0 or args.fps > 120:
        raise _usage_error(f"--fps must be in (0, 120] (got {args.fps:g})")
    if args.trail < 0:
        raise _usage_error(f"--trail must be >= 0 seconds (got {args.trail:g})")
    if args.speed is not None and args.speed <= 0:
        raise _usage_error(f"--speed must be > 0 (got {args.speed:g})")
    if args.max_frames is not None and args.max_frames < 1:
        raise _usage_error(f"--max-frames must be >= 1 (got {args.max_frames})")
    result = load_run_dir(args.run_dir)
    try:
        fmt = format_for(args.out, args.format)
        if args.out and args.format and Path(args.out).suffix.lower().lstrip(".") not in ("", fmt):
            raise AnimationError(f"--out {args.out} does not end in .{fmt} (--format {fmt})")
        path = _out(args, args.run_dir, f"animation.{fmt}")
        animate(result, path, fps=args.fps, trail=args.trail, vision=args.vision, forces=args.forces,
                sight=not args.no_sight, fmt=fmt, speed=args.speed, max_frames=args.max_frames, dpi=args.dpi,
                progress=None if not args.quiet else False)
    except AnimationError as exc:
        raise _usage_error(str(exc)) from None
    except PictureTooCostly as exc:
        raise _too_costly(args.run_dir, exc) from None
    _done(path, f"{fmt.upper()} animation")
    return 0


def cmd_replay(args) -> int:
    from ..pictures.replay import write_replay

    result = load_run_dir(args.run_dir)
    path = write_replay(result, _out(args, args.run_dir, "replay.html"))
    _done(path, "HTML replay (open it in a browser)")
    return 0


def cmd_report(args) -> int:
    from ..pictures.cost import PictureTooCostly
    from ..pictures.report import write_report

    result = load_run_dir(args.run_dir)
    try:
        path = write_report(result, _out(args, args.run_dir, "report.html"), run_dir=args.run_dir,
                            snapshots=args.snapshots, sight=not args.no_sight)
    except PictureTooCostly as exc:
        raise _too_costly(args.run_dir, exc) from None
    _done(path, "HTML report")
    return 0


def register(subparsers) -> None:
    """Adds plot, animate, replay and report to the ``swarmnav`` sub-command parser."""
    p = subparsers.add_parser("plot", help="draw a run: Fig. 4 paths and lines of sight, or --snapshots K panels",
                              description="Draws a run directory as the paper's Fig. 4 (default) or as K "
                                          "consecutive snapshots like Figs. 5-7.")
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("--snapshots", type=int, metavar="K", help="K panels of consecutive moments (Figs. 5-7)")
    p.add_argument("--vision", action="store_true", help="vision circles in the snapshot panels")
    p.add_argument("--no-sight", action="store_true", help="leave out the lines of sight")
    p.add_argument("--out", metavar="FILE", help="PNG to write (default: RUN_DIR/trajectories.png or snapshots.png)")
    p.set_defaults(func=cmd_plot)

    p = subparsers.add_parser("animate", help="write a GIF (default) or MP4 of a run, headless",
                              description="Writes an animation of a run directory: GIF with Pillow, MP4 with "
                                          "ffmpeg. Long runs play faster so the film lasts at most 20 s.")
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("--fps", type=float, default=15.0, help="frames per second (default 15)")
    p.add_argument("--trail", type=float, default=4.0, metavar="SECONDS", help="trail length in s (default 4; 0: none)")
    p.add_argument("--vision", action="store_true", help="draw vision circles")
    p.add_argument("--forces", action="store_true", help="draw the weighted force terms (needs --introspection runs)")
    p.add_argument("--no-sight", action="store_true", help="leave out the lines of sight")
    p.add_argument("--format", choices=["gif", "mp4"], help="default: from --out, else gif")
    p.add_argument("--speed", type=float, metavar="X", help="sim seconds per second (default: real time, or "
                                                             "faster to fit in 20 s)")
    p.add_argument("--max-frames", type=int, metavar="N", help="at most N frames")
    p.add_argument("--dpi", type=float, default=90, help="resolution (default 90: about 720 px wide)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--out", metavar="FILE", help="file to write (default: RUN_DIR/animation.gif or .mp4)")
    p.set_defaults(func=cmd_animate)

    p = subparsers.add_parser("replay", help="write a self-contained HTML replay of a run",
                              description="Writes one HTML file that plays the run in a browser, offline.")
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("--out", metavar="FILE", help="HTML to write (default: RUN_DIR/replay.html)")
    p.set_defaults(func=cmd_replay)

    p = subparsers.add_parser("report", help="write one HTML page with a run's metrics and all its pictures",
                              description="Writes an HTML report: metrics table, Fig. 4, snapshots, "
                                          "insight plots (pictures embedded).")
    p.add_argument("run_dir", metavar="RUN_DIR")
    p.add_argument("--snapshots", type=int, default=6, metavar="K", help="snapshot panels (default 6)")
    p.add_argument("--no-sight", action="store_true", help="leave out the lines of sight")
    p.add_argument("--out", metavar="FILE", help="HTML to write (default: RUN_DIR/report.html)")
    p.set_defaults(func=cmd_report)


__all__ = ["register", "load_run_dir"]
