"""Strict scalar field types for the schema: numbers that refuse bools and numeric-looking text,
bounded lengths, points and sizes, with messages that say how to write the value."""
from __future__ import annotations

import math
import re
from typing import Annotated, Any

from pydantic import BeforeValidator
from pydantic_core import PydanticCustomError

from .errors import control_character, fail, printable, show, type_word
from .limits import COORDINATE_LIMIT, INT_LIMIT, SCHEMA_VERSION

_NUMBER_TEXT = re.compile(r"[-+]?(\d[\d_]*\.?[\d_]*|\.\d[\d_]*)([eE][-+]?\d+)?")


def looks_numeric(text: str) -> bool:
    return bool(_NUMBER_TEXT.fullmatch(text.strip()))


def _yaml_spellings(text: str) -> str:
    """How to write the number in ``text`` so that YAML 1.1 reads a number: '1.0e+3 or 1000'."""
    value = float(text.replace("_", ""))
    mantissa, exponent = f"{value:e}".split("e")
    mantissa = mantissa.rstrip("0")
    forms = [f"{mantissa}{'0' if mantissa.endswith('.') else ''}e{int(exponent):+d}"]
    plain = repr(value)
    if "e" not in plain:
        forms.append(plain.removesuffix(".0"))
    return " or ".join(forms)


def not_a_number(value: Any) -> PydanticCustomError:
    if isinstance(value, str) and looks_numeric(value):
        if "e" in value.lower():
            # YAML 1.1 wants a dot and a signed exponent: 1e3 and 1.0e3 load as text.
            return fail(
                f"expected a number, got the text {show(value)}: YAML 1.1 reads an exponent without "
                f"a dot and a sign as text; write {_yaml_spellings(value)}"
            )
        return fail(f"expected a number, got the text {show(value)}: remove the quotes")
    return fail(f"expected a number, got {type_word(value)}")


def _bounds_reason(value, gt, ge, lt, le, hint: str) -> str | None:
    for ok, op, bound in (
        (gt is None or value > gt, ">", gt),
        (ge is None or value >= ge, ">=", ge),
        (lt is None or value < lt, "<", lt),
        (le is None or value <= le, "<=", le),
    ):
        if not ok:
            return f"must be {op} {bound:g} (got {show(value)}){hint}"
    return None


def _float_validator(gt=None, ge=None, lt=None, le=None, hint=""):
    def check(value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise not_a_number(value)
        if not math.isfinite(value):
            raise fail(f"must be a finite number (got {show(value)})")
        reason = _bounds_reason(value, gt, ge, lt, le, hint)  # before float(): says "got -1"
        if reason:
            raise fail(reason)
        return float(value)

    return check


def number(*, gt=None, ge=None, lt=None, le=None, hint: str = "") -> BeforeValidator:
    """``Annotated[float, number(gt=0)]``: a finite float; ints are accepted, bools and
    numeric-looking text are not."""
    return BeforeValidator(_float_validator(gt, ge, lt, le, hint))


def integer(*, gt=None, ge=None, lt=None, le=INT_LIMIT) -> BeforeValidator:
    """``Annotated[int, integer(ge=0)]``: an integer; bools and floats (even 4.0) are not."""

    def check(value):
        if isinstance(value, bool) or not isinstance(value, int):
            hint = f": write {int(value)}" if isinstance(value, float) and value.is_integer() else ""
            raise fail(f"expected an integer, got {type_word(value)}{hint}")
        reason = _bounds_reason(value, gt, ge, lt, le, "")
        if reason:
            raise fail(reason)
        return value

    return BeforeValidator(check)


def _check_bool(value):
    if not isinstance(value, bool):
        raise fail(f"expected true or false, got {type_word(value)}")
    return value


def _no_controls(value: str, allowed: str) -> str:
    ch = control_character(value, allowed)
    if ch is not None:
        raise fail(f"holds the control character {printable(ch)} (got {show(value)}): a terminal "
                   "printing it would act on it (colours, cursor moves, a cleared screen); write plain text")
    return value


def _check_str(value):
    if not isinstance(value, str):
        raise fail(f"expected text, got {type_word(value)}; put it in quotes if it is meant as text")
    return _no_controls(value, "\n\t")  # line breaks and tabs are text (a description block)


def _check_name(value):
    if not _check_str(value).strip():
        raise fail("must not be empty")
    return _no_controls(value, "")  # a name is one line: it is printed in progress bars and messages


def check_version(value):
    if isinstance(value, bool) or value != SCHEMA_VERSION:
        raise fail(f"unsupported schema version {show(value)}: this swarmnav reads version {SCHEMA_VERSION}")
    return value


def pair_checker(what: str):
    def check(value):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            shown = f"{len(value)} items" if isinstance(value, (list, tuple)) else type_word(value)
            raise fail(f"expected {what}, got {shown}")
        return value

    return check


Bool = Annotated[bool, BeforeValidator(_check_bool)]
Text = Annotated[str, BeforeValidator(_check_str)]
Name = Annotated[str, BeforeValidator(_check_name)]
Coord = Annotated[float, number(ge=-COORDINATE_LIMIT, le=COORDINATE_LIMIT, hint=": coordinates must lie within ±1e6 m")]
Point = Annotated[tuple[Coord, Coord], BeforeValidator(pair_checker("a point [x, y]"))]
#: No length in a scenario (a size, a radius, a spacing) exceeds the world's ±1e6 m extent;
#: larger ones would only overflow the geometry checks.
MAX_LENGTH = 2 * COORDINATE_LIMIT


def length(**bounds) -> BeforeValidator:
    """``Annotated[float, length(gt=0)]``: a finite float within ``bounds`` and at most MAX_LENGTH."""
    own = _float_validator(**bounds)
    world = _float_validator(le=MAX_LENGTH, hint=": lengths must fit in the world's ±1e6 m")
    # ``bounds`` first, so that its message shows the value as written ("got -1").
    return BeforeValidator(lambda value: world(own(value)))


# A box side or a wall thickness: a finite length here; its minimum (1 cm) is the engine's, asked by the loader.
Extent = Annotated[float, length()]
Size = Annotated[tuple[Extent, Extent], BeforeValidator(pair_checker("a size [width, height]"))]


def _check_controller_value(value):
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise fail(f"must be a finite number (got {show(value)})")
        return value
    if isinstance(value, str):
        if looks_numeric(value):
            raise not_a_number(value)
        return value
    if isinstance(value, dict):  # controller.options of a Python controller
        return {k: _check_plain(v) for k, v in value.items()}
    raise fail(f"expected a number, true/false or a name, got {type_word(value)}")


def _check_plain(value):
    """A value inside controller.options: numbers, text, true/false, lists and mappings of them."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise fail(f"must be a finite number (got {show(value)})")
        return value
    if isinstance(value, list):
        return [_check_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _check_plain(v) for k, v in value.items()}
    raise fail(f"expected numbers, text, true/false, lists or mappings, got {type_word(value)}")


ControllerValue = Annotated[Any, BeforeValidator(_check_controller_value)]
