"""The ``swarmnav`` command line: validate, run, demo, params (and the picture commands).

Exit codes: 0 the command completed, 1 a run or output failed, 2 bad input (one line, no
traceback), 130 interrupted by Ctrl-C (after writing what was computed).
"""
from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from . import compare, pictures, runs, sweeps, tune
from .common import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_INVALID, EXIT_OK, UsageError

__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_INVALID", "EXIT_OK", "UsageError", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="swarmnav", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for commands in (runs, pictures, sweeps, tune, compare):
        commands.register(sub)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    from ..scenario import ScenarioError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, UsageError) as exc:
        print(f"swarmnav: error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except KeyboardInterrupt:
        print("swarmnav: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # OutputError (full disk, ...), a missing file, --out naming a file, ...
        print(f"swarmnav: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except RuntimeError as exc:  # the engine's NaN guard and friends
        print(f"swarmnav: run failed: {exc}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
