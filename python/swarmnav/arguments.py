"""Checks of the Python API's arguments: a wrong type is a ``TypeError``, a wrong value a
``ValueError``, each one line naming the function and the argument, e.g.
``swarmnav.run: duration must be a number of seconds (got the text '10')``.

Without them a wrong type surfaced deep inside (``'str' object has no attribute 'world'``,
pybind11's list of constructor overloads) or, worse, ran: ``duration=-5`` ran zero steps.
"""
from __future__ import annotations

import math
import numbers
import os
from typing import Any, Optional

import numpy as np


def shown(value: Any) -> str:
    """The value and its type, short, for a message."""
    text = repr(value)
    text = text if len(text) <= 60 else text[:57] + "..."
    if isinstance(value, bool):
        return f"the boolean {text}"
    if isinstance(value, str):
        return f"the text {text}"
    if isinstance(value, numbers.Number):
        return f"the number {text}"
    return f"{type(value).__name__} {text}"


def scenario(where: str, value: Any) -> Any:
    """A checked ``Scenario`` (what ``load_scenario`` / ``parse_scenario`` return)."""
    from .scenario import Scenario

    if isinstance(value, Scenario):
        return value
    hint = ""
    if isinstance(value, (str, os.PathLike)):
        hint = f"; load the file first: {where}(swarmnav.load_scenario({os.fspath(value)!r}))"
    elif isinstance(value, dict):
        hint = f"; check the document first: {where}(swarmnav.parse_scenario(doc))"
    raise TypeError(f"{where}: scenario must be a Scenario (from swarmnav.load_scenario), got {shown(value)}{hint}")


def integer(where: str, name: str, value: Any, *, lo: int, hi: int, none: bool = False) -> Optional[int]:
    """An int (numpy's integers too, not a bool) within [lo, hi]; None when ``none``."""
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{where}: {name} must be a whole number, got {shown(value)}")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{where}: {name} must be {lo} to {hi} (got {int(value)})")
    return int(value)


def seconds(where: str, name: str, value: Any, *, none: bool = False, zero: bool = False) -> Optional[float]:
    """A finite number of seconds > 0 (>= 0 when ``zero``; numpy's numbers too, not a bool);
    None when ``none``."""
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{where}: {name} must be a number of seconds, got {shown(value)}")
    x = float(value)
    if not math.isfinite(x) or x < 0 or (x == 0 and not zero):
        raise ValueError(f"{where}: {name} must be a finite number of seconds {'>=' if zero else '>'} 0 (got {x!r})")
    return x


def flag(where: str, name: str, value: Any, *, none: bool = False) -> Optional[bool]:
    """True or False (numpy's bool too); None when ``none``. Not 'yes', 1 or 'no': 'no' is truthy."""
    if value is None and none:
        return None
    if isinstance(value, np.bool_):
        return bool(value)
    if not isinstance(value, bool):
        raise TypeError(f"{where}: {name} must be True or False{' or None' if none else ''}, got {shown(value)}")
    return value


def path(where: str, name: str, value: Any) -> str:
    """A file or folder name: a str or an os.PathLike (not bytes: messages and run folders are text)."""
    if isinstance(value, str) or (isinstance(value, os.PathLike) and isinstance(os.fspath(value), str)):
        text = os.fspath(value)
        if not text.strip():
            raise ValueError(f"{where}: {name} is an empty path")
        if "\x00" in text:
            raise ValueError(f"{where}: {name} holds a NUL character: {text!r}")
        return text
    raise TypeError(f"{where}: {name} must be a path (str or pathlib.Path), got {shown(value)}")


def text_list(where: str, name: str, value: Any) -> list:
    """A list (or tuple) of str; a lone str counts as one item."""
    if isinstance(value, str):
        return [value]
    if not isinstance(value, (list, tuple)):
        raise TypeError(f"{where}: {name} must be a list of text, got {shown(value)}")
    for i, item in enumerate(value):
        if not isinstance(item, str):
            raise TypeError(f"{where}: {name}[{i}] must be text like 'world.seed=4', got {shown(item)}")
    return list(value)
