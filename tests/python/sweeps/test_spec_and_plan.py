"""Sweep specs (validation, key paths in messages) and the plan (order, keys, precedence)."""
from __future__ import annotations

import json
import os

import pytest

from swarmnav.scenario import parse_scenario
from swarmnav.sweeps import SweepError, load_spec, parse_spec, plan
from swarmnav.sweeps.plan import yaml_text
from support.sweep_specs import OPEN, SCENARIOS, spec_doc



# --- the spec ---------------------------------------------------------------------------------


def test_spec_defaults_and_key_normalisation():
    spec = parse_spec(spec_doc(seeds=3, grid={"groups[0].count": [4, 9]}))
    assert spec.seeds == (0, 1, 2)
    assert list(spec.variants) == ["default"] and spec.variants["default"] == {}
    assert list(spec.grid) == ["groups.0.count"]
    assert [s.name for s in spec.scenarios] == ["open-field"]
    assert parse_spec(spec_doc(seeds=[7, 3])).seeds == (7, 3)


@pytest.mark.parametrize("change, where, reason", [
    ({"scenarios": None}, "scenarios", "must be a list of scenario files"),
    ({"scenarios": []}, "scenarios", "must be a list"),
    ({"seed": 3}, "seed", "did you mean 'seeds'"),
    ({"seeds": 0}, "seeds", "at least 1"),
    ({"seeds": True}, "seeds", "a count"),
    ({"seeds": "1e3"}, "seeds", "write 1000"),
    ({"seeds": [1, 1]}, "seeds", "given twice: 1"),
    ({"seeds": [0, -2]}, "seeds[1]", "integer >= 0"),
    ({"seeds": []}, "seeds", "at least one seed"),
    ({"grid": {"controller.d_formation": 3.5}}, "grid.controller.d_formation", "non-empty list"),
    ({"grid": {"controller.d_formation": []}}, "grid.controller.d_formation", "non-empty list"),
    ({"grid": {"controller.d_formation": [3, 3]}}, "grid.controller.d_formation", "given twice"),
    ({"grid": {"world.seed": [1, 2]}}, "grid.world.seed", "comes from the spec's seeds"),
    ({"grid": {"status": [1]}}, "grid.status", "column of the results table"),
    ({"grid": {"controller..d": [1]}}, "grid.controller..d", "not a key path"),
    ({"grid": {"groups.*.count": [1]}}, "grid.groups.*.count", "not in grid keys"),
    ({"grid": [1, 2]}, "grid", "must be a mapping"),
    ({"overrides": ["world.dt=0.1"]}, "overrides", "must be a mapping"),
    ({"overrides": {"world.seed": 3}}, "overrides.world.seed", "comes from the spec's seeds"),
    ({"variants": {}}, "variants", "must be a mapping"),
    ({"variants": {"a b": {}}}, "variants.a b", "letters, digits"),
    ({"variants": {"v": {"robot.rays": 8}}, "grid": {"robot.rays": [16]}}, "variants.v.robot.rays", "also a grid key"),
    ({"overrides": {"robot.rays": 8}, "grid": {"robot.rays": [16]}}, "overrides.robot.rays", "also a grid key"),
    ({"scenarios": ["no/such/file.yaml"]}, "scenarios[0]", "no such scenario file"),
    ({"scenarios": ["no/such/*.yaml"]}, "scenarios[0]", "matches no file"),
    ({"scenarios": [str(SCENARIOS / "paper-*.yaml"), "no/such.yaml"]}, "scenarios[1]", "no such scenario file"),
    ({"name": 3}, "name", "must be text"),
])
def test_spec_errors_name_the_key(change, where, reason):
    doc = spec_doc()
    doc.update(change)
    with pytest.raises(SweepError) as info:
        parse_spec(doc, source="s.yaml")
    message = str(info.value)
    assert message.startswith(f"s.yaml: {where}: "), message
    assert reason in message


def test_spec_requires_scenarios_and_seeds():
    with pytest.raises(SweepError, match=r"s.yaml: seeds: is required"):
        parse_spec({"scenarios": [OPEN]}, source="s.yaml")
    with pytest.raises(SweepError, match=r"s.yaml: scenarios: is required"):
        parse_spec({"seeds": 2}, source="s.yaml")
    with pytest.raises(SweepError, match="a sweep spec is a mapping"):
        parse_spec([OPEN], source="s.yaml")


def test_spec_file_paths_relative_to_the_spec(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.yaml").write_text((SCENARIOS / "open-field.yaml").read_text())
    (tmp_path / "sweep.yaml").write_text("scenarios: [sub/*.yaml]\nseeds: 1\n")
    spec = load_spec(tmp_path / "sweep.yaml")
    assert [s.source for s in spec.scenarios] == [os.path.join("sub", "a.yaml")]
    (tmp_path / "dup.yaml").write_text("scenarios: [sub/a.yaml, sub/a.yaml, sub/*.yaml]\nseeds: 1\n"
                                       "exclude: [nothing.yaml]\n")
    assert len(load_spec(tmp_path / "dup.yaml").scenarios) == 1  # the same file once
    (tmp_path / "bad.yaml").write_text("scenarios: [sub/a.yaml]\nseeds: 1\nseeds: 2\n")
    with pytest.raises(SweepError, match="given twice"):
        load_spec(tmp_path / "bad.yaml")


def test_spec_rejects_two_files_with_one_name_and_broken_scenarios(tmp_path):
    text = (SCENARIOS / "open-field.yaml").read_text()
    (tmp_path / "a.yaml").write_text(text)
    (tmp_path / "b.yaml").write_text(text)
    with pytest.raises(SweepError, match="both named 'open-field'"):
        parse_spec({"scenarios": ["a.yaml", "b.yaml"], "seeds": 1}, base=tmp_path)
    (tmp_path / "c.yaml").write_text(text.replace("count: 9", "count: -1"))
    with pytest.raises(SweepError, match=r"scenarios\[0\]: the scenario does not load: .*count"):
        parse_spec({"scenarios": ["c.yaml"], "seeds": 1}, base=tmp_path)


def test_exclude_drops_files(tmp_path):
    for name in ("a", "b"):
        (tmp_path / f"{name}.yaml").write_text((SCENARIOS / "open-field.yaml").read_text()
                                               .replace("name: open-field", f"name: {name}"))
    spec = parse_spec({"scenarios": ["*.yaml"], "exclude": ["b.yaml"], "seeds": 1}, base=tmp_path)
    assert [s.name for s in spec.scenarios] == ["a"]
    with pytest.raises(SweepError, match="no scenario left"):
        parse_spec({"scenarios": ["*.yaml"], "exclude": ["*.yaml"], "seeds": 1}, base=tmp_path)


# --- the plan ---------------------------------------------------------------------------------


TWO_GROUPS = {
    "name": "two", "world": {"duration": 5},
    "groups": [{"name": "a", "count": 2, "target": [10, 0], "start": {"positions": [[0, 0], [0, 2]]}},
               {"name": "b", "count": 2, "target": [-10, 0], "start": {"positions": [[4, 0], [4, 2]]}}],
}


def test_plan_order_keys_and_precedence(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(json.dumps(TWO_GROUPS))
    spec = parse_spec({
        "scenarios": [str(path), OPEN], "seeds": [5, 6],
        "overrides": {"groups.*.start.jitter": 0.2, "controller.c1": 0.1},
        "variants": {"base": {}, "pf": {"controller.kind": "paper", "controller.c1": 0.7}},
        "grid": {"controller.d_formation": [3.0, 4.0]},
    })
    runs = plan(spec)
    assert len(runs) == 2 * 2 * 2 * 2
    assert len({r.key for r in runs}) == len(runs)
    assert [(r.labels["scenario"], r.labels["variant"], r.labels["controller.d_formation"], r.labels["seed"])
            for r in runs[:5]] == [("two", "base", 3.0, 5), ("two", "base", 3.0, 6), ("two", "base", 4.0, 5),
                                   ("two", "base", 4.0, 6), ("two", "pf", 3.0, 5)]
    first = runs[4].task["overrides"]
    assert first[:2] == ["groups.0.start.jitter=0.2", "groups.1.start.jitter=0.2"]  # '*' per scenario
    assert first[-1] == "world.seed=5"
    scenario = parse_scenario(runs[4].task["doc"], source="two", overrides=first)
    assert scenario.controller["c1"] == 0.7  # the variant beats the spec-wide overrides
    assert scenario.controller["kind"] == "paper" and scenario.controller["d_formation"] == 3.0
    assert scenario.world.seed == 5 and scenario.groups[1].start.jitter == 0.2
    open_runs = [r for r in runs if r.labels["scenario"] == "open-field"]
    assert open_runs[0].task["overrides"][0] == "groups.0.start.jitter=0.2"


def test_star_needs_a_list():
    with pytest.raises(SweepError, match=r"overrides.world.\*.x: .*world is not a list"):
        plan(parse_spec(spec_doc(overrides={"world.*.x": 1})))


@pytest.mark.parametrize("value", [1e-05, 1.0e12, 3, True, False, "yes", "3", "1e3", None, [1, 2.5], {"a": [1]},
                                   "text: with colon", "é"])
def test_override_values_read_back_as_given(value):
    text = yaml_text(value)
    from swarmnav.scenario import apply_overrides

    assert apply_overrides({}, [f"x.y={text}"], "t")["x"]["y"] == value


def test_plan_is_the_same_whatever_the_spec_object():
    doc = spec_doc(grid={"controller.d_formation": [3.0, 4.0]})
    assert [r.key for r in plan(doc)] == [r.key for r in plan(parse_spec(doc))]
