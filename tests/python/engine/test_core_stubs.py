"""The hand-kept type stubs of the engine (``swarmnav/_core.pyi``) match the extension: the same
functions, classes, methods and properties, with the same parameter names, and they ship in
the installed package with ``py.typed``."""

from __future__ import annotations

import ast
import re
from importlib import resources

import pytest

from swarmnav import _core

STUB = resources.files("swarmnav") / "_core.pyi"


def _stub_tree() -> ast.Module:
    assert STUB.is_file(), "swarmnav/_core.pyi is not in the installed package"
    return ast.parse(STUB.read_text(encoding="utf-8"))


def _public(names) -> set:
    return {n for n in names if not n.startswith("_")}


def _same(stub: set, engine: set, where: str) -> None:
    assert stub == engine, (f"python/swarmnav/_core.pyi is out of step with the bindings in {where}: "
                            f"declare {sorted(engine - stub)}, remove {sorted(stub - engine)}")


def _stub_members(node) -> dict:
    """name -> parameter names (None for a property) of the defs in a module or class body."""
    out = {}
    for item in node.body:
        if isinstance(item, ast.FunctionDef) and not item.name.startswith("_"):
            is_property = any(isinstance(d, ast.Name) and d.id == "property" for d in item.decorator_list)
            params = [a.arg for a in item.args.args if a.arg != "self"]
            out[item.name] = None if is_property else params
    return out


def _engine_params(function) -> list:
    """Parameter names from the signature line pybind11 writes first in a docstring."""
    first = (function.__doc__ or "").strip().splitlines()[0]
    inside = first[first.index("(") + 1:first.rindex(") ->")]
    names = re.findall(r"(?:^|, )(\w+): ", inside)
    return [n for n in names if n != "self"]


def test_py_typed_ships():
    assert (resources.files("swarmnav") / "py.typed").is_file()


def test_module_functions_and_classes_match():
    tree = _stub_tree()
    classes = {c.name: c for c in tree.body if isinstance(c, ast.ClassDef)}
    functions = _stub_members(tree)
    _same(set(classes) | set(functions), _public(dir(_core)), "swarmnav._core")
    for name, params in functions.items():
        assert params == _engine_params(getattr(_core, name)), f"_core.pyi: the parameters of {name}"


@pytest.mark.parametrize("cls", ["World", "Controller", "PythonController", "PerceptionBatch"])
def test_class_members_match(cls):
    stub = next(c for c in _stub_tree().body if isinstance(c, ast.ClassDef) and c.name == cls)
    members = _stub_members(stub)
    engine = getattr(_core, cls)
    _same(set(members), _public(dir(engine)), cls)
    for name, params in members.items():
        attr = getattr(engine, name)
        assert (params is None) == isinstance(attr, property), f"{cls}.{name}: property or method"
        if params is not None:
            assert params == _engine_params(attr), f"_core.pyi: the parameters of {cls}.{name}"
    init = next(i for i in stub.body if isinstance(i, ast.FunctionDef) and i.name == "__init__") if cls == "World" else None
    if init is not None:
        assert [a.arg for a in init.args.args if a.arg != "self"] == _engine_params(engine.__init__)
