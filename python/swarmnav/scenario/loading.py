"""Entry points: read a scenario file or document, apply overrides, validate, and place the robots."""
from __future__ import annotations

import os

import yaml
from pydantic import ValidationError

from . import estimates
from .checks import check_float32_shapes, check_groups, check_start_overlaps, check_targets, check_time
from .controller import checked_controller
from .errors import ScenarioError, type_word
from .overrides import apply_parsed, parse_overrides
from .placement import place_robots
from .robot_models import GroupActuation, GroupSensing, merged_section
from .schema import ROBOT_KEYS, RobotTable, Scenario, blame_override, from_pydantic
from .strict_yaml import MAX_DEPTH, YamlLimitError, load_yaml, too_deep, yaml_error_reason


def load_scenario(path, overrides=()) -> Scenario:
    """Read, validate and lay out the scenario file at ``path``.

    ``overrides`` are ``"KEY.PATH=VALUE"`` strings (VALUE read as YAML), applied before
    validation. Raises ``ScenarioError`` for any problem with the file.

    >>> s = load_scenario("scenarios/open-field.yaml", ["world.seed=4"])
    >>> s.world.seed, len(s.robot_table())
    (4, 9)
    """
    from .. import arguments

    source = arguments.path("swarmnav.load_scenario", "path", path)
    overrides = arguments.text_list("swarmnav.load_scenario", "overrides", overrides)
    try:
        with open(source, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ScenarioError(source, (), f"cannot read the scenario file: {reason}") from None
    try:
        doc = load_yaml(text)
    except YamlLimitError as exc:
        raise ScenarioError(source, exc.path, exc.reason) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(source, (), yaml_error_reason(exc)) from None
    return parse_scenario(doc, source=source, overrides=overrides)


def parse_scenario(doc: dict, source: str = "<dict>", overrides=()) -> Scenario:
    """Validate a scenario document (a dict as read from YAML) and lay out its robots.

    >>> s = parse_scenario({"name": "demo", "groups": [{"name": "a", "count": 2,
    ...     "target": [10, 0], "start": {"positions": [[0, 0], [1, 0]]}}]})
    >>> s.robot_table().position.tolist(), s.world.dt
    ([[0.0, 0.0], [1.0, 0.0]], 0.03)
    """
    source = str(source)
    if not isinstance(doc, dict):
        got = "an empty document" if doc is None else type_word(doc)
        raise ScenarioError(source, (), f"the top level must be a mapping of keys (name:, groups:, ...), got {got}")
    parsed = parse_overrides(overrides, source)
    doc = apply_parsed(doc, parsed, source)
    deep = too_deep(doc)
    if deep is not None:  # a document built in Python or read from JSON (YAML is measured when read)
        raise ScenarioError(source, deep, f"nested more than {MAX_DEPTH} levels deep")
    overridden = [(path, text) for path, _, text in parsed]
    try:
        scenario = Scenario.model_validate(doc)
    except ValidationError as exc:
        raise from_pydantic(exc, source, overridden) from None
    try:
        scenario = _resolve(scenario, source)
        scenario._source = source
        scenario._doc = doc
        scenario._table = _check_and_place(scenario)
    except ScenarioError as exc:
        raise blame_override(exc, overridden) from None
    return scenario


def _resolve(scenario: Scenario, source: str) -> Scenario:
    """Fill each group's robot keys from the defaults; check and normalise the controller."""
    groups = [
        g.model_copy(update={k: getattr(scenario.robot, k) for k in ROBOT_KEYS if getattr(g, k) is None}
                     | {"sensing": merged_section(scenario.sensing, g.sensing, GroupSensing),
                        "actuation": merged_section(scenario.actuation, g.actuation, GroupActuation)})
        for g in scenario.groups
    ]
    controller = checked_controller(scenario.controller, source)
    return scenario._replaced(groups=groups, controller=controller)




def _check_and_place(s: Scenario) -> RobotTable:
    """Everything one model cannot check alone; returns the robot table."""
    src = s.source
    check_groups(s, src)
    estimates.check_robot_count(s, src)  # before a single robot is placed
    check_time(s, src)
    specs = s.obstacle_specs()
    check_float32_shapes(s, specs, src)
    check_targets(s, specs, src)
    table = place_robots(s, specs, src)
    check_start_overlaps(s, table, specs, src)
    estimates.check_memory(s, src, table, estimates.steps_of(s.world.duration, s.world.dt))
    return table
