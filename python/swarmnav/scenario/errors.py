"""ScenarioError, key paths (``groups[0].start``), and how values are shown in messages."""
from __future__ import annotations

import math
import unicodedata
from typing import Any, Optional

from pydantic_core import PydanticCustomError


#: Characters that reorder the text shown around them (a name could look like another).
BIDI_CONTROLS = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")


def control_character(text: str, allowed: str = "") -> Optional[str]:
    """The first character of ``text`` a terminal would act on (C0/C1 controls such as ESC, and
    the bidirectional overrides) or could not print at all (a lone surrogate: not UTF-8), other
    than those in ``allowed``; None when there is none."""
    for ch in text:
        if (unicodedata.category(ch) in ("Cc", "Cs") or ch in BIDI_CONTROLS) and ch not in allowed:
            return ch
    return None


def printable(text: str, keep: str = "") -> str:
    """``text`` with every character that is not printable (controls, surrogates, line and
    paragraph separators, zero-width and bidirectional marks) but those in ``keep`` written as an
    escape (``\\x1b``), so that printing it can neither drive nor crash a terminal."""
    if text.isprintable() or all(ch.isprintable() or ch in keep for ch in text):
        return text
    return "".join(ch if ch.isprintable() or ch in keep else ch.encode("unicode_escape").decode("ascii")
                   for ch in text)


def format_path(path: tuple) -> str:
    """``('groups', 0, 'start')`` -> ``'groups[0].start'`` (control characters in keys escaped)."""
    out = ""
    for key in path:
        out += f"[{key}]" if isinstance(key, int) else (f".{printable(str(key))}" if out else printable(str(key)))
    return out


class ScenarioError(ValueError):
    """A scenario that cannot run: ``"<source>: <key.path>: <reason>"``.

    ``also`` holds further ``(path, reason)`` problems found in the same pass; they are
    listed on extra lines of the message.
    """

    def __init__(self, source: str, path: tuple, reason: str, also: tuple = ()):
        self.source, self.path, self.reason, self.also = str(source), tuple(path), reason, tuple(also)
        where = f"{format_path(self.path)}: " if self.path else ""
        lines = [f"{self.source}: {where}{reason}"]
        lines += [f"  also {format_path(p)}: {r}" for p, r in self.also]
        super().__init__("\n".join(lines))

    def __reduce__(self):  # keep it picklable (runs cross process boundaries)
        return (type(self), (self.source, self.path, self.reason, self.also))


def fail(reason: str) -> PydanticCustomError:
    # The reason travels in the context, so braces in it are never format fields.
    return PydanticCustomError("swarmnav", "{reason}", {"reason": reason})



def show(value: Any) -> str:
    """A value as the user wrote it in YAML, for messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
    if value is None:
        return "null"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def type_word(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {show(value)} (YAML reads yes/no/on/off/true/false as booleans)"
    if isinstance(value, (int, float)):
        return f"the number {show(value)}"
    if isinstance(value, str):
        return f"the text {show(value)}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return type(value).__name__



def xy(p) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"
