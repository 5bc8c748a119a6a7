"""The ``sensing:`` and ``actuation:`` sections and the robots' kinematics keys.

Each section may stand at the top level (every robot) and in a group (that group's robots, key by
key over the top level); the kinematics keys sit in ``robot:`` and in each group. Every default
is off: a scenario without them runs exactly as before. The engine applies them in its sensing
stage's sensor-model seam and in its commit, never in a controller (docs/robot-models.md).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Optional

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict

from .errors import ScenarioError, fail, type_word
from .fields import Bool, integer, length, number

if TYPE_CHECKING:
    from .schema import Scenario

#: Longest latency the engine keeps a history for, in steps.
MAX_LATENCY_STEPS = 10_000
KINEMATICS = ("holonomic", "unicycle")


def _check_kinematics(value: Any) -> str:
    if value not in KINEMATICS:
        shown = repr(value) if isinstance(value, str) else type_word(value)
        raise fail(f"must be one of {', '.join(KINEMATICS)} (got {shown})")
    return str(value)


Probability = Annotated[float, number(ge=0, le=1)]
Sigma = Annotated[float, number(ge=0, le=1e6)]
Latency = Annotated[int, integer(ge=0, le=MAX_LATENCY_STEPS)]
FieldOfView = Annotated[float, number(gt=0, le=360)]
TurnRate = Annotated[float, number(gt=0, le=1e6)]
Distance = Annotated[float, length(ge=0)]
Kinematics = Annotated[str, BeforeValidator(_check_kinematics)]

_CONFIG = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Sensing(BaseModel):
    """``sensing:``: what a robot perceives differs from the truth (docs/robot-models.md)."""

    model_config = _CONFIG
    ray_noise: Sigma = 0.0  # range σ of each ray, m
    ray_noise_relative: Sigma = 0.0  # range σ per metre of range (with ray_noise in quadrature)
    ray_dropout: Probability = 0.0  # a ray's hit reads as no hit
    ray_spurious: Probability = 0.0  # a ray reads a spurious short hit, uniform in [0, range)
    neighbour_position_noise: Sigma = 0.0  # σ per axis of a neighbour's seen offset, m
    neighbour_velocity_noise: Sigma = 0.0  # σ per axis of its seen relative velocity, m/s
    neighbour_miss: Probability = 0.0  # a visible neighbour is not seen in a step
    latency_steps: Latency = 0  # neighbours are seen where they were this many steps ago
    field_of_view: FieldOfView = 360.0  # neighbours seen within ± half this of the heading, degrees
    self_position_noise: Sigma = 0.0  # σ per axis of its belief of its own position, m
    self_velocity_noise: Sigma = 0.0  # σ per axis of its belief of its own velocity, m/s
    odometry_drift: Sigma = 0.0  # random-walk σ of its position belief, m/√s
    rays_hit_robots: Bool = False  # the ray ring also sees other robots' bodies


class Actuation(BaseModel):
    """``actuation:``: how a robot's velocity follows the controller's force."""

    model_config = _CONFIG
    velocity_noise: Sigma = 0.0  # σ per axis added to the velocity each step, m/s
    max_acceleration: Sigma = 0.0  # limit of the velocity change per second, m/s² (0: none)
    lag: Sigma = 0.0  # first-order lag time constant, s (0: none)


class GroupSensing(BaseModel):
    """A group's ``sensing:``: the keys it gives override the top level's; parse_scenario fills the rest."""

    model_config = _CONFIG
    ray_noise: Optional[Sigma] = None
    ray_noise_relative: Optional[Sigma] = None
    ray_dropout: Optional[Probability] = None
    ray_spurious: Optional[Probability] = None
    neighbour_position_noise: Optional[Sigma] = None
    neighbour_velocity_noise: Optional[Sigma] = None
    neighbour_miss: Optional[Probability] = None
    latency_steps: Optional[Latency] = None
    field_of_view: Optional[FieldOfView] = None
    self_position_noise: Optional[Sigma] = None
    self_velocity_noise: Optional[Sigma] = None
    odometry_drift: Optional[Sigma] = None
    rays_hit_robots: Optional[Bool] = None


class GroupActuation(BaseModel):
    """A group's ``actuation:``, key by key over the top level's."""

    model_config = _CONFIG
    velocity_noise: Optional[Sigma] = None
    max_acceleration: Optional[Sigma] = None
    lag: Optional[Sigma] = None


#: The kinematics keys of ``robot:`` (and of each group) with their defaults.
KINEMATICS_KEYS: dict[str, Any] = {"kinematics": "holonomic", "max_angular_speed": 6.0, "wheel_base": 0.0, "lookahead": 0.0}


def merged_section(top: BaseModel, group: Optional[BaseModel], cls: type[BaseModel]) -> BaseModel:
    """A group's section in full: its own keys over the top-level ones."""
    mine = {k: v for k, v in group.model_dump().items() if v is not None} if group is not None else {}
    return cls(**(top.model_dump() | mine))


def robot_models(s: Scenario, group_of: Optional[np.ndarray] = None) -> dict[str, np.ndarray]:
    """The engine's per-robot model values (``sensing.*``, ``actuation.*``, kinematics), only those
    that some robot sets away from the default: a scenario without models passes nothing.
    ``group_of``: each robot's group (default: the scenario's robot table)."""
    if group_of is None:
        group_of = s.robot_table().group
    per_group = s._group_models
    if per_group is None:  # the groups' part, once per scenario (the seeds of a sweep share it)
        per_group = s._group_models = group_models(s)
    return {name: values[group_of] for name, values in per_group.items()}


def group_models(s: Scenario) -> dict[str, np.ndarray]:
    """robot_models' values per group (index g: group g), only those some group sets away from the default."""
    columns: dict[str, np.ndarray] = {}

    def add(name: str, per_group: list[float], default: float) -> None:
        if any(v != default for v in per_group):
            columns[name] = np.asarray(per_group, dtype=np.float64)

    for section, model in (("sensing", Sensing), ("actuation", Actuation)):
        for key, field in model.model_fields.items():
            add(f"{section}.{key}", [float(getattr(getattr(g, section), key)) for g in s.groups], float(field.default))
    add("kinematics", [float(KINEMATICS.index(g.kinematics)) for g in s.groups], 0.0)
    for key in ("max_angular_speed", "wheel_base", "lookahead"):
        add(key, [float(getattr(g, key)) for g in s.groups], float(KINEMATICS_KEYS[key]))
    return columns


def check_latency(s: Scenario, src: str, steps: int) -> None:
    """A latency as long as the run itself would show a robot nothing but the start: refuse it."""
    for g, group in enumerate(s.groups):
        k = group.sensing.latency_steps or 0
        if k >= steps:
            top = k == s.sensing.latency_steps
            path: tuple = ("sensing", "latency_steps") if top else ("groups", g, "sensing", "latency_steps")
            raise ScenarioError(src, path, f"{k} steps is not shorter than the run ({steps} steps of {s.world.dt:g} s)")
