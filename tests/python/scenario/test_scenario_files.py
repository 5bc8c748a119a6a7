"""The project's scenario files: each loads, and the paper's match the SPEC."""

from __future__ import annotations

from pathlib import Path

import pytest

from swarmnav.scenario import load_scenario, parse_scenario

REPO = Path(__file__).resolve().parents[3]


# --- the project's scenario files ---------------------------------------------------------

SCENARIO_FILES = sorted((REPO / "scenarios").glob("*.yaml"))


def test_scenario_files_exist():
    names = {f.name for f in SCENARIO_FILES}
    assert {"paper-wall.yaml", "paper-corridor.yaml", "paper-c-shape.yaml", "open-field.yaml"} <= names


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.name)
def test_scenario_file_loads(path, no_engine):
    s = load_scenario(path)
    assert s.name == path.stem
    assert s.description and "\n" not in s.description
    assert parse_scenario(s.to_dict()) == s


@pytest.mark.parametrize(
    ("name", "count", "columns", "target", "obstacles"),
    [
        ("paper-wall", 9, 3, (35, 0), [
            {"box": {"center": [15.0, 0.0], "size": [0.5, 12.0], "angle": 0.0}},
            {"circle": {"center": [24.0, 4.0], "radius": 1.5}},
            {"circle": {"center": [24.0, -4.0], "radius": 1.5}}]),
        ("paper-corridor", 12, 4, (29, 0), [
            {"wall": {"points": [[10.1, 20.0], [10.1, 1.6], [20.0, 1.6]], "thickness": 0.2}},
            {"wall": {"points": [[10.1, -20.0], [10.1, -1.6], [20.0, -1.6]], "thickness": 0.2}}]),
        ("paper-c-shape", 9, 3, (-22, 0), [
            {"wall": {"points": [[-6.0, 5.0], [-12.0, 5.0], [-12.0, -5.0], [-6.0, -5.0]], "thickness": 0.4}}]),
        ("open-field", 9, 3, (20, 0), []),
    ],
)  # fmt: skip
def test_scenario_file_matches_spec(name, count, columns, target, obstacles, no_engine):
    s = load_scenario(REPO / "scenarios" / f"{name}.yaml")
    (group,) = s.groups
    assert (group.count, group.target, group.goal_radius, group.start.jitter) == (count, target, 2.0, 0.0)
    assert group.start.grid.model_dump() == {"center": (0.0, 0.0), "spacing": 2.0, "columns": columns}
    assert (s.world.dt, s.world.seed) == (0.03, 0)
    assert s.world.duration == (60 if name == "open-field" else 120)
    assert s.to_dict()["obstacles"] == obstacles
