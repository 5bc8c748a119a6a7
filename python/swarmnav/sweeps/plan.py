"""The plan: every (scenario, variant, grid point, seed) of a spec as one run with its journal key."""
from __future__ import annotations

import dataclasses
import itertools
import json
import math
from typing import Any, Sequence

import yaml

from .errors import SweepError
from .spec import ScenarioEntry, SweepSpec, as_spec


@dataclasses.dataclass(frozen=True)
class Run:
    """One planned run: its place in the plan, its journal key, and the task a worker runs."""

    index: int
    key: str
    labels: dict  # scenario, variant, grid values, seed: the row's leading columns
    task: dict


def yaml_text(value: Any) -> str:
    """``value`` as YAML text that reads back as the same value (an override's right side)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=math.inf, allow_unicode=True)
    return text[: -len("\n...\n")] if text.endswith("\n...\n") else text.rstrip("\n")


def _concrete_paths(doc: Any, key: str, entry: ScenarioEntry, spec: SweepSpec, where: tuple) -> list:
    """Expands every ``*`` of ``key`` to the indices of that list in this scenario's document."""
    paths: list[tuple[list[str], Any]] = [([], doc)]
    for part in key.split("."):
        nxt = []
        for prefix, node in paths:
            if part == "*":
                if not isinstance(node, list):
                    raise SweepError(spec.source, where, f"{entry.source}: {'.'.join(prefix) or 'the top level'} "
                                                         f"is not a list, so {key} has nothing to expand")
                nxt += [(prefix + [str(i)], v) for i, v in enumerate(node)]
            else:
                if isinstance(node, dict):
                    child = node.get(part)
                elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
                    child = node[int(part)]
                else:
                    child = None
                nxt.append((prefix + [part], child))
        paths = nxt
    return [".".join(p) for p, _ in paths]


def _overrides_for(entry: ScenarioEntry, spec: SweepSpec, layers: Sequence[tuple]) -> list:
    out = []
    for section, mapping in layers:
        for key, value in mapping.items():
            for path in _concrete_paths(entry.doc, key, entry, spec, section + (key,)):
                out.append(f"{path}={yaml_text(value)}")
    return out


def _matches(key: str, path: tuple) -> bool:
    """True when the spec's key path (``*`` for any index) is a prefix of a scenario key path."""
    parts = key.split(".")
    got = [str(p) for p in path]
    return len(parts) <= len(got) and all(k in ("*", g) for k, g in zip(parts, got))


def check_keys(spec: SweepSpec) -> None:
    """Every override, variant and grid key must name a key of the scenario schema: each scenario
    is read once per variant with them all applied (grid keys at their first value); an unknown
    key is a SweepError at the spec's key, with the schema's "did you mean"."""
    from ..scenario import ScenarioError, format_path, parse_scenario

    first = {k: v[0] for k, v in spec.grid.items()}
    for entry in spec.scenarios:
        for variant, variant_overrides in spec.variants.items():
            layers = [(("overrides",), spec.overrides), (("variants", variant), variant_overrides), (("grid",), first)]
            overrides = _overrides_for(entry, spec, layers)
            try:
                parse_scenario(entry.doc, source=entry.source, overrides=overrides)
            except ScenarioError as exc:
                for path, reason in [(exc.path, exc.reason), *exc.also]:
                    if not reason.startswith(("unknown key", "unknown controller parameter")):
                        continue  # a bad value is that run's outcome, not a broken spec
                    for section, mapping in layers:
                        for key in mapping:
                            if _matches(key, path):
                                raise SweepError(spec.source, section + (key,),
                                                 f"{entry.source}: {format_path(path)}: {reason}") from None


def run_key(scenario: str, variant: str, point: dict, seed: int) -> str:
    """The journal key of a run: what makes it unique in a sweep."""
    return json.dumps({"scenario": scenario, "variant": variant, "grid": point, "seed": seed},
                      sort_keys=True, separators=(",", ":"))


def plan(spec: Any) -> list:
    """Every run of the sweep, in a fixed order (scenario, variant, grid point, seed)."""
    spec = as_spec(spec)
    keys = list(spec.grid)
    points = [dict(zip(keys, values)) for values in itertools.product(*(spec.grid[k] for k in keys))]
    runs: list[Run] = []
    for entry in spec.scenarios:
        for variant, variant_overrides in spec.variants.items():
            for point in points:
                base = _overrides_for(entry, spec, [(("overrides",), spec.overrides),
                                                    (("variants", variant), variant_overrides),
                                                    (("grid",), point)])
                for seed in spec.seeds:
                    labels = {"scenario": entry.name, "variant": variant, **point, "seed": seed}
                    key = run_key(entry.name, variant, point, seed)
                    task = {"key": key, "source": entry.source, "doc": entry.doc,
                            "overrides": base + [f"world.seed={seed}"]}
                    runs.append(Run(index=len(runs), key=key, labels=labels, task=task))
    return runs
