"""What every ``swarmnav`` sub-command shares: exit codes, the usage error, common arguments."""
from __future__ import annotations

import argparse
import errno
import re

from ..scenario.limits import MAX_THREADS

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 0, 1, 2, 130  # SIGTERM: 143 (interrupts.exit_code)


class UsageError(Exception):
    """Bad command-line input: reported in one line with exit code 2."""


#: What to do about an output that could not be written, by errno (the message says why).
_OUTPUT_HINTS = dict.fromkeys((errno.ENOSPC, errno.EDQUOT), "free some space or choose another --out")
_OUTPUT_HINTS.update(dict.fromkeys((errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOTDIR, errno.EEXIST,
                                    errno.EISDIR), "choose another --out"))
_ERRNO = re.compile(r"\[Errno -?\d+\] ")


def os_error_line(exc: OSError) -> str:
    """An OSError as the CLI prints it: the file, the reason in words, what to do for an output
    (``cannot write runs/x/m.json: No space left on device; free some space or choose another
    --out``), never Python's ``[Errno N]`` prefix."""
    from ..atomic import OutputError

    if exc.strerror:  # OSError(errno, text[, file[, _, file2]]): str() would start with [Errno N]
        names = [str(f) for f in (exc.filename, exc.filename2) if f is not None]
        text = (" -> ".join(names) + ": " if names else "") + exc.strerror
    else:
        text = str(exc) or type(exc).__name__
    text = _ERRNO.sub("", text)
    hint = _OUTPUT_HINTS.get(exc.errno or 0) if isinstance(exc, OutputError) else None
    return f"{text}; {hint}" if hint and "--out" not in text else text


def check_out(out) -> None:
    """``--out`` can become a folder of outputs, or OutputError ``--out OUT: <why>; choose another --out``."""
    from ..atomic import OutputError, check_writable_dir

    try:
        check_writable_dir(out)
    except OutputError as exc:
        hint = _OUTPUT_HINTS.get(exc.errno or 0, "choose another --out")
        raise OutputError(exc.errno, f"--out {out}: {exc.reason or exc.strerror}; {hint}") from None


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
