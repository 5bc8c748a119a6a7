"""What every ``swarmnav`` sub-command shares: exit codes, the usage error, common arguments."""
from __future__ import annotations

import argparse

from ..scenario.limits import MAX_THREADS

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 0, 1, 2, 130  # SIGTERM: 143 (interrupts.exit_code)


class UsageError(Exception):
    """Bad command-line input: reported in one line with exit code 2."""


def thread_count(text: str) -> int:
    """``--threads``: 0 (all cores) to 1024, the engine's range; anything else is a usage error."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= n <= MAX_THREADS:
        raise argparse.ArgumentTypeError(f"must be 0 (all cores) to 1024, got {n}")
    return n


def add_set(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override a scenario value, e.g. --set world.seed=4 (repeatable)")
