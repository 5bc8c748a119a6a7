"""The ``swarmnav`` command line: validate, run, demo, params (and the picture commands).

Exit codes: 0 the command completed, 1 a run or output failed, 2 bad input (one line, no
traceback), 130 interrupted by Ctrl-C, 143 stopped by SIGTERM (either after writing what was
computed: SIGTERM takes Ctrl-C's path, see swarmnav.interrupts).
"""
from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from . import compare, pictures, runs, sweeps, tune
from ..interrupts import exit_code, sigterm_as_interrupt
from ..scenario.errors import printable
from .common import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_INVALID, EXIT_OK, UsageError, os_error_line

__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_INVALID", "EXIT_OK", "UsageError", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="swarmnav", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for commands in (runs, pictures, sweeps, tune, compare):
        commands.register(sub)
    return parser


def _error(text: str) -> None:
    # Messages quote file names and values as given: a control character in one must not act on
    # the terminal (the loaders refuse them in names and values; a file name may still hold one).
    print(printable(text, keep="\n"), file=sys.stderr)


def main(argv: Optional[Sequence[str]] = None) -> int:
    with sigterm_as_interrupt():  # SIGTERM keeps what Ctrl-C keeps
        return _main(argv)


def _main(argv: Optional[Sequence[str]]) -> int:
    from ..scenario import ScenarioError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, UsageError) as exc:
        _error(f"swarmnav: error: {exc}")
        return EXIT_INVALID
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM as Terminated
        print("swarmnav: interrupted", file=sys.stderr)
        return exit_code(exc)
    except OSError as exc:  # OutputError (full disk, ...), a missing file, --out naming a file, ...
        _error(f"swarmnav: error: {os_error_line(exc)}")
        return EXIT_FAILED
    except RuntimeError as exc:  # the engine's NaN guard and friends
        _error(f"swarmnav: run failed: {exc}")
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
