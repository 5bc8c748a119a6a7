"""Scenario files: load, validate strictly, and lay out the robots.

A scenario is a YAML document (schema version 1, SPEC section 6). ``load_scenario``
reads it with PyYAML's safe loader (duplicate keys are rejected), applies ``--set``
style overrides, validates it with pydantic models and cross-field checks, and places
the robots. Every problem becomes a ``ScenarioError`` naming the file, the key path and
the reason, e.g. ``scenarios/x.yaml: groups[0].start.grid.spacing: must be > 0 (got -1)``.

Randomness: group ``g`` draws from ``numpy.random.default_rng(SeedSequence([seed, g, s]))``
with stream ``s = 0`` for ``random`` start placement and ``s = 1`` for ``jitter``, so a
seed fixes every start position, and turning jitter on does not move the random draws.

Layout choices the spec leaves open (documented here, tested in test_scenario.py):

- ``grid``: robot ``k`` sits in row ``k // columns`` (rows stacked along +y from the lowest)
  and column ``k % columns`` (along +x). The block is ``min(columns, count)`` robots wide
  and centred on ``center``; a partly filled last row stays left-aligned in it.
- ``random``: candidates are drawn uniformly in the rectangle in batches; one is kept
  when it is clear of obstacles (by its radius), of earlier groups' robots (by the sum of
  radii), and of this group's robots (by ``min_separation``, which must be at least
  twice the radius). After ``10000 * count`` candidates the placement fails.
- Overlap tolerance: shapes closer than 1e-9 m count as touching, not overlapping, so a
  grid spaced exactly ``2 * radius`` is accepted despite rounding (the engine's start check,
  which the loader asks, allows the same).
- The trajectory estimate counts ``floor(duration / dt)`` steps (up to 1e-9 relative
  rounding), ``steps // record_every + 1`` frames, and the engine's bytes per robot and frame
  (32 for position and velocity; ``_core.recording_frame_bytes``).
"""

from __future__ import annotations

from . import geometry, traps
from .controller import DEFAULT_KIND, PYTHON_KIND, controller_kinds
from .errors import ScenarioError, format_path
from .limits import (
    COORDINATE_LIMIT,
    INT_LIMIT,
    MAX_STEPS,
    MAX_THREADS,
    OVERLAP_TOLERANCE,
    SCHEMA_VERSION,
)
from .loading import PreparedScenario, load_scenario, parse_scenario, prepare_scenario
from .overrides import apply_overrides
from .schema import OBSTACLE_KINDS, ROBOT_KEYS, RobotTable, Scenario
from .strict_yaml import StrictLoader, yaml_error_reason

__all__ = [
    "COORDINATE_LIMIT",
    "DEFAULT_KIND",
    "INT_LIMIT",
    "MAX_STEPS",
    "MAX_THREADS",
    "OBSTACLE_KINDS",
    "OVERLAP_TOLERANCE",
    "PYTHON_KIND",
    "ROBOT_KEYS",
    "SCHEMA_VERSION",
    "RobotTable",
    "Scenario",
    "ScenarioError",
    "StrictLoader",
    "apply_overrides",
    "controller_kinds",
    "format_path",
    "geometry",
    "traps",
    "load_scenario",
    "parse_scenario",
    "prepare_scenario",
    "PreparedScenario",
    "yaml_error_reason",
]
