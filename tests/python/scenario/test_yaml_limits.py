"""One YAML path for every file the product reads (scenario, sweep spec, ``--set`` overrides),
with the same limits: alias bombs, deep nesting and oversized text are refused with one line
naming the file and the key path, before anything expands; merge keys may be overridden.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import swarmnav
from swarmnav.scenario import ScenarioError
from swarmnav.scenario import strict_yaml as sy
from swarmnav.sweeps.errors import SweepError
from swarmnav.sweeps.spec import load_spec, parse_spec

REPO = Path(__file__).resolve().parents[3]
OPEN_FIELD = (REPO / "scenarios" / "open-field.yaml").read_text()


def _bomb(levels: int, fan: int, key: str = "x") -> str:
    """A billion-laughs document: each anchor lists the previous one ``fan`` times."""
    lines = [f"a0: &a0 [{', '.join(['lol'] * fan)}]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * fan)}]")
    lines.append(f"{key}: *a{levels - 1}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("levels,fan", [(9, 10), (30, 2), (5, 40), (4, 1000)])
def test_alias_bombs_are_measured_not_expanded(levels, fan):
    assert fan ** levels > sy.MAX_VALUES  # the bomb is big; the text is small
    with pytest.raises(sy.YamlLimitError) as info:
        sy.load_yaml(_bomb(levels, fan))
    assert "expands to more than" in info.value.reason


def test_alias_counting_is_exact_for_a_small_expansion():
    # a0 = 3 scalars + its list = 4; a1 = 2 * a0 + its list = 9; top mapping: 1 + 2 keys + 4 + 9 + ...
    text = "a0: &a0 [x, y, z]\na1: &a1 [*a0, *a0]\n"
    assert sy.measure(text) == 1 + (1 + 4) + (1 + 9)
    assert sy.load_yaml(text) == {"a0": ["x", "y", "z"], "a1": [["x", "y", "z"]] * 2}


@pytest.mark.parametrize("depth", [65, 200, 1500])
@pytest.mark.parametrize("style", ["flow", "block"])
def test_deep_nesting_is_refused_with_its_key_path(depth, style):
    if style == "flow":
        text = "groups:\n  - start: " + "[" * depth + "]" * depth + "\n"
    else:
        text = "groups:\n" + "".join("  " * (i + 1) + f"k{i}:\n" for i in range(depth)) + "  " * (depth + 1) + "v\n"
    with pytest.raises(sy.YamlLimitError) as info:
        sy.load_yaml(text)
    assert f"nested more than {sy.MAX_DEPTH} levels" in info.value.reason
    assert info.value.path[0] == "groups" and len(info.value.path) == sy.MAX_DEPTH


def test_nesting_at_the_limit_loads():
    depth = sy.MAX_DEPTH - 1  # the top-level mapping is one level
    assert sy.measure("k: " + "[" * depth + "]" * depth) > 0


def test_oversized_text_is_refused_before_parsing():
    with pytest.raises(sy.YamlLimitError) as info:
        sy.measure("#" * (sy.MAX_YAML_BYTES + 1))
    assert "more than" in info.value.reason


@pytest.mark.parametrize("text,expected", [
    ("base: &b {x: 1, y: 2}\nd:\n  <<: *b\n  y: 3\n", {"x": 1, "y": 3}),
    ("base: &b {x: 1}\nd:\n  <<: [*b, {z: 4}]\n  x: 0\n", {"x": 0, "z": 4}),
    ("base: &b {x: 1}\nd:\n  <<: *b\n", {"x": 1}),
])
def test_merge_keys_may_be_overridden_by_the_mappings_own_keys(text, expected):
    assert sy.load_yaml(text)["d"] == expected


def test_a_key_given_twice_is_still_an_error_next_to_a_merge():
    with pytest.raises(yaml.YAMLError) as info:
        sy.load_yaml("base: &b {x: 1}\nd:\n  <<: *b\n  y: 1\n  y: 2\n")
    assert "given twice" in sy.yaml_error_reason(info.value)


def test_the_c_parser_is_used_when_pyyaml_has_it():
    assert sy.C_LOADER == hasattr(yaml, "CSafeLoader")
    assert issubclass(sy.StrictLoader, getattr(yaml, "CSafeLoader", yaml.SafeLoader))


# --- through the three readers ---------------------------------------------------------------

def test_scenario_file_with_an_alias_bomb_names_file_and_key(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(OPEN_FIELD + _bomb(9, 10, key="description_extra").replace("a", "q"))
    with pytest.raises(ScenarioError) as info:
        swarmnav.load_scenario(path)
    text = str(info.value)
    assert text.startswith(str(path)) and "expands to more than" in text and "\n" not in text


def test_deep_scenario_file_through_the_cli_exits_2_with_file_and_key(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text(OPEN_FIELD.replace("obstacles:", "extra: " + "[" * 400 + "]" * 400 + "\nobstacles:", 1))
    p = subprocess.run([sys.executable, "-m", "swarmnav", "validate", str(path)], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and "extra" in lines[0] and "nested more than" in lines[0]
    assert "Traceback" not in p.stderr and "recursion" not in p.stderr


def test_deep_documents_built_in_python_are_refused_too():
    doc = yaml.safe_load(OPEN_FIELD)
    deep: list = []
    node = deep
    for _ in range(300):
        node.append([])
        node = node[0]
    doc["description"] = deep
    with pytest.raises(ScenarioError) as info:
        swarmnav.parse_scenario(doc)
    assert info.value.path[0] == "description" and "nested more than" in info.value.reason


@pytest.mark.parametrize("value", ["[" * 300 + "]" * 300, "{a: " * 200 + "1" + "}" * 200])
def test_deep_override_values_are_refused_with_the_override(tmp_path, value):
    path = tmp_path / "s.yaml"
    path.write_text(OPEN_FIELD)
    with pytest.raises(ScenarioError) as info:
        swarmnav.load_scenario(path, overrides=[f"world.seed={value}"])
    assert info.value.path[:2] == ("world", "seed") and "nested more than" in info.value.reason


def test_an_override_alias_bomb_is_refused(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(OPEN_FIELD)
    bomb = "[" + ", ".join(["&a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"] +
                           [f"&a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]) + "]"
    with pytest.raises(ScenarioError) as info:
        swarmnav.load_scenario(path, overrides=[f"description={bomb}"])
    assert "expands to more than" in info.value.reason


def test_a_deep_override_key_path_is_refused(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(OPEN_FIELD)
    with pytest.raises(ScenarioError) as info:
        swarmnav.load_scenario(path, overrides=["world" + ".a" * 500 + "=1"])
    assert "levels deep" in info.value.reason


def _spec_dir(tmp_path) -> Path:
    (tmp_path / "open-field.yaml").write_text(OPEN_FIELD)
    return tmp_path


@pytest.mark.parametrize("levels,fan", [(9, 10), (25, 2)])
def test_sweep_spec_alias_bomb_is_refused(tmp_path, levels, fan):
    d = _spec_dir(tmp_path)
    (d / "s.yaml").write_text("scenarios: [open-field.yaml]\nseeds: 1\n" + _bomb(levels, fan, key="description"))
    with pytest.raises(SweepError) as info:
        load_spec(d / "s.yaml")
    assert str(info.value).startswith(str(d / "s.yaml")) and "expands to more than" in str(info.value)


def test_sweep_spec_deep_nesting_names_the_key(tmp_path):
    d = _spec_dir(tmp_path)
    (d / "s.yaml").write_text("scenarios: [open-field.yaml]\nseeds: 1\noverrides:\n  description: "
                              + "[" * 500 + "]" * 500 + "\n")
    p = subprocess.run([sys.executable, "-m", "swarmnav", "sweep", str(d / "s.yaml"), "--out", str(d / "out")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "overrides.description" in p.stderr and "nested more than" in p.stderr and "Traceback" not in p.stderr
    assert not (d / "out").exists()


def test_a_scenario_of_a_sweep_with_a_bomb_is_refused(tmp_path):
    d = _spec_dir(tmp_path)
    (d / "bomb.yaml").write_text(OPEN_FIELD + _bomb(9, 10, key="zz"))
    with pytest.raises(SweepError) as info:
        parse_spec({"scenarios": ["bomb.yaml"], "seeds": 1}, source="spec", base=d)
    assert "bomb.yaml" in str(info.value) and "expands to more than" in str(info.value)


def test_a_deep_spec_built_in_python_is_refused(tmp_path):
    d = _spec_dir(tmp_path)
    value: list = []
    node = value
    for _ in range(100):
        node.append([])
        node = node[0]
    with pytest.raises(SweepError) as info:
        parse_spec({"scenarios": ["open-field.yaml"], "seeds": 1, "overrides": {"description": value}}, base=d)
    assert info.value.path[:2] == ("overrides", "description")


# --- the tune spec and the robustness study read through the same path -----------------------

@pytest.mark.parametrize("levels,fan", [(9, 10), (25, 2)])
def test_tune_spec_alias_bomb_is_refused(tmp_path, levels, fan):
    from swarmnav.tuning.spec import TuneError, load_tune_spec

    path = tmp_path / "t.yaml"
    path.write_text((REPO / "studies" / "tune-traps.yaml").read_text() + _bomb(levels, fan, key="zz"))
    with pytest.raises(TuneError) as info:
        load_tune_spec(path)
    assert str(info.value).startswith(str(path)) and "expands to more than" in str(info.value)


def test_tune_spec_key_given_twice_is_refused(tmp_path):
    from swarmnav.tuning.spec import TuneError, load_tune_spec

    path = tmp_path / "t.yaml"
    path.write_text((REPO / "studies" / "tune-traps.yaml").read_text() + "trials: 3\ntrials: 4\n")
    with pytest.raises(TuneError) as info:
        load_tune_spec(path)
    assert "trials" in str(info.value)


def _study(tmp_path, extra: str) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(f"name: s\nscenarios: [{REPO / 'scenarios' / 'paper-wall.yaml'}]\nseeds: 1\n"
                    "noise:\n  ray_noise: {key: sensing.ray_noise, levels: [0, 0.1]}\n" + extra)
    return path


@pytest.mark.parametrize("extra, words", [
    (_bomb(9, 10, key="description"), "expands to more than"),
    ("overrides:\n  description: " + "[" * 200 + "]" * 200 + "\n", "nested more than"),
    ("seeds: 2\n", "seeds"),
])
def test_robustness_study_file_limits(tmp_path, extra, words):
    from swarmnav.sweeps.robustness import load_study

    path = _study(tmp_path, extra)
    with pytest.raises(ScenarioError) as info:
        load_study(path)
    assert str(info.value).startswith(str(path)) and words in str(info.value)


def test_study_command_with_a_bomb_in_a_robustness_file_is_one_line(tmp_path):
    path = _study(tmp_path, _bomb(9, 10, key="description"))
    p = subprocess.run([sys.executable, "-m", "swarmnav", "study", "--spec", str(path), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "expands to more than" in p.stderr and "Traceback" not in p.stderr
