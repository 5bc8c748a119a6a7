"""Atomic file writes: a temporary file in the same folder, renamed into place.

A crash, Ctrl-C or a full disk never leaves a half-written output under the final name.
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import tempfile
from pathlib import Path
from typing import IO, Any, Iterable, Iterator

import numpy as np


class OutputError(OSError):
    """An output could not be written (full disk, permissions, ...); nothing was left half-written."""


def check_writable_dir(path: str | os.PathLike) -> None:
    """OutputError now when ``path`` cannot become a folder of outputs (it or a folder above it is a
    file, or nothing can be created where it would go). Creates nothing: a probe file is made in
    the nearest existing folder and removed (permission bits alone do not tell: root ignores them)."""
    p = Path(path)
    existing = p
    while not existing.exists() and existing.parent != existing:
        existing = existing.parent
    if not existing.is_dir():
        what = "it is" if existing == p else f"{existing} is"
        raise OutputError(errno.ENOTDIR, f"cannot write {p}: {what} a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".swarmnav-probe.", dir=existing)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(exc.errno, f"cannot write {p}: {exc.strerror or exc}") from None


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "wb") -> Iterator[IO[Any]]:
    """Opens a temporary file beside ``path``; on success it replaces ``path``, on error it vanishes."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from exc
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
            raise OutputError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from exc
        raise


_staging: list[list[tuple[str, Path]]] = []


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
        raise OutputError(exc.errno, f"cannot write {current}: {exc.strerror or exc}") from exc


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
        raise OutputError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from exc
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
