"""``--set KEY.PATH=VALUE`` overrides: parse the key path, read the value as YAML, set it in a document."""
from __future__ import annotations

import copy
import re
from typing import Any

import yaml

from .errors import ScenarioError, format_path, show, type_word
from .strict_yaml import MAX_DEPTH, YamlLimitError, load_yaml, yaml_error_reason

_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*|\d+")
_PART = re.compile(r"^(?P<key>[^\[\]]+)?(?P<index>(\[\d+\])*)$")


def _parse_key_path(key_path: str) -> tuple | None:
    """``'groups[0].count'`` or ``'groups.0.count'`` -> ``('groups', 0, 'count')``."""
    path: list = []
    for part in key_path.split("."):
        m = _PART.match(part)
        if not part or not m or (m["key"] is None and not m["index"]):
            return None
        if m["key"] is not None:
            if not _KEY.fullmatch(m["key"]):
                return None
            path.append(int(m["key"]) if m["key"].isdigit() else m["key"])
        path += [int(i) for i in re.findall(r"\[(\d+)\]", m["index"])]
    return tuple(path) if path and isinstance(path[0], str) else None


def parse_overrides(overrides, source: str) -> list[tuple[tuple, Any, str]]:
    """``(path, value, text)`` for each override; a lone string counts as one override."""
    if isinstance(overrides, str):
        overrides = [overrides]
    return [(*_split_override(o, source), o) for o in overrides]


def _split_override(override: Any, source: str) -> tuple[tuple, Any]:
    text = override if isinstance(override, str) else None
    key_path, sep, raw = (text or "").partition("=")
    path = _parse_key_path(key_path.strip()) if sep else None
    if path is None:
        raise ScenarioError(
            source,
            (),
            f"override {show(override)} must look like KEY.PATH=VALUE, e.g. world.seed=4 or groups[0].count=5",
        )
    if len(path) > MAX_DEPTH:
        raise ScenarioError(source, path[:MAX_DEPTH], f"override key path is more than {MAX_DEPTH} levels deep")
    if not raw.strip():
        raise ScenarioError(source, path, f"override {show(override)} gives no value after '='")
    try:
        value = load_yaml(raw)
    except YamlLimitError as exc:
        raise ScenarioError(source, path + exc.path, f"override {show(override)}: {exc.reason}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(source, path, f"override {show(override)}: {yaml_error_reason(exc)}") from None
    return path, value


def apply_overrides(doc: dict, overrides, source: str) -> dict:
    """A copy of ``doc`` with each ``"KEY.PATH=VALUE"`` set (VALUE read as YAML).

    Missing mappings on the way are created; list entries must exist. Validation is
    left to ``parse_scenario``.

    >>> apply_overrides({"world": {"dt": 0.03}}, ["world.seed=4", "controller.mode=signed"], "x")
    {'world': {'dt': 0.03, 'seed': 4}, 'controller': {'mode': 'signed'}}
    """
    return apply_parsed(doc, parse_overrides(overrides, source), source)


def apply_parsed(doc: dict, parsed: list, source: str) -> dict:
    doc = copy.deepcopy(doc)
    for path, value, override in parsed:
        node: Any = doc
        for depth, key in enumerate(path):
            where = format_path(path[:depth]) or "the top level"
            last = depth == len(path) - 1
            if isinstance(node, list):
                if not isinstance(key, int) or not 0 <= key < len(node):
                    raise ScenarioError(
                        source,
                        path[: depth + 1],
                        f"override {show(override)}: {where} is a list of {len(node)}, it has no entry {key!r}",
                    )
            elif isinstance(node, dict):
                key = str(key)
                if not last and key not in node:
                    node[key] = {}
            else:
                raise ScenarioError(
                    source,
                    path[:depth],
                    f"override {show(override)}: {where} is {type_word(node)}, not a mapping or list",
                )
            if last:
                node[key] = value
            else:
                node = node[key]
    return doc
