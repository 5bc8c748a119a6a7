"""The ``controller:`` section: its kind and parameters, with and without the engine's table."""

from __future__ import annotations

import pytest

from swarmnav.scenario import ScenarioError, parse_scenario
from support.scenario_documents import edited


def test_controller_accepts_anything_scalar_without_engine(no_engine):
    s = parse_scenario(edited({("controller",): {"made_up": 1, "flag": True, "mode": "x", "gain": 2.5}}))
    assert s.controller == {"made_up": 1, "flag": True, "mode": "x", "gain": 2.5}
    # The kinds are the engine's registry: without it, only the kind's type is checked here (the
    # engine refuses an unknown kind when the run starts).
    assert parse_scenario(edited({("controller",): {"kind": "rvo"}})).controller == {"kind": "rvo"}
    with pytest.raises(ScenarioError, match=r"controller\.kind: must be the name of a controller kind"):
        parse_scenario(edited({("controller",): {"kind": 3}}))


def test_controller_kinds_are_the_engines_registry():
    from swarmnav import _core as core

    with pytest.raises(ScenarioError, match=r"controller\.kind: must be one of paper, .*python; got 'rvo'"):
        parse_scenario(edited({("controller",): {"kind": "rvo"}}))
    for kind in core.controller_kinds():
        assert parse_scenario(edited({("controller",): {"kind": kind}})).controller["kind"] == kind


def test_controller_against_the_real_engine():
    from swarmnav import _core as core

    names = [p["name"] for p in core.controller_parameters()]
    assert "d_formation" in names  # SPEC section 6 names it
    s = parse_scenario(edited({("controller",): {"d_formation": 3, "kind": "paper"}}))
    assert s.controller == {"d_formation": 3.0, "kind": "paper"}
    with pytest.raises(ScenarioError, match=r"controller\.d_formaton: .*did you mean 'd_formation'"):
        parse_scenario(edited({("controller",): {"d_formaton": 3}}))


def test_controller_checked_against_engine(fake_engine):
    s = parse_scenario(edited({("controller",): {"d_formation": 3, "group_force": "olfati", "keep_side": False,
                                                  "kind": "potential_field"}}))  # fmt: skip
    assert s.controller == {"d_formation": 3.0, "group_force": "olfati", "keep_side": False, "kind": "potential_field"}
    assert isinstance(s.controller["d_formation"], float)


@pytest.mark.parametrize(
    ("controller", "reason"),
    [
        ({"d_formaton": 3}, "unknown controller parameter 'd_formaton'; did you mean 'd_formation'?"),
        ({"zzz": 3}, "known: d_formation, group_force, keep_side"),
        ({"d_formation": 25}, "must be within [0, 20] m (got 25)"),
        ({"d_formation": True}, "expected a number, got the boolean true"),
        ({"d_formation": "far"}, "expected a number, got the text 'far'"),
        ({"group_force": "signd"}, "must be one of signed, literal, olfati; got 'signd' (did you mean 'signed'?)"),
        ({"keep_side": 1}, "expected true or false, got the number 1"),
        ({"trap_speed": -1}, "must be >= 0 m/s (got -1)"),
        ({"kind": "potential"}, "must be one of paper, orca, social_force, bug2, potential_field, target_only, python; got 'potential' (did you mean"),
    ],
)
def test_bad_controller(fake_engine, controller, reason):
    key = next(iter(controller))
    with pytest.raises(ScenarioError) as info:
        parse_scenario(edited({("controller",): controller}), source="c.yaml")
    assert info.value.path == ("controller", key)
    assert reason in info.value.reason
