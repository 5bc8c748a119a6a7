"""The sweep spec: read a YAML file or a dict, validate it, and name every problem by its key path."""
from __future__ import annotations

import collections
import difflib
import glob
import hashlib
import math
import os
import re
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, PrivateAttr, ValidationError, ValidationInfo, field_validator, model_validator

from ..scenario import ScenarioError, format_path, parse_scenario
from ..scenario.errors import control_character, printable, show
from ..scenario.strict_yaml import MAX_DEPTH, YamlLimitError, load_yaml, too_deep, yaml_error_reason
from .errors import SweepError
from .tables import KEY_COLUMNS, RESULT_COLUMNS

SPEC_KEYS = ("name", "description", "scenarios", "exclude", "seeds", "overrides", "grid", "variants")
DEFAULT_VARIANT = "default"
#: A seed is a 64-bit signed integer in the tables and the engine.
MAX_SEED = 2**63 - 1
#: Runs in one plan (scenarios x variants x grid points x seeds): each planned run costs about
#: a kilobyte before the first one starts.
MAX_PLAN_RUNS = 200_000


class ScenarioEntry(BaseModel):
    """One scenario file of a sweep, read once by the parent and shipped to the workers."""

    model_config = ConfigDict(frozen=True)

    name: str
    source: str  # as the spec gave it (for messages and the run directory), never absolute
    doc: dict
    digest: str


_KEY_PART = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*|\d+|\*")


def normal_key(key: Any, source: str, where: tuple) -> str:
    """``'groups[0].start.jitter'`` -> ``'groups.0.start.jitter'``; rejects what cannot be a key path."""
    if not isinstance(key, str) or not key.strip():
        raise SweepError(source, where, f"a key path must be text like controller.d_formation (got {key!r})")
    text = re.sub(r"\[(\d+|\*)\]", r".\1", key.strip())
    parts = text.split(".")
    if not all(_KEY_PART.fullmatch(p) for p in parts) or not re.match(r"[A-Za-z_]", parts[0]):
        raise SweepError(source, where, f"{key!r} is not a key path (write e.g. controller.d_formation, "
                                        f"groups.0.count or groups.*.start.jitter)")
    if parts[:2] == ["world", "seed"]:
        raise SweepError(source, where, "world.seed comes from the spec's seeds:, it cannot be overridden")
    return ".".join(parts)


def _plain_text(value: str, source: str, where: tuple, allowed: str = "\n\t") -> str:
    """Text without control characters: grid values and names are printed in tables and messages."""
    ch = control_character(value, allowed)
    if ch is not None:
        raise SweepError(source, where, f"holds the control character {printable(ch)} (got {value!r}): a terminal "
                                        "printing it would act on it; write plain text")
    return value


def plain_value(value: Any, source: str, where: tuple) -> Any:
    if isinstance(value, str):
        return _plain_text(value, source, where)
    if isinstance(value, float) and not math.isfinite(value):  # no scenario value may be one, and JSON has none
        raise SweepError(source, where, f"must be a finite number (got {show(value)})")
    if isinstance(value, int) and not isinstance(value, bool) and not -(2**63) <= value <= MAX_SEED:
        # the tables hold 64-bit integers (and no scenario key takes a larger one)
        raise SweepError(source, where, f"must fit in 64 bits (got {show(value)})")
    if value is None or isinstance(value, (bool, int, float)):
        return value
    if isinstance(value, list):
        return [plain_value(v, source, where) for v in value]
    if isinstance(value, dict):
        return {str(k): plain_value(v, source, where) for k, v in value.items()}
    raise SweepError(source, where, f"values must be numbers, text, true/false, lists or mappings "
                                    f"(got {type(value).__name__}: {value!r}; quote it to pass text)")


def override_map(value: Any, source: str, where: tuple) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SweepError(source, where, f"must be a mapping of KEY.PATH: VALUE (got {type(value).__name__})")
    out: dict = {}
    for k, v in value.items():
        key = normal_key(k, source, where + (str(k),))
        if key in out:
            raise SweepError(source, where + (str(k),), f"the key path {key} is given twice")
        out[key] = plain_value(v, source, where + (str(k),))
    return out


def _seeds(value: Any, source: str) -> tuple:
    where = ("seeds",)
    if isinstance(value, bool) or value is None:
        raise SweepError(source, where, f"must be a count (seeds 0..N-1) or a list of seeds (got {value!r})")
    if isinstance(value, int):
        if value < 1:
            raise SweepError(source, where, f"must be at least 1 (got {value})")
        if value > MAX_PLAN_RUNS:
            raise SweepError(source, where, f"{value:,} seeds is more than the {MAX_PLAN_RUNS:,} runs a sweep may plan; "
                                            "use fewer seeds or split the sweep")
        return tuple(range(value))
    if isinstance(value, list):
        if not value:
            raise SweepError(source, where, "needs at least one seed")
        for i, s in enumerate(value):
            if isinstance(s, bool) or not isinstance(s, int) or s < 0:
                raise SweepError(source, where + (i,), f"a seed is an integer >= 0 (got {s!r})")
            if s > MAX_SEED:
                raise SweepError(source, where + (i,), f"a seed must be < 2**63 = {MAX_SEED + 1:,} (got {s})")
        if len(value) > MAX_PLAN_RUNS:
            raise SweepError(source, where, f"{len(value):,} seeds is more than the {MAX_PLAN_RUNS:,} runs a sweep "
                                            "may plan")
        dupes = sorted({s for s, n in collections.Counter(value).items() if n > 1})
        if dupes:
            raise SweepError(source, where, f"seeds given twice: {', '.join(map(str, dupes))}")
        return tuple(value)
    hint = " (YAML 1.1 reads 1e3 as text: write 1000)" if isinstance(value, str) else ""
    raise SweepError(source, where, f"must be a count or a list of seeds (got {value!r}){hint}")


def _expand_paths(entries: Any, base: Path, source: str, key: str) -> list:
    """(path, as shown, index in the spec's list) for a list of file names and glob patterns."""
    if isinstance(entries, str):
        entries = [entries]
    if not isinstance(entries, list) or (key == "scenarios" and not entries):
        raise SweepError(source, (key,), "must be a list of scenario files (glob patterns allowed)")
    out = []
    for i, entry in enumerate(entries):
        if not isinstance(entry, str) or not entry.strip():
            raise SweepError(source, (key, i), f"must be a file name or a glob pattern (got {entry!r})")
        path = Path(entry)
        full = path if path.is_absolute() else base / path
        if glob.has_magic(entry):
            matches = sorted(glob.glob(str(full)))
            if not matches and key == "scenarios":
                raise SweepError(source, (key, i), f"the pattern {entry!r} matches no file "
                                                   f"(paths are relative to the spec's folder {base})")
            shown = [m if path.is_absolute() else os.path.relpath(m, base) if base != Path(".") else m
                     for m in matches]
            out += [(Path(m), s, i) for m, s in zip(matches, shown)]
        else:
            if key == "scenarios" and not full.is_file():
                raise SweepError(source, (key, i), f"no such scenario file: {full} "
                                                   f"(paths are relative to the spec's folder)")
            out.append((full, entry, i))
    return out


def _read_scenario(path: Path, shown: str, source: str, where: tuple) -> ScenarioEntry:
    try:
        data = path.read_bytes()
        doc = load_yaml(data.decode("utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(source, where, f"cannot read {shown}: {exc}") from None
    except YamlLimitError as exc:
        raise SweepError(source, where, f"{shown}: {format_path(exc.path) + ': ' if exc.path else ''}{exc.reason}") from None
    except yaml.YAMLError as exc:
        raise SweepError(source, where, f"{shown}: {yaml_error_reason(exc)}") from None
    try:  # fail now, not once per run, when the file itself is broken
        scenario = parse_scenario(doc, source=shown)
    except ScenarioError as exc:
        raise SweepError(source, where, f"the scenario does not load: {exc}") from None
    return ScenarioEntry(name=scenario.name, source=shown, doc=doc, digest=hashlib.sha256(data).hexdigest())


class SweepSpec(BaseModel):
    """A validated sweep spec (frozen): build it with ``parse_spec`` or ``load_spec``.

    Each field is validated from the spec document as written (``seeds: 20`` becomes the seeds
    0..19, ``scenarios:`` the files read and checked); a problem is a ``SweepError`` naming its
    key path. ``variants`` always has at least one entry.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    description: str = ""
    exclude: tuple = ()
    scenarios: tuple[ScenarioEntry, ...]
    seeds: tuple[int, ...]
    overrides: dict[str, Any] = {}
    grid: dict[str, list] = {}
    variants: dict[str, dict[str, Any]] = {DEFAULT_VARIANT: {}}

    _source: str = PrivateAttr(default="<spec>")

    @property
    def source(self) -> str:
        """Where the spec came from (a file path, or ``"<spec>"``)."""
        return self._source

    def to_dict(self) -> dict:
        return {"name": self.name, "description": self.description,
                "scenarios": [s.source for s in self.scenarios], "seeds": list(self.seeds),
                "overrides": self.overrides, "grid": self.grid, "variants": self.variants}

    @model_validator(mode="before")
    @classmethod
    def _a_mapping(cls, doc: Any, info: ValidationInfo) -> Any:
        source = _context(info)[0]
        if not isinstance(doc, dict):
            raise SweepError(source, (), "a sweep spec is a mapping with scenarios:, seeds: and optionally "
                                         f"grid:, overrides:, variants: (got {type(doc).__name__})")
        if doc.get("name", "") == "":  # no name (or an empty one): the spec file's
            doc = {**doc, "name": Path(source).stem}
        return doc

    @field_validator("name", "description", mode="before")
    @classmethod
    def _text(cls, value: Any, info: ValidationInfo) -> Any:
        if not isinstance(value, str):
            raise SweepError(_context(info)[0], (str(info.field_name),), f"must be text (got {value!r})")
        return _plain_text(value, _context(info)[0], (str(info.field_name),), "" if info.field_name == "name" else "\n\t")

    @field_validator("exclude", mode="before")
    @classmethod
    def _exclude(cls, value: Any, info: ValidationInfo) -> tuple:
        source, base = _context(info)
        return tuple(p.resolve() for p, _, _ in _expand_paths(value or [], base, source, "exclude"))

    @field_validator("scenarios", mode="before")
    @classmethod
    def _scenarios(cls, value: Any, info: ValidationInfo) -> tuple:
        source, base = _context(info)
        excluded = set(info.data.get("exclude", ()))
        scenarios: list[ScenarioEntry] = []
        seen: dict[str, Path] = {}
        for path, shown, i in _expand_paths(value, base, source, "scenarios"):
            if path.resolve() in excluded or path.resolve() in set(seen.values()):
                continue
            entry = _read_scenario(path, shown, source, ("scenarios", i))
            if entry.name in seen:
                raise SweepError(source, ("scenarios", i), f"{shown} and another file are both named "
                                                           f"{entry.name!r}; a sweep tells scenarios apart by name")
            seen[entry.name] = path.resolve()
            scenarios.append(entry)
        if not scenarios:
            raise SweepError(source, ("scenarios",), "no scenario left after exclude:")
        return tuple(scenarios)

    @field_validator("seeds", mode="before")
    @classmethod
    def _seeds(cls, value: Any, info: ValidationInfo) -> tuple:
        return _seeds(value, _context(info)[0])

    @field_validator("overrides", mode="before")
    @classmethod
    def _overrides(cls, value: Any, info: ValidationInfo) -> dict:
        return override_map(value, _context(info)[0], ("overrides",))

    @field_validator("grid", mode="before")
    @classmethod
    def _grid(cls, value: Any, info: ValidationInfo) -> dict:
        return _grid(value, _context(info)[0])

    @field_validator("variants", mode="before")
    @classmethod
    def _variants(cls, value: Any, info: ValidationInfo) -> dict:
        source = _context(info)[0]
        if value is None:
            return {DEFAULT_VARIANT: {}}
        if not isinstance(value, dict) or not value:
            raise SweepError(source, ("variants",), "must be a mapping of name: {KEY.PATH: VALUE, ...}")
        grid = info.data.get("grid", {})
        variants = {}
        for name, ov in value.items():
            if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
                raise SweepError(source, ("variants", str(name)), "a variant name is letters, digits and _.+-")
            variants[name] = override_map(ov, source, ("variants", name))
            clash = sorted(set(variants[name]) & set(grid))
            if clash:
                raise SweepError(source, ("variants", name, clash[0]), "is also a grid key; set it in one place")
        return variants

    @model_validator(mode="after")
    def _overrides_not_in_grid(self, info: ValidationInfo) -> "SweepSpec":
        for key in self.overrides:
            if key in self.grid:
                raise SweepError(_context(info)[0], ("overrides", key), "is also a grid key; set it in one place")
        return self

    @model_validator(mode="after")
    def _plan_fits(self, info: ValidationInfo) -> "SweepSpec":
        points = math.prod(len(v) for v in self.grid.values())
        runs = len(self.scenarios) * len(self.variants) * len(self.seeds) * points
        if runs > MAX_PLAN_RUNS:
            raise SweepError(_context(info)[0], ("grid",) if self.grid else ("seeds",),
                             f"the plan has {runs:,} runs ({len(self.scenarios)} scenarios x {len(self.variants)} "
                             f"variants x {points:,} grid points x {len(self.seeds):,} seeds), more than the "
                             f"{MAX_PLAN_RUNS:,} a sweep may have; use fewer grid values or seeds")
        return self


def _context(info: ValidationInfo) -> tuple[str, Path]:
    """(source, base folder) of the spec being validated."""
    context = info.context or {}
    return context.get("source", "<spec>"), context.get("base", Path("."))


def _grid(value: Any, source: str) -> dict:
    grid_doc = value or {}
    if not isinstance(grid_doc, dict):
        raise SweepError(source, ("grid",), f"must be a mapping of KEY.PATH: [values] (got {type(grid_doc).__name__})")
    grid: dict = {}
    reserved = set(KEY_COLUMNS) | set(RESULT_COLUMNS)
    for k, values in grid_doc.items():
        key = normal_key(k, source, ("grid", str(k)))
        if key in grid:
            raise SweepError(source, ("grid", str(k)), f"the key path {key} is given twice")
        if key in reserved:
            raise SweepError(source, ("grid", str(k)), f"{key!r} is a column of the results table; "
                                                       "it cannot be a grid key")
        if "*" in key.split("."):
            raise SweepError(source, ("grid", str(k)), "'*' is allowed in overrides: and variants:, "
                                                       "not in grid keys (they name a column)")
        if not isinstance(values, list) or not values:
            raise SweepError(source, ("grid", str(k)), f"needs a non-empty list of values (got {values!r})")
        values = [plain_value(v, source, ("grid", str(k))) for v in values]
        dupes = [v for i, v in enumerate(values) if v in values[:i]]
        if dupes:
            raise SweepError(source, ("grid", str(k)), f"the value {dupes[0]!r} is given twice")
        grid[key] = values
    return grid


#: The first problem reported: an unknown key, then a missing one, then the rest in file order.
_RANK = {"extra_forbidden": 0, "missing": 1}


def _as_sweep_error(exc: ValidationError, source: str) -> SweepError:
    errors = exc.errors(include_url=False)
    first = min(enumerate(errors), key=lambda ie: (_RANK.get(ie[1]["type"], 2), ie[0]))[1]
    raised = (first.get("ctx") or {}).get("error")
    if isinstance(raised, SweepError):  # a validator's own message, with its key path
        return raised
    key = str(first["loc"][0]) if first["loc"] else ""
    if first["type"] == "extra_forbidden":
        close = difflib.get_close_matches(key, SPEC_KEYS, n=1)
        hint = f"did you mean {close[0]!r}?" if close else f"allowed: {', '.join(SPEC_KEYS)}"
        return SweepError(source, (key,), f"unknown key {key!r}; {hint}")
    if first["type"] == "missing":
        return SweepError(source, (key,), "is required")
    return SweepError(source, tuple(first["loc"]), first["msg"])


def parse_spec(doc: Any, source: str = "<spec>", base: str | os.PathLike = ".") -> SweepSpec:
    """Validates a sweep spec (a dict as read from YAML); relative paths are taken from ``base``.

    >>> spec = parse_spec({"scenarios": ["scenarios/open-field.yaml"], "seeds": 3})
    >>> spec.seeds, [s.name for s in spec.scenarios]
    ((0, 1, 2), ['open-field'])
    """
    source = str(source)
    deep = too_deep(doc)
    if deep is not None:  # a spec built in Python (YAML is measured when read)
        raise SweepError(source, deep, f"nested more than {MAX_DEPTH} levels deep")
    try:
        spec = SweepSpec.model_validate(doc, context={"source": source, "base": Path(base)})
    except ValidationError as exc:
        raise _as_sweep_error(exc, source) from None
    spec._source = source
    from .plan import check_keys  # the plan builds the overrides the runs will get

    check_keys(spec)
    return spec


def load_spec(path: str | os.PathLike) -> SweepSpec:
    """Reads and validates a sweep spec file; its relative paths are relative to its folder."""
    source = os.fspath(path)
    try:
        text = Path(source).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(source, (), f"cannot read the sweep spec: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        doc = load_yaml(text)
    except YamlLimitError as exc:
        raise SweepError(source, exc.path, exc.reason) from None
    except yaml.YAMLError as exc:
        raise SweepError(source, (), yaml_error_reason(exc)) from None
    return parse_spec(doc, source=source, base=Path(source).parent)


def as_spec(spec: Any) -> SweepSpec:
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        return load_spec(spec)
    return parse_spec(spec)
