"""YAML reading for scenario and sweep files: safe_load, but a key given twice is an error,
and PyYAML's errors as one line."""
from __future__ import annotations

import typing

import yaml


class StrictLoader(yaml.SafeLoader):
    """``yaml.safe_load`` semantics, but a key given twice is an error, not a silent overwrite."""


def _construct_mapping(loader: StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    seen: dict = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if isinstance(key, typing.Hashable) and key in seen:
            raise yaml.constructor.ConstructorError(
                f"while reading the mapping that starts at line {node.start_mark.line + 1}",
                node.start_mark,
                f"the key {key!r} is given twice (first at line {seen[key] + 1})",
                key_node.start_mark,
            )
        if isinstance(key, typing.Hashable):
            seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def yaml_error_reason(exc: yaml.YAMLError) -> str:
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML does not allow (NUL, ...)
        char = exc.character
        code = f"byte #x{char[0]:02x}" if isinstance(char, bytes) else f"character #x{char:04x}"
        return f"YAML syntax error at character {exc.position + 1}: unacceptable {code}: {exc.reason}"
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    reason = f"YAML syntax error{where}: {problem}" + (f" ({context})" if context else "")
    return " ".join(reason.split())  # one line, whatever PyYAML put in its message
