"""The ``controller:`` section: its kind and each parameter, checked against the engine's table."""
from __future__ import annotations

import difflib
import math
from typing import Any, Optional

from .errors import ScenarioError, show, type_word

#: The kind of a controller written in Python (swarmnav.python_controller); every other kind is
#: one of the engine's registry.
PYTHON_KIND = "python"
#: The keys of ``controller:`` with ``kind: python``.
PYTHON_CONTROLLER_KEYS = ("kind", "class", "options", "safety", "safety_margin")
#: The kind when ``controller.kind`` is not given (the registry's first).
DEFAULT_KIND = "paper"
#: Keys of ``controller:`` for every kind, Python controllers included: the safety layer
#: (docs/controller.md, "The safety layer"), on by default for the paper kind alone.
SAFETY_KEYS = ("safety", "safety_margin")
#: The kinds whose safety layer is on unless ``controller.safety: false``.
SAFE_BY_DEFAULT = ("paper",)
#: ``controller.safety_margin``: robot radii kept free beyond contact (the engine's default).
DEFAULT_SAFETY_MARGIN = 0.1
MAX_SAFETY_MARGIN = 4.0


def engine_kinds() -> Optional[tuple[str, ...]]:
    """The engine's controller kinds (its registry, the default first), or None while the engine
    is not built."""
    try:
        from swarmnav import _core
    except ImportError:
        return None
    listing = getattr(_core, "controller_kinds", None)
    return None if listing is None else tuple(listing())


def controller_kinds() -> Optional[tuple[str, ...]]:
    """Every value ``controller.kind`` may take: the engine's kinds and ``python`` (None while the
    engine is not built: the engine then checks the kind when the run starts)."""
    kinds = engine_kinds()
    return None if kinds is None else kinds + (PYTHON_KIND,)


def controller_parameters(kind: str = "paper") -> dict | None:
    """The engine's parameter table of ``kind`` by name, or None while the engine is not built."""
    try:
        from swarmnav import _core
    except ImportError:
        return None
    listing = getattr(_core, "controller_parameters", None)
    if listing is None:
        return None
    table = {p["name"]: p for p in listing(kind)}
    # Not an engine parameter: which controller to build.
    table["kind"] = {"name": "kind", "kind": "choice", "choices": list(controller_kinds() or ())}
    return table


def checked_controller(controller: dict, src: str) -> dict:
    """The controller section: ``kind`` always, the parameters against the engine's table
    when there is one (without an engine the engine checks them when the run starts)."""
    kind = controller.get("kind", DEFAULT_KIND)
    if not isinstance(kind, str):
        raise ScenarioError(src, ("controller", "kind"), f"must be the name of a controller kind (got {type_word(kind)})")
    kinds = controller_kinds()
    if kinds is not None and kind not in kinds:
        close = difflib.get_close_matches(str(kind), kinds, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        reason = f"must be one of {', '.join(kinds)}; got {show(kind)}{hint}"
        raise ScenarioError(src, ("controller", "kind"), reason)
    for key in SAFETY_KEYS:
        if key in controller:
            problem = _safety_value_problem(key, controller[key])
            if problem:
                raise ScenarioError(src, ("controller", key), problem)
    if kind == PYTHON_KIND:
        return _checked_python_controller(controller, src)
    params = controller_parameters(kind)
    if params is None:
        return dict(controller)
    out = {}
    for key, value in controller.items():
        path = ("controller", key)
        if key == "kind":
            out[key] = value
            continue
        if key in SAFETY_KEYS:
            out[key] = float(value) if key == "safety_margin" else value
            continue
        if key not in params:
            close = difflib.get_close_matches(key, list(params), n=3, cutoff=0.6)
            hint = f"did you mean {' or '.join(map(repr, close))}?" if close else f"known: {', '.join(sorted(params))}"
            raise ScenarioError(src, path, f"unknown controller parameter {key!r}; {hint}")
        problem = _controller_value_problem(params[key], value)
        if problem:
            raise ScenarioError(src, path, problem)
        # Floats stay floats even when written as ints, for to_dict() and the engine.
        out[key] = float(value) if params[key]["kind"] == "float" else value
    return out


def _safety_value_problem(key: str, value: Any) -> str | None:
    if key == "safety":
        return None if isinstance(value, bool) else f"expected true or false, got {type_word(value)}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"expected a number of robot radii, got {type_word(value)}"
    if not (math.isfinite(value) and 0 <= value <= MAX_SAFETY_MARGIN):
        return f"must be 0 to {MAX_SAFETY_MARGIN:g} robot radii (got {show(value)})"
    return None


def safety_settings(controller: dict, python_object: bool = False) -> tuple[bool, float]:
    """(enabled, margin in robot radii) of the safety layer for a checked ``controller:`` section;
    ``python_object``: a Python controller object given to the run stands in for the section's kind."""
    kind = PYTHON_KIND if python_object else controller.get("kind", DEFAULT_KIND)
    enabled = controller.get("safety", kind in SAFE_BY_DEFAULT)
    return bool(enabled), float(controller.get("safety_margin", DEFAULT_SAFETY_MARGIN))


def _checked_python_controller(controller: dict, src: str) -> dict:
    """``kind: python``: ``class: "module:Class"`` (or ``path/file.py:Class``), optional ``options``
    (keyword arguments of the class). Importing it is the run's job (swarmnav.python_controller)."""
    for key in controller:
        if key not in PYTHON_CONTROLLER_KEYS:
            raise ScenarioError(src, ("controller", key), f"a Python controller takes only {', '.join(PYTHON_CONTROLLER_KEYS)}"
                                                          " (its own settings go in options:)")
    spec = controller.get("class")
    if spec is None:
        raise ScenarioError(src, ("controller", "class"), 'is required with kind python: write "module:Class" '
                                                          'or "path/to/file.py:Class"')
    if not isinstance(spec, str) or spec.count(":") != 1 or not all(p.strip() for p in spec.split(":")):
        raise ScenarioError(src, ("controller", "class"), f'write "module:Class" or "path/to/file.py:Class" '
                                                          f"(got {show(spec)})")
    options = controller.get("options", {})
    if not isinstance(options, dict):
        raise ScenarioError(src, ("controller", "options"), f"must be a mapping of keyword arguments "
                                                            f"(got {type_word(options)})")
    return dict(controller)


def _controller_value_problem(param: dict, value: Any) -> str | None:
    kind = param["kind"]
    if kind == "bool":
        return None if isinstance(value, bool) else f"expected true or false, got {type_word(value)}"
    if kind == "choice":
        choices = list(param.get("choices") or [])
        if isinstance(value, str) and value in choices:
            return None
        close = difflib.get_close_matches(str(value), choices, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return f"must be one of {', '.join(choices)}; got {show(value)}{hint}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"expected a number, got {type_word(value)}"
    if not math.isfinite(value):
        return f"must be a finite number (got {show(value)})"
    # The engine marks an open end with a huge bound (1e300) rather than infinity.
    lo, hi = param.get("min"), param.get("max")
    lo = None if lo is None or lo <= -1e300 else lo
    hi = None if hi is None or hi >= 1e300 else hi
    unit = f" {param['unit']}" if param.get("unit") and param["unit"] != "-" else ""
    if lo is not None and hi is not None and not lo <= value <= hi:
        return f"must be within [{lo:g}, {hi:g}]{unit} (got {show(value)})"
    if lo is not None and value < lo:
        return f"must be >= {lo:g}{unit} (got {show(value)})"
    if hi is not None and value > hi:
        return f"must be <= {hi:g}{unit} (got {show(value)})"
    return None
