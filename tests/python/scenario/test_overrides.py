"""``--set KEY.PATH=VALUE`` overrides: set, created, validated, and named in messages."""

from __future__ import annotations

import pytest

import yaml

from swarmnav.scenario import ScenarioError, apply_overrides, format_path, load_scenario, parse_scenario
from support.scenario_documents import base_doc


def test_overrides_set_values():
    s = parse_scenario(base_doc(), overrides=["world.seed=4", "controller.d_formation=3.5",
                                              "groups.0.count=5", "groups[0].start.grid.center=[1, 2]"])  # fmt: skip
    assert s.world.seed == 4 and s.controller == {"d_formation": 3.5}
    assert s.groups[0].count == 5 and s.groups[0].start.grid.center == (1.0, 2.0)
    assert len(s.robot_table()) == 5


def test_apply_overrides_copies_and_creates():
    doc = base_doc()
    out = apply_overrides(doc, ["robot.radius=0.3", "groups[0].name=other"], "x.yaml")
    assert out["robot"] == {"radius": 0.3} and out["groups"][0]["name"] == "other"
    assert doc == base_doc()  # the input is not touched
    assert apply_overrides(doc, "world.seed=9", "x.yaml")["world"]["seed"] == 9  # one string = one override


def test_overrides_are_validated_and_named():
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base_doc(), source="f.yaml", overrides=["world.dt=1e3"])
    assert str(info.value).startswith("f.yaml: world.dt: expected a number")
    assert "1.0e+3 or 1000" in info.value.reason and "(set by override 'world.dt=1e3')" in info.value.reason
    with pytest.raises(ScenarioError, match=r"world\.dt: too large.*set by override 'world\.dt=0\.5'"):
        parse_scenario(base_doc(), overrides=["world.dt=0.5"])
    with pytest.raises(ScenarioError, match=r"world\.sed: unknown key 'sed' \(did you mean 'seed'\?\)"):
        parse_scenario(base_doc(), overrides=["world.sed=1"])


@pytest.mark.parametrize(
    ("override", "path", "reason"),
    [
        ("world.seed", "", "override 'world.seed' must look like KEY.PATH=VALUE"),
        ("=4", "", "must look like KEY.PATH=VALUE"),
        ("world..seed=4", "", "must look like KEY.PATH=VALUE"),
        ("groups[x].count=1", "", "must look like KEY.PATH=VALUE"),
        ("0.count=1", "", "must look like KEY.PATH=VALUE"),
        (42, "", "override 42 must look like"),
        ("world.seed=", "world.seed", "gives no value after '='"),
        ("world.seed=[1,", "world.seed", "YAML syntax error"),
        ("groups.3.count=1", "groups[3]", "groups is a list of 1, it has no entry 3"),
        ("world.dt.x=1", "world.dt", "world.dt is the number 0.03, not a mapping or list"),
    ],
)
def test_bad_override(override, path, reason):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base_doc(), source="f.yaml", overrides=[override])
    assert format_path(info.value.path) == path
    assert reason in info.value.reason and str(info.value).startswith("f.yaml: ")


def test_load_scenario_with_overrides(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(base_doc()))
    s = load_scenario(f, overrides=["world.seed=3"])
    assert s.world.seed == 3 and s.source == str(f)
