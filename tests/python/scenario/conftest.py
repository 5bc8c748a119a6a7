"""Fixtures of the scenario tests: no engine at all, or a stand-in engine with a few parameters."""
from __future__ import annotations

import copy
import sys
import types

import pytest

import swarmnav


@pytest.fixture
def no_engine(monkeypatch):
    """Make ``from swarmnav import _core`` fail, as it does before the engine is built."""
    monkeypatch.delattr(swarmnav, "_core", raising=False)
    monkeypatch.setitem(sys.modules, "swarmnav._core", None)


FAKE_PARAMETERS = [
    {"name": "d_formation", "kind": "float", "default": 4.0, "unit": "m", "choices": [],
     "min": 0.0, "max": 20.0, "description": "formation distance"},
    {"name": "group_force", "kind": "choice", "default": "signed", "unit": "", "min": 0.0, "max": 0.0,
     "choices": ["signed", "literal", "olfati"], "description": "reading of eq. 4"},
    {"name": "keep_side", "kind": "bool", "default": True, "unit": "", "choices": [],
     "min": 0.0, "max": 1.0, "description": "remember the avoidance side"},
    {"name": "trap_speed", "kind": "float", "default": 0.3, "unit": "m/s", "choices": [],
     "min": 0.0, "max": 1e300, "description": "open-ended, as the engine marks it"},
]  # fmt: skip


@pytest.fixture
def fake_engine(monkeypatch):
    """A stand-in ``swarmnav._core`` that lists the kinds and a few controller parameters."""
    fake = types.ModuleType("swarmnav._core")
    fake.controller_parameters = lambda kind="paper": copy.deepcopy(FAKE_PARAMETERS)
    fake.controller_kinds = lambda: ["paper", "orca", "social_force", "bug2", "potential_field", "target_only"]
    monkeypatch.setitem(sys.modules, "swarmnav._core", fake)
    monkeypatch.setattr(swarmnav, "_core", fake, raising=False)
