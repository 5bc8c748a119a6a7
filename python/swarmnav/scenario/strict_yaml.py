"""The one way the product reads YAML: scenario files, sweep specs, tune specs, robustness
studies and ``--set`` overrides (``load_yaml`` for text, ``load_yaml_file`` for a file).

Before a document is built, a pass over the parser's events (libyaml's C parser when PyYAML
has it, which is many times faster than the pure-Python one) measures it and refuses, with the
key path where the limit was crossed:

- text longer than ``MAX_YAML_BYTES``;
- nesting deeper than ``MAX_DEPTH`` mappings and lists (deep documents made the pure-Python
  composer and the validators overflow the stack);
- more than ``MAX_VALUES`` values once every alias is expanded (an "alias bomb": a 1 kB
  document whose anchors refer to anchors expands to 10⁹ values when something walks it).

Then it is built with ``yaml.safe_load`` semantics, except that a key given twice in one
mapping is an error (a YAML merge ``<<: *base`` may still be overridden by the mapping's own
keys, as YAML intends).
"""
from __future__ import annotations

import typing
from pathlib import Path
from typing import Any, Callable

import yaml

MAX_YAML_BYTES = 8 * 1024 * 1024
MAX_DEPTH = 64
MAX_VALUES = 2_000_000

_Parser: Any = getattr(yaml, "CSafeLoader", None) or yaml.SafeLoader
C_LOADER = _Parser is not yaml.SafeLoader


class YamlLimitError(ValueError):
    """A document beyond the limits above; ``path`` is the key path (a tuple) where it was seen."""

    def __init__(self, path: tuple, reason: str):
        self.path, self.reason = path, reason
        super().__init__(reason)


class StrictLoader(_Parser):
    """``yaml.safe_load`` semantics, but a key given twice is an error, not a silent overwrite."""


def _construct_mapping(loader, node: yaml.MappingNode, deep: bool = False) -> dict:
    own = [k for k, _ in node.value if k.tag != "tag:yaml.org,2002:merge"]
    loader.flatten_mapping(node)  # merged keys come first; the mapping's own keys override them
    seen: dict = {}
    for key_node in own:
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


class _Frame:
    __slots__ = ("mapping", "children", "size", "anchor", "key")

    def __init__(self, mapping: bool, anchor):
        self.mapping, self.children, self.size, self.anchor, self.key = mapping, 0, 1, anchor, None

    def where(self):
        """This container's current element: the key (mapping) or index (list)."""
        if self.mapping:
            return self.key if self.key is not None else "?"
        return max(self.children - 1, 0)


def _path(stack: list) -> tuple:
    return tuple(f.where() for f in stack)


def measure(text: str, max_depth: int = MAX_DEPTH, max_values: int = MAX_VALUES) -> int:
    """The number of values of the document with every alias expanded; YamlLimitError beyond the limits.

    YAML syntax errors raise ``yaml.YAMLError`` as the loader would.
    """
    if len(text) > MAX_YAML_BYTES:
        raise YamlLimitError((), f"{len(text):,} characters, more than the {MAX_YAML_BYTES:,} a YAML input may have")
    sizes: dict = {}
    stack: list = []
    total = 0

    def add(size: int, scalar_key=None):
        nonlocal total
        if not stack:
            total += size
        else:
            top = stack[-1]
            if top.mapping and top.children % 2 == 0:
                top.key = scalar_key if scalar_key is not None else "?"
            top.children += 1
            top.size += size
            if top.size > max_values:
                raise YamlLimitError(_path(stack), f"expands to more than {max_values:,} values (aliases of aliases?); "
                                                   "write the values out or make the document smaller")

    loader = _Parser(text)
    try:
        while loader.check_event():
            ev = loader.get_event()
            if isinstance(ev, yaml.ScalarEvent):
                if ev.anchor is not None:
                    sizes[ev.anchor] = 1
                add(1, ev.value if stack and stack[-1].mapping and stack[-1].children % 2 == 0 else None)
            elif isinstance(ev, yaml.AliasEvent):
                add(sizes.get(ev.anchor, 1), ev.anchor if stack and stack[-1].mapping else None)
            elif isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                if stack and stack[-1].mapping and stack[-1].children % 2 == 0:
                    stack[-1].key = "?"  # a container as a key
                stack.append(_Frame(isinstance(ev, yaml.MappingStartEvent), ev.anchor))
                if len(stack) > max_depth:
                    stack[-1].children = 1
                    raise YamlLimitError(_path(stack[:-1]), f"nested more than {max_depth} levels deep")
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                frame = stack.pop()
                if frame.anchor is not None:
                    sizes[frame.anchor] = frame.size
                add(frame.size)
    finally:
        loader.dispose()
    return total


def load_yaml(text: str):
    """The document in ``text`` (one document), after ``measure`` let it through.

    Raises ``YamlLimitError`` beyond the limits, ``yaml.YAMLError`` for bad YAML.
    """
    measure(text)
    loader = StrictLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def load_yaml_file(source: str, error: Callable[[str, tuple, str], Exception], what: str):
    """The document in the file at ``source``, read as ``load_yaml`` reads text. Every problem
    (unreadable, not UTF-8, beyond a limit, bad YAML) is raised as ``error(source, key_path,
    reason)``; ``what`` names the file in the message ("cannot read the <what>: ...")."""
    try:
        text = Path(source).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise error(source, (), f"cannot read the {what}: {reason}") from None
    try:
        return load_yaml(text)
    except YamlLimitError as exc:
        raise error(source, exc.path, exc.reason) from None
    except yaml.YAMLError as exc:
        raise error(source, (), yaml_error_reason(exc)) from None


def yaml_error_reason(exc: yaml.YAMLError) -> str:
    """One line for a YAML syntax error: line, column, problem."""
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML does not allow (NUL, ...)
        char = exc.character
        code = f"byte #x{char[0]:02x}" if isinstance(char, bytes) else f"character #x{ord(char) if isinstance(char, str) else char:04x}"
        return f"YAML syntax error at character {exc.position + 1}: unacceptable {code}: {exc.reason}"
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    reason = f"YAML syntax error{where}: {problem}" + (f" ({context})" if context else "")
    return " ".join(reason.split())  # one line, whatever PyYAML put in its message


def too_deep(doc, max_depth: int = MAX_DEPTH):
    """The key path of the first container nested deeper than ``max_depth`` in a document built
    in Python or read from JSON (None when it is within the limit). Iterative: never recurses."""
    stack: list[tuple[Any, tuple]] = [(doc, ())]
    while stack:
        value, path = stack.pop()
        if isinstance(value, dict):
            items = [(k if isinstance(k, (str, int)) else str(k), v) for k, v in value.items()]
        elif isinstance(value, (list, tuple)):
            items = list(enumerate(value))
        else:
            continue
        if len(path) >= max_depth:
            return path
        stack.extend((v, path + (k,)) for k, v in items if isinstance(v, (dict, list, tuple)))
    return None


__all__ = ["C_LOADER", "MAX_DEPTH", "MAX_VALUES", "MAX_YAML_BYTES", "StrictLoader", "YamlLimitError", "load_yaml",
           "measure", "too_deep", "yaml_error_reason"]
