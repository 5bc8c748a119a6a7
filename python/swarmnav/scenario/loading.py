"""Entry points: read a scenario file or document, apply overrides, validate, and place the robots."""
from __future__ import annotations

import os

import yaml
from pydantic import ValidationError

from . import estimates
from .checks import check_groups, check_targets, check_time
from .controller import checked_controller
from .engine_check import check_settings, check_starts
from .errors import ScenarioError, type_word
from .limits import INT_LIMIT
from .overrides import apply_parsed, parse_overrides
from .placement import Layout, layout, place_robots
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
    return prepare_scenario(doc, source, overrides).place()


class PreparedScenario:
    """A scenario document validated and checked in everything that does not depend on the
    seed (the schema, the controller's parameter table, the groups, the time step, the obstacle
    and float32 shape checks, the targets), its robots not yet placed. ``place(seed)`` places
    them: a sweep's runs that differ only in their seed repeat just that part.

    ``prepare_scenario(doc, src, ov).place(seed)`` is ``parse_scenario(doc, src, ov + [f"world.seed={seed}"])``
    for a valid seed, including every error it raises.
    """

    def __init__(self, scenario: Scenario, source: str, overridden: list):
        self._scenario, self._source, self._overridden = scenario, source, overridden
        self._layout: Layout | None = None  # the placement's seed-independent part, on first place()

    def place(self, seed: int | None = None, *, check_starts: bool = True) -> Scenario:
        """The checked Scenario with its robots placed (with ``world.seed = seed`` when given).

        ``check_starts=False`` leaves the start overlaps to the engine world built next from the
        scenario (``build_world`` makes the engine's same check): for a caller that builds it at
        once and, when anything fails, parses the document for parse_scenario's own error (which
        may be another: the start check comes before the memory estimate's)."""
        scenario = self._scenario
        overridden = self._overridden
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= INT_LIMIT:
                raise ValueError(f"seed must be an integer in [0, {INT_LIMIT}], got {seed!r}")
            # What the override world.seed=SEED does to the document, and to the model.
            doc = dict(scenario._doc or {})
            doc["world"] = {**(doc.get("world") or {}), "seed": seed}
            scenario = scenario._replaced(world=scenario.world.model_copy(update={"seed": seed}))
            scenario._doc = doc
            overridden = overridden + [(("world", "seed"), f"world.seed={seed}")]
        else:
            scenario = scenario._replaced()
        try:
            scenario._source = self._source
            if self._layout is None:
                self._layout = layout(scenario)
            scenario._table, scenario._start_neighbours = _place_and_check(scenario, self._layout, check_starts)
        except ScenarioError as exc:
            raise blame_override(exc, overridden) from None
        return scenario


def prepare_scenario(doc: dict, source: str = "<dict>", overrides=()) -> PreparedScenario:
    """Everything of ``parse_scenario`` that does not depend on the seed (see PreparedScenario)."""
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
        _check(scenario)
    except ScenarioError as exc:
        raise blame_override(exc, overridden) from None
    return PreparedScenario(scenario, source, overridden)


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




def _check(s: Scenario) -> None:
    """Everything one model cannot check alone that does not depend on the seed."""
    src = s.source
    check_groups(s, src)
    estimates.check_robot_count(s, src)  # before a single robot is placed
    check_settings(s)  # the engine's own checks: robot settings against dt, obstacles in float32
    check_time(s, src)
    check_targets(s, s.obstacle_specs(), src)


def _place_and_check(s: Scenario, laid: Layout, starts: bool = True) -> tuple[RobotTable, float | None]:
    """The seed's part: place the robots, check their starts (unless ``starts`` is False) and the
    run's memory; returns the robot table and the mean number of robots each has in sight at the
    start (the memory estimate's sample; None when the check did not need it)."""
    src = s.source
    table = place_robots(s, s.obstacle_specs(), src, laid)
    if starts:
        check_starts(s, table)  # the engine's start-overlap check (World.check_start), nothing stepped
    return table, estimates.check_start_memory(s, src, table, estimates.steps_of(s.world.duration, s.world.dt))
