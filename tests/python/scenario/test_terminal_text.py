"""Text that reaches a terminal: control characters (ESC sequences, BEL, CSI, the bidirectional
overrides) in a scenario's or a sweep's names and values are refused with the key path, and
whatever a message still quotes (a file name) is printed escaped. Merge keys (``<<: *base``) in
real scenario files and sweep specs, overridden by the mapping's own keys."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import swarmnav
from swarmnav.scenario import ScenarioError
from swarmnav.scenario.errors import control_character, format_path, printable
from swarmnav.sweeps.errors import SweepError
from swarmnav.sweeps.spec import load_spec

REPO = Path(__file__).resolve().parents[3]
BASE = {"name": "a", "groups": [{"name": "g", "count": 1, "target": [5, 0], "start": {"positions": [[0, 0]]}}]}

#: (what, character): every one makes a terminal do something other than print it.
CONTROLS = [("ESC", "\x1b[2J"), ("BEL", "\x07"), ("CSI (C1)", "\x9b31m"), ("backspace", "\x08"),
            ("carriage return", "\r"), ("DEL", "\x7f"), ("right-to-left override", "\u202e"), ("NUL", "\x00")]


def _doc(**changes) -> dict:
    doc = yaml.safe_load(yaml.safe_dump(BASE))
    for key, value in changes.items():
        if key == "group_name":
            doc["groups"][0]["name"] = value
        else:
            doc[key] = value
    return doc


@pytest.mark.parametrize("what,ch", CONTROLS)
@pytest.mark.parametrize("where", ["name", "group_name", "description"])
def test_control_characters_in_names_and_descriptions_are_refused(where, what, ch):
    with pytest.raises(ScenarioError) as info:
        swarmnav.parse_scenario(_doc(**{where: f"x{ch}y"}))
    path = {"name": ("name",), "group_name": ("groups", 0, "name"), "description": ("description",)}[where]
    assert info.value.path == path
    assert "control character" in info.value.reason
    assert control_character(str(info.value)) is None, repr(str(info.value))  # the message itself is safe


@pytest.mark.parametrize("text", ["two\nlines", "a\ttab", "Ünïcödé – ok ✓", "日本語"])
def test_a_description_may_hold_line_breaks_tabs_and_any_printable_text(text):
    assert swarmnav.parse_scenario(_doc(description=text)).description == text


@pytest.mark.parametrize("text", ["two\nlines", "a\ttab"])
def test_a_name_is_one_line(text):
    with pytest.raises(ScenarioError) as info:
        swarmnav.parse_scenario(_doc(name=text))
    assert info.value.path == ("name",)


def test_a_control_character_in_a_key_is_escaped_in_the_key_path():
    with pytest.raises(ScenarioError) as info:
        swarmnav.parse_scenario(_doc(controller={"\x1b[31mred": 1.0}))
    assert control_character(str(info.value)) is None
    assert "controller.\\x1b[31mred" in str(info.value)
    assert format_path(("controller", "a\x07")) == "controller.a\\x07"


@pytest.mark.parametrize("raw,shown", [("a\x1b[2Jb", "a\\x1b[2Jb"), ("\u202eevil", "\\u202eevil"),
                                       ("keep\nlines", "keep\nlines"), ("plain", "plain")])
def test_printable_escapes_controls_and_keeps_what_is_asked(raw, shown):
    assert printable(raw, keep="\n") == shown


def test_through_the_cli_a_hostile_name_is_exit_2_and_the_terminal_sees_no_control(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(_doc(name="\x1b]0;owned\x07\x1b[2J")))
    p = subprocess.run([sys.executable, "-m", "swarmnav", "validate", str(path)], capture_output=True, timeout=120)
    err = p.stderr.decode()
    assert p.returncode == 2, err
    assert "\x1b" not in err and "\x07" not in err and "name: holds the control character \\x1b" in err


def test_a_file_name_holding_an_escape_is_printed_escaped(tmp_path):
    path = tmp_path / "bad\x1b[31m.yaml"
    path.write_text("name: [unclosed\n")
    p = subprocess.run([sys.executable, "-m", "swarmnav", "validate", str(path)], capture_output=True, timeout=120)
    err = p.stderr.decode()
    assert p.returncode == 2 and "\x1b" not in err and "bad\\x1b[31m.yaml" in err, err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("spec,path", [
    ("name: \"sweep\\e[2J\"\n", ("name",)),
    ("description: \"ring\\a\"\n", ("description",)),
    ("grid:\n  description: [ok, \"\\e[31mred\"]\n", ("grid", "description")),
    ("overrides:\n  description: \"\\u202eevil\"\n", ("overrides", "description")),
    ("variants:\n  v1: {description: \"\\b\\b\\b\"}\n", ("variants", "v1", "description")),
])
def test_sweep_specs_refuse_control_characters_in_their_text(tmp_path, spec, path):
    (tmp_path / "s.yaml").write_text(f"scenarios: [{REPO / 'scenarios' / 'open-field.yaml'}]\nseeds: 1\n" + spec)
    with pytest.raises(SweepError) as info:
        load_spec(tmp_path / "s.yaml")
    assert info.value.path == path and "control character" in info.value.reason
    assert control_character(str(info.value)) is None


# --- merge keys in real files ---------------------------------------------------------------------

MERGED = """\
name: merged
world: {dt: 0.03, duration: 1}
groups:
  - &group
    name: left
    count: 2
    target: [20, 0]
    goal_radius: 1.5
    start: {grid: {center: [0, 0], spacing: 2.0, columns: 2}}
  - <<: *group
    name: right
    count: 3
    target: [-20, 0]
    start: {grid: {center: [0, 10], spacing: 2.0, columns: 3}}
"""


def test_a_scenario_file_with_merge_keys_and_overriding_keys_loads(tmp_path):
    path = tmp_path / "merged.yaml"
    path.write_text(MERGED)
    s = swarmnav.load_scenario(path)
    assert [g.name for g in s.groups] == ["left", "right"]
    assert [g.count for g in s.groups] == [2, 3] and s.groups[1].target == (-20.0, 0.0)
    assert s.groups[0].goal_radius == s.groups[1].goal_radius == 1.5  # merged, not overridden
    assert len(s.robot_table()) == 5
    p = subprocess.run([sys.executable, "-m", "swarmnav", "validate", str(path)], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0 and "5 robots in 2 group(s)" in p.stdout, p.stderr


def test_a_key_given_twice_beside_a_merge_is_still_refused(tmp_path):
    path = tmp_path / "twice.yaml"
    path.write_text(MERGED.replace("    name: right\n", "    name: right\n    name: again\n"))
    with pytest.raises(ScenarioError) as info:
        swarmnav.load_scenario(path)
    assert "given twice" in info.value.reason and "'name'" in info.value.reason


def test_a_sweep_spec_with_merged_variants_loads(tmp_path):
    (tmp_path / "s.yaml").write_text(f"""\
scenarios: [{REPO / 'scenarios' / 'open-field.yaml'}]
seeds: 1
variants:
  slow: &slow {{robot.max_speed: 1.0, controller.d_formation: 2.0}}
  slower:
    <<: *slow
    robot.max_speed: 0.5
""")
    spec = load_spec(tmp_path / "s.yaml")
    assert spec.variants == {"slow": {"robot.max_speed": 1.0, "controller.d_formation": 2.0},
                             "slower": {"robot.max_speed": 0.5, "controller.d_formation": 2.0}}


@pytest.mark.parametrize("raw,shown", [("lone\ud800", "lone\\ud800"), ("line\u2028sep", "line\\u2028sep"),
                                       ("zero\u200bwidth", "zero\\u200bwidth"), ("tab\there", "tab\\there")])
def test_printable_escapes_what_a_terminal_cannot_print(raw, shown):
    assert printable(raw, keep="\n") == shown
    printable(raw).encode("utf-8")  # a lone surrogate would raise UnicodeEncodeError on print
