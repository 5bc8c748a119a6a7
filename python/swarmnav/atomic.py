"""Atomic file writes: a temporary file in the same folder, renamed into place.

A crash, Ctrl-C or a full disk never leaves a half-written output under the final name. The
temporary is ``.<final name>.<pid>.<8 random characters>.tmp``: one that a killed writer (kill -9,
a power cut) left behind is removed by the next write into its folder, once its pid is dead.
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import re
import tempfile
from pathlib import Path
from typing import IO, Any, Iterable, Iterator, Optional

import numpy as np


class OutputError(OSError):
    """An output could not be written (full disk, permissions, ...); nothing was left half-written.
    ``reason``: why, in words, without the file (``"runs/x is a file, not a folder"``)."""

    reason: str = ""


def cannot_write(path: object, code: Optional[int], reason: str) -> OutputError:
    """OutputError ``"cannot write <path>: <reason>"`` (its ``reason`` kept for the command line)."""
    exc = OutputError(code, f"cannot write {path}: {reason}")
    exc.reason = reason
    return exc


def in_words(exc: OSError, path: Path) -> str:
    """Why ``path`` could not be written: a file where a folder must be is named as such (the OS
    says "File exists" or "Not a directory"); otherwise the OS's reason, without "[Errno N]"."""
    if exc.errno in (errno.ENOTDIR, errno.EEXIST):
        for above in (path, *path.parents):
            if above.exists() and not above.is_dir():
                return f"{above} is a file, not a folder"
    return exc.strerror or str(exc)


def check_writable_dir(path: str | os.PathLike) -> None:
    """OutputError now when ``path`` cannot become a folder of outputs (it or a folder above it is a
    file, or nothing can be created where it would go). Creates nothing: a probe file is made in
    the nearest existing folder and removed (permission bits alone do not tell: root ignores them)."""
    p = Path(path)
    existing = p
    while not existing.exists() and existing.parent != existing:
        existing = existing.parent
    if not existing.is_dir():
        raise cannot_write(p, errno.ENOTDIR, f"{existing} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".swarmnav-probe.", dir=existing)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise cannot_write(p, exc.errno, in_words(exc, p)) from None


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "wb") -> Iterator[IO[Any]]:
    """Opens a temporary file beside ``path``; on success it replaces ``path``, on error it vanishes."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_orphans(path.parent)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise cannot_write(path, exc.errno, in_words(exc, path)) from exc
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs are ordinary files
        with os.fdopen(fd, mode) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        if _staging:
            _staging[-1].append((tmp, path))  # renamed when the whole set is written
        else:
            os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise cannot_write(path, exc.errno, in_words(exc, path)) from exc
        raise


_staging: list[list[tuple[str, Path]]] = []

#: atomic_open's temporary names (mkstemp's 8 random characters are [a-z0-9_]); nothing else is removed.
_TEMPORARY = re.compile(r"\.(?P<name>.+)\.(?P<pid>[1-9][0-9]{0,9})\.[a-z0-9_]{8}\.tmp")


def remove_orphans(folder: str | os.PathLike[str]) -> list[Path]:
    """Removes the temporaries of ``atomic_open`` in ``folder`` whose writer is dead (killed
    mid-write: they can be tens of MB) and returns them. Only regular files with exactly that
    name pattern go; a file whose pid is alive (or belongs to another user) is being written
    and stays. Never raises: a folder that cannot be read is left to the write to report."""
    removed = []
    with contextlib.suppress(OSError):
        with os.scandir(os.fspath(folder)) as entries:
            for entry in entries:
                m = _TEMPORARY.fullmatch(entry.name)
                if m is None or not entry.is_file(follow_symlinks=False) or _alive(int(m["pid"])):
                    continue
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)
                    removed.append(Path(entry.path))
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):
        pass  # another user's process (EPERM), or a pid that cannot be asked about: keep its file
    return True


@contextlib.contextmanager
def staged(remove: Iterable[Path] = ()) -> Iterator[None]:
    """Groups writes: every file is written to its temporary name first and all are renamed
    into place, in the order written, only once every one succeeded. A failure leaves the
    previous files as they were (no mix of an old and a new run). ``remove``: files that must
    not survive beside the new ones (an older run's pictures), deleted just before the renames."""
    _staging.append([])
    try:
        yield
    except BaseException:
        for tmp, _ in _staging.pop():
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise
    pending = _staging.pop()
    current: Path | None = None
    try:
        for current in remove:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(current)
        for tmp, current in pending:
            os.replace(tmp, current)
    except OSError as exc:
        for tmp, _ in pending:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        # the final name, never the temporary one
        raise cannot_write(current, exc.errno, exc.strerror or str(exc)) from exc


@contextlib.contextmanager
def folder_lock(folder: str | os.PathLike, what: str = "run") -> Iterator[Path]:
    """Holds an exclusive lock on ``folder`` (made if missing) for one writer: a second process
    (or a second writer in this one) gets OutputError at once instead of mixing its files in.
    The lock is the kernel's (flock on the folder itself): it dies with the process, so a
    killed writer never leaves a stale lock. A folder made here and left empty is removed."""
    path = Path(folder)
    made = not path.exists()
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as exc:
        raise cannot_write(path, exc.errno, in_words(exc, path)) from exc
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise OutputError(errno.EBUSY, f"{path}: another {what} is writing into this folder right now; "
                                           "wait for it or choose another --out") from None
        yield path
    finally:
        os.close(fd)
        if made:
            with contextlib.suppress(OSError):
                path.rmdir()  # only when empty: the run failed before writing anything


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Writes ``data`` as indented JSON (NaN and infinities are refused: they are not JSON)."""
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    with atomic_open(path, "w") as f:
        f.write(text)


def write_npz(path: str | os.PathLike, **arrays: np.ndarray) -> None:
    """Writes a compressed .npz under exactly ``path`` (np.savez would append .npz to a bare name)."""
    with atomic_open(path, "wb") as f:
        # numpy's stubs type **kwds as if it could reach allow_pickle; these are all arrays.
        np.savez_compressed(f, **arrays)  # type: ignore[arg-type]


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    with atomic_open(path, "wb") as f:
        f.write(data)
