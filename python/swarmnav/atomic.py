"""Atomic file writes: a temporary file in the same folder, renamed into place.

A crash, Ctrl-C or a full disk never leaves a half-written output under the final name.
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import IO, Any, Iterator

import numpy as np


class OutputError(OSError):
    """An output could not be written (full disk, permissions, ...); nothing was left half-written."""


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
def staged() -> Iterator[None]:
    """Groups writes: every file is written to its temporary name first and all are renamed
    into place, in the order written, only once every one succeeded. A failure leaves the
    previous files as they were (no mix of an old and a new run)."""
    _staging.append([])
    try:
        yield
    except BaseException:
        for tmp, _ in _staging.pop():
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise
    pending = _staging.pop()
    try:
        for tmp, path in pending:
            os.replace(tmp, path)
    except OSError as exc:
        for tmp, _ in pending:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise OutputError(exc.errno, f"cannot write {exc.filename}: {exc.strerror or exc}") from exc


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
