"""``rows.jsonl``: the sweep's journal, one JSON line per finished run, safe against crashes."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import IO, Callable, Optional

from .errors import SweepError
from .tables import FLOAT_COLUMNS, INT_COLUMNS, STATUSES

JOURNAL = "rows.jsonl"


class Journal:
    """``rows.jsonl``: one JSON line per finished run, flushed and fsynced before the next."""

    def __init__(self, path: Path):
        self.path = path
        self._f: Optional[IO[str]] = None

    def open(self) -> "Journal":
        self._f = open(self.path, "a", encoding="utf-8")
        return self

    def append(self, row: dict) -> None:
        if self._f is None:
            raise ValueError(f"{self.path}: the journal is not open")
        self._f.write(json.dumps(row, allow_nan=False, separators=(",", ":")) + "\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None


def read_journal(path: str | os.PathLike, *, repair: bool = False,
                 check: Callable[[dict], Optional[str]] | None = None) -> dict:
    """The journal's rows by key, in the order written. A torn last line (a crash while writing)
    is dropped, and cut from the file when ``repair``; a key written twice keeps its first row.
    ``check`` says what is wrong with a row (default: a sweep's row, ``row_problem``)."""
    check = check or row_problem
    path = Path(path)
    rows: dict = {}
    if path.exists() and not path.is_file():
        raise SweepError(str(path), (), "is not a file; move it away, it cannot be the sweep's journal")
    if not path.is_file():
        return rows
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SweepError(str(path), (), f"cannot be read: {exc.strerror or exc}") from None
    good = 0
    lines = data.split(b"\n")
    for number, line in enumerate(lines, 1):
        last = number == len(lines)
        if not line.strip():
            good += len(line) + (0 if last else 1)
            continue
        try:
            row = json.loads(line)
            if not isinstance(row, dict) or "key" not in row:
                raise ValueError("not a row")
        except ValueError:
            if last or (number == len(lines) - 1 and not lines[-1]):
                break  # the torn tail of an interrupted write
            raise SweepError(str(path), (), f"line {number} is not a journal row; fix or delete that line") from None
        problem = check(row)
        if problem:  # a whole JSON object, so not a torn write: someone edited or mixed the file
            raise SweepError(str(path), (), f"line {number}: {problem}; fix or delete that line")
        if last:  # a complete JSON object without its newline: keep it, add the newline
            rows.setdefault(row["key"], row)
            good = len(data)
            if repair:
                with open(path, "ab") as f:
                    f.write(b"\n")
            return rows
        rows.setdefault(row["key"], row)
        good += len(line) + 1
    if repair and good < len(data):
        with open(path, "r+b") as f:
            f.truncate(good)
    return rows


def _show(v) -> str:
    text = json.dumps(v, ensure_ascii=True)
    return text if len(text) <= 40 else text[:37] + "..."


def row_problem(row: dict) -> Optional[str]:
    """What is wrong with a parsed journal row (None: nothing): the fields the tables and the
    summary read must have the types ``journal_row`` writes."""
    checks = (
        ("key", lambda v: isinstance(v, str), "text", True),
        ("status", lambda v: v in STATUSES, "one of " + ", ".join(STATUSES), True),
        ("success", lambda v: v is None or isinstance(v, bool), "true, false or null", False),
        ("message", lambda v: v is None or isinstance(v, str), "text or null", False),
        ("worker", lambda v: isinstance(v, str), "text", False),
        ("engine", lambda v: isinstance(v, str), "text", False),
    )
    for name, ok, what, required in checks:
        if name not in row:
            if required:
                return f"{name}: required key is missing"
            continue
        if not ok(row[name]):
            return f"{name}: must be {what} (got {_show(row[name])})"
    for name in INT_COLUMNS:
        v = row.get(name)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or not -2**63 <= v < 2**63):
            return f"{name}: must be a 64-bit integer or null (got {_show(v)})"
    for name in FLOAT_COLUMNS:
        v = row.get(name)
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)):
            return f"{name}: must be a finite number or null (got {_show(v)})"
    return None
