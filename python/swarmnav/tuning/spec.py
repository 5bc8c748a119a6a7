"""Tune specs: which controller parameters to move, over which ranges, on which runs (see swarmnav.tuning)."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any, Optional

from ..scenario import traps as trap_layouts
from ..scenario.strict_yaml import load_yaml_file
from ..sweeps import ScenarioEntry, SweepError, SweepSpec
from ..sweeps.spec import DEFAULT_VARIANT, _expand_paths, _read_scenario, _seeds, override_map

TUNE_KEYS = ("name", "description", "parameters", "train", "held_out", "trials", "batch", "sampler_seed")
SET_KEYS = ("scenarios", "traps", "seeds", "overrides")
STORAGE = "study.db"


class TuneError(SweepError):
    """A tune spec (or output folder) that cannot run: ``"<source>: <key.path>: <reason>"``."""


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One tuned controller parameter and its search space."""

    name: str
    low: Optional[float] = None
    high: Optional[float] = None
    log: bool = False
    choices: Optional[tuple] = None

    def suggest(self, trial):
        if self.choices is not None:
            return trial.suggest_categorical(self.name, list(self.choices))
        return trial.suggest_float(self.name, self.low, self.high, log=self.log)

    def describe(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        return f"{self.low:g} to {self.high:g}" + (" (log)" if self.log else "")


@dataclasses.dataclass(frozen=True)
class TuneSpec:
    """A validated tune spec."""

    source: str
    name: str
    description: str
    parameters: tuple
    defaults: dict
    train: SweepSpec
    held_out: SweepSpec
    trials: int
    batch: int
    sampler_seed: int


def _engine_parameters() -> dict:
    from .._engine import core

    return {p["name"]: p for p in core.controller_parameters("paper")}


def _parameter(name: Any, value: Any, table: dict, source: str) -> Parameter:
    where = ("parameters", str(name))
    if name not in table:
        import difflib

        close = difflib.get_close_matches(str(name), table, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else " (swarmnav params lists them)"
        raise TuneError(source, where, f"{name!r} is not a controller parameter{hint}")
    info = table[name]
    if isinstance(value, dict) and "choices" in value:
        extra = set(value) - {"choices"}
        choices = value["choices"]
        if extra or not isinstance(choices, list) or len(choices) < 2:
            raise TuneError(source, where, "write {choices: [A, B, ...]} with at least two values")
        allowed = info["choices"] if info["kind"] == "choice" else [True, False] if info["kind"] == "bool" else None
        if allowed is None or any(c not in allowed or isinstance(c, bool) != (info["kind"] == "bool")
                                  for c in choices):
            raise TuneError(source, where, f"choices must be among {allowed}" if allowed else
                            f"{name} is a number: give [low, high]")
        return Parameter(str(name), choices=tuple(choices))
    if info["kind"] != "float":
        raise TuneError(source, where, f"{name} is a {info['kind']}: give {{choices: [...]}}")
    log = False
    if isinstance(value, dict):
        unknown = set(value) - {"low", "high", "log"}
        if unknown or not {"low", "high"} <= set(value):
            raise TuneError(source, where, "write [low, high] or {low: L, high: H, log: true}")
        log = value.get("log", False)
        if not isinstance(log, bool):
            raise TuneError(source, where + ("log",), "must be true or false")
        value = [value["low"], value["high"]]
    if (not isinstance(value, list) or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in value)):
        raise TuneError(source, where, f"a search range is [low, high], two finite numbers (got {value!r})")
    low, high = float(value[0]), float(value[1])
    if not low < high:
        raise TuneError(source, where, f"low must be below high (got [{low:g}, {high:g}])")
    if low < info["min"] or high > info["max"]:
        raise TuneError(source, where, f"the engine accepts {info['min']:g} to {info['max']:g} for {name}")
    if log and low <= 0:
        raise TuneError(source, where, "a log range needs low > 0")
    return Parameter(str(name), low=low, high=high, log=log)


def _trap_entries(value: Any, source: str, where: tuple) -> list:
    if not isinstance(value, dict) or set(value) - {"families", "layouts"} or "families" not in value:
        raise TuneError(source, where, "write {families: [u, room, ...], layouts: [0, 1, ...] or a count}")
    families = value["families"]
    if isinstance(families, str):
        families = [families]
    if not isinstance(families, list) or not families:
        raise TuneError(source, where + ("families",), f"a list of trap families ({', '.join(trap_layouts.FAMILIES)})")
    for i, f in enumerate(families):
        if f not in trap_layouts.FAMILIES:
            raise TuneError(source, where + ("families", i),
                            f"{f!r} is not a trap family; known: {', '.join(trap_layouts.FAMILIES)}")
    try:
        layouts = _seeds(value.get("layouts", 1), source)
    except SweepError as exc:
        raise TuneError(source, where + ("layouts",), str(exc).rsplit(": ", 1)[-1]) from None
    entries = []
    for family in families:
        for layout in layouts:
            doc = trap_layouts.document(family, layout)
            digest = hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()
            entries.append(ScenarioEntry(name=doc["name"], source=f"trap:{family}:{layout}", doc=doc, digest=digest))
    return entries


def _run_set(value: Any, source: str, base: Path, key: str) -> SweepSpec:
    where = (key,)
    if not isinstance(value, dict):
        raise TuneError(source, where, "must be a mapping with scenarios: and/or traps:, and seeds:")
    for k in value:
        if k not in SET_KEYS:
            raise TuneError(source, where + (str(k),), f"unknown key; allowed: {', '.join(SET_KEYS)}")
    if "scenarios" not in value and "traps" not in value:
        raise TuneError(source, where, "needs scenarios:, traps: or both")
    entries = []
    if "scenarios" in value:
        for path, shown, i in _expand_paths(value["scenarios"], base, source, "scenarios"):
            entries.append(_read_scenario(path, shown, source, (key, "scenarios", i)))
    if "traps" in value:
        entries += _trap_entries(value["traps"], source, where + ("traps",))
    names = [e.name for e in entries]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise TuneError(source, where, f"scenario {dupes[0]!r} is listed twice")
    seeds = _seeds(value.get("seeds", 1), source)
    overrides = override_map(value.get("overrides"), source, where + ("overrides",))
    if any(k.startswith("controller.") for k in overrides):
        raise TuneError(source, where + ("overrides",), "controller values belong in parameters:, not here")
    # The entries are read and checked here already: build the sweep spec without validating again.
    spec = SweepSpec.model_construct(name=key, description="", exclude=(), scenarios=tuple(entries), seeds=seeds,
                                     overrides=overrides, grid={}, variants={DEFAULT_VARIANT: {}})
    spec._source = source
    return spec


def _positive_int(doc: dict, key: str, default: int, source: str) -> int:
    value = doc.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or value < (0 if key == "sampler_seed" else 1):
        raise TuneError(source, (key,), f"must be a whole number >= {0 if key == 'sampler_seed' else 1} (got {value!r})")
    return value


def parse_tune_spec(doc: Any, source: str = "<tune spec>", base: str | os.PathLike = ".") -> TuneSpec:
    """Validates a tune spec (a dict as read from YAML); relative paths are taken from ``base``."""
    source = str(source)
    if not isinstance(doc, dict):
        raise TuneError(source, (), "a tune spec is a mapping with parameters:, train:, held_out:")
    for key in doc:
        if key not in TUNE_KEYS:
            raise TuneError(source, (str(key),), f"unknown key; allowed: {', '.join(TUNE_KEYS)}")
    for key in ("parameters", "train", "held_out"):
        if key not in doc:
            raise TuneError(source, (key,), "is required")
    if not isinstance(doc["parameters"], dict) or not doc["parameters"]:
        raise TuneError(source, ("parameters",), "a mapping of controller parameter: [low, high]")
    table = _engine_parameters()
    parameters = tuple(_parameter(k, v, table, source) for k, v in doc["parameters"].items())
    defaults = {p.name: table[p.name]["default"] for p in parameters}
    for p in parameters:
        d = defaults[p.name]
        if p.choices is None and not p.low <= d <= p.high or p.choices is not None and d not in p.choices:
            raise TuneError(source, ("parameters", p.name), f"the range must hold the default {d!r} "
                                                            "(trial 0 runs the defaults)")
    base = Path(base)
    train, held_out = _run_set(doc["train"], source, base, "train"), _run_set(doc["held_out"], source, base, "held_out")
    shared = sorted({e.name for e in train.scenarios} & {e.name for e in held_out.scenarios})
    if shared:
        raise TuneError(source, ("held_out",), f"{shared[0]} is also in train: a held-out set must be unseen")
    return TuneSpec(source=source, name=str(doc.get("name") or Path(source).stem),
                    description=str(doc.get("description", "")), parameters=parameters, defaults=defaults,
                    train=train, held_out=held_out,
                    trials=_positive_int(doc, "trials", 20, source), batch=_positive_int(doc, "batch", 2, source),
                    sampler_seed=_positive_int(doc, "sampler_seed", 0, source))


def load_tune_spec(path: str | os.PathLike) -> TuneSpec:
    """Reads and validates a tune spec file; its relative paths are relative to its folder."""
    source = os.fspath(path)
    doc = load_yaml_file(source, TuneError, "tune spec")
    return parse_tune_spec(doc, source=source, base=Path(source).parent)
