"""The scenario schema (pydantic models, SPEC section 6), and pydantic's errors as ScenarioErrors."""
from __future__ import annotations

import dataclasses
import difflib
import types
import typing
from typing import Annotated, Any, ClassVar, Mapping, Optional

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, PrivateAttr, ValidationError, field_validator, model_serializer, model_validator

from . import geometry
from .errors import ScenarioError, fail, type_word
from .fields import (
    Bool,
    ControllerValue,
    Extent,
    Name,
    Point,
    Size,
    Text,
    check_version,
    integer,
    length,
    number,
    pair_checker,
)
from .limits import INT32_MAX, INT32_MIN, MAX_STEPS, MAX_THREADS, SCHEMA_VERSION
from .robot_models import KINEMATICS_KEYS, Actuation, Distance, GroupActuation, GroupSensing, Kinematics, Sensing, TurnRate


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class _OneOf(_Model):
    """A mapping holding exactly one of the optional fields named in ``KINDS``."""

    KINDS: ClassVar[tuple[str, ...]] = ()
    WHAT: ClassVar[str] = ""

    @model_validator(mode="after")
    def _exactly_one(self):
        given = [k for k in self.KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            got = ", ".join(given) if given else "none"
            raise fail(f"{self.WHAT} needs exactly one of {', '.join(self.KINDS)} (got {got})")
        return self

    @model_serializer(mode="wrap")
    def _dump_chosen(self, handler) -> dict:
        # Serialise only the alternative that was chosen, not the others as nulls.
        return {k: v for k, v in handler(self).items() if not (k in self.KINDS and v is None)}

    @property
    def kind(self) -> str:
        """The name of the alternative that was given."""
        return next(k for k in self.KINDS if getattr(self, k) is not None)


class World(_Model):
    # dt > 0 here as well as in the engine: the loader divides by it (steps, budgets) before,
    # and without, any engine. threads and record_every keep the scenario format's own ranges,
    # narrower than the engine's (0 threads means all cores there, 0 no recording).
    dt: Annotated[float, number(gt=0)] = 0.03
    duration: Annotated[float, number(gt=0)] = 120.0
    seed: Annotated[int, integer(ge=0)] = 0
    threads: Optional[Annotated[int, integer(ge=1, le=MAX_THREADS)]] = None
    record_every: Annotated[int, integer(ge=1, le=MAX_STEPS)] = 1
    line_of_sight: Bool = True
    max_record_bytes: Annotated[int, integer(gt=0)] = 4 * 2**30
    max_memory_bytes: Optional[Annotated[int, integer(gt=0)]] = None  # None: this machine's memory


class RobotDefaults(_Model):
    # Finite numbers here; their ranges are the engine's (World::addRobot), asked by the loader.
    radius: Annotated[float, number()] = 0.25
    max_speed: Annotated[float, number()] = 2.0
    vision_radius: Annotated[float, number()] = 4.0
    rays: Annotated[int, integer(ge=INT32_MIN, le=INT32_MAX)] = 32  # the engine takes an int
    kinematics: Kinematics = "holonomic"  # or unicycle (docs/robot-models.md)
    max_angular_speed: TurnRate = 6.0  # unicycle turn-rate limit, rad/s
    wheel_base: Distance = 0.0  # unicycle wheel separation, m (> 0: each wheel within max_speed)
    lookahead: Distance = 0.0  # unicycle: the steered point this far ahead of the centre, m (0: the radius)


class Grid(_Model):
    center: Point
    spacing: Annotated[float, length(gt=0)]
    columns: Annotated[int, integer(ge=1)]


_PositiveLength = Annotated[float, length(gt=0)]


class RandomStart(_Model):
    center: Point
    size: Annotated[tuple[_PositiveLength, _PositiveLength], BeforeValidator(pair_checker("a size [width, height]"))]
    min_separation: Annotated[float, length(ge=0)]


class Start(_OneOf):
    KINDS: ClassVar[tuple[str, ...]] = ("grid", "positions", "random")
    WHAT: ClassVar[str] = "start"

    grid: Optional[Grid] = None
    positions: Optional[list[Point]] = None
    random: Optional[RandomStart] = None
    jitter: Annotated[float, length(ge=0)] = 0.0


ROBOT_KEYS = ("radius", "max_speed", "vision_radius", "rays") + tuple(KINEMATICS_KEYS)


class Group(_Model):
    name: Name
    count: Annotated[int, integer(ge=1)]
    target: Point
    goal_radius: Annotated[float, number()] = 2.0  # its range: the engine's, as for the robot keys
    start: Start
    # Per-group overrides of the robot defaults. parse_scenario fills every one in from robot:,
    # so a checked Scenario's groups never hold None there (what the type checker is told).
    if typing.TYPE_CHECKING:
        radius: float
        max_speed: float
        vision_radius: float
        rays: int
        kinematics: str
        max_angular_speed: float
        wheel_base: float
        lookahead: float
        sensing: GroupSensing
        actuation: GroupActuation
    else:
        radius: Optional[Annotated[float, number()]] = None
        max_speed: Optional[Annotated[float, number()]] = None
        vision_radius: Optional[Annotated[float, number()]] = None
        rays: Optional[Annotated[int, integer(ge=INT32_MIN, le=INT32_MAX)]] = None
        kinematics: Optional[Kinematics] = None
        max_angular_speed: Optional[TurnRate] = None
        wheel_base: Optional[Distance] = None
        lookahead: Optional[Distance] = None
        # Per-group sensor and actuation models, key by key over the top-level sections.
        sensing: Optional[GroupSensing] = None
        actuation: Optional[GroupActuation] = None


# The obstacle shapes' types here (finite points, lists, finite lengths); their geometry (a radius of
# at least 5 mm, 3 to 8 points of a convex polygon, a wall's points 5 mm apart, a box side or a wall
# thickness of at least 1 cm, each as Box2D stores it in float32) is the engine's, asked by the loader
# before any other check reads the shapes (engine_check.check_settings).
class Circle(_Model):
    center: Point
    radius: Annotated[float, length()]


class Box(_Model):
    center: Point
    size: Size
    angle: Annotated[float, number()] = 0.0


class Polygon(_Model):
    points: list[Point]


class Wall(_Model):
    points: list[Point]
    thickness: Extent = 0.2


OBSTACLE_KINDS = ("circle", "box", "polygon", "wall")
#: The narrowest door a flow is measured through, m (a door line is its clear opening).
MIN_DOOR_WIDTH = 0.01


def _two_points(value):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise fail(f"expected the door's two ends [[x0, y0], [x1, y1]], got {type_word(value)}"
                   + (f" of {len(value)}" if isinstance(value, (list, tuple)) else ""))
    return value


class Door(_Model):
    """A line across a door (its clear opening, jamb to jamb): metrics.json counts the robots
    that cross it and their flow (docs/outputs.md, "Door flow")."""

    name: Name
    line: Annotated[tuple[Point, Point], BeforeValidator(_two_points)]

    @field_validator("line")
    @classmethod
    def _has_width(cls, line):
        (x0, y0), (x1, y1) = line
        if not np.hypot(x1 - x0, y1 - y0) >= MIN_DOOR_WIDTH:
            raise fail(f"the door's two ends must be at least {MIN_DOOR_WIDTH:g} m apart (got {line[0]} and {line[1]})")
        return line

    @property
    def width(self) -> float:
        (x0, y0), (x1, y1) = self.line
        return float(np.hypot(x1 - x0, y1 - y0))


class Obstacle(_OneOf):
    KINDS: ClassVar[tuple[str, ...]] = OBSTACLE_KINDS
    WHAT: ClassVar[str] = "an obstacle"

    circle: Optional[Circle] = None
    box: Optional[Box] = None
    polygon: Optional[Polygon] = None
    wall: Optional[Wall] = None

    @property
    def shape(self) -> Any:  # Circle | Box | Polygon | Wall, as ``kind`` says
        return getattr(self, self.kind)


@dataclasses.dataclass(frozen=True, eq=False)
class RobotTable:
    """Per-robot start data as numpy arrays, robots ordered group by group."""

    position: np.ndarray  # (N, 2) float64
    radius: np.ndarray  # (N,) float64
    max_speed: np.ndarray  # (N,) float64
    vision_radius: np.ndarray  # (N,) float64
    rays: np.ndarray  # (N,) int64
    group: np.ndarray  # (N,) int64: index into Scenario.groups
    target: np.ndarray  # (N, 2) float64: the robot's group target
    goal_radius: np.ndarray  # (N,) float64

    def __len__(self) -> int:
        return len(self.radius)

    def copy(self) -> RobotTable:
        return RobotTable(**{f.name: getattr(self, f.name).copy() for f in dataclasses.fields(self)})


class Scenario(_Model):
    """A validated scenario (treat as immutable). Build it with ``load_scenario``."""

    name: Name
    description: Optional[Text] = None
    version: Annotated[int, BeforeValidator(check_version)] = SCHEMA_VERSION
    world: World = World()
    robot: RobotDefaults = RobotDefaults()
    groups: list[Group]
    obstacles: list[Obstacle] = []
    doors: list[Door] = []
    controller: dict[Text, ControllerValue] = Field(default_factory=dict)
    sensing: Sensing = Sensing()
    actuation: Actuation = Actuation()

    _source: str = PrivateAttr(default="<dict>")
    _table: Optional[RobotTable] = PrivateAttr(default=None)
    # The mean number of robots in sight of each at the start, sampled with _table (estimates);
    # None until asked for when the loader's memory check did not need it.
    _start_neighbours: Optional[float] = PrivateAttr(default=None)
    # The document as it was checked (overrides applied, robot defaults not yet filled into the
    # groups): model_copy(update=...) changes it and checks it again.
    _doc: Optional[dict] = PrivateAttr(default=None)
    # What the obstacles and the groups give alone, worked out once per scenario (a sweep's seeds
    # share them): obstacle_specs(), and robot_models' per-group values. Assigned, never changed
    # in place (a copy shares them); _replaced drops them when what they come from is replaced.
    _obstacle_specs: Optional[tuple] = PrivateAttr(default=None)
    _group_models: Optional[dict] = PrivateAttr(default=None)

    @field_validator("groups")
    @classmethod
    def _some_groups(cls, groups):
        if not groups:
            raise fail("needs at least one group of robots")
        return groups

    @field_validator("doors")
    @classmethod
    def _door_names_differ(cls, doors: list[Door]) -> list[Door]:
        seen: set[str] = set()
        for door in doors:
            if door.name in seen:
                raise fail(f"two doors are named {door.name!r}: each door's name must be its own")
            seen.add(door.name)
        return doors

    @property
    def source(self) -> str:
        """Where the scenario came from (a file path, or ``"<dict>"``)."""
        return self._source

    def robot_table(self) -> RobotTable:
        """Start positions and per-robot parameters (a fresh copy on every call)."""
        if self._table is None:
            raise RuntimeError("this Scenario was not checked: build it with load_scenario or parse_scenario")
        return self._table.copy()

    def obstacle_specs(self) -> list[dict]:
        """Obstacles in the engine's normalised form, with ``index`` = position in the file.

        Boxes become 4-corner polygons and all polygons are counter-clockwise. Each call returns
        new dicts (worked out once, copied).
        """
        if self._obstacle_specs is None:
            self._obstacle_specs = tuple(self._normalised_obstacles())
        return [{**spec, "points": list(spec["points"])} if "points" in spec else dict(spec) for spec in self._obstacle_specs]

    def _normalised_obstacles(self) -> list[dict]:
        specs = []
        for index, obstacle in enumerate(self.obstacles):
            shape = obstacle.shape
            if obstacle.kind == "circle":
                spec = {"kind": "circle", "center": tuple(shape.center), "radius": shape.radius}
            elif obstacle.kind == "wall":
                spec = {"kind": "wall", "points": [tuple(p) for p in shape.points], "thickness": shape.thickness}
            else:
                corners = (
                    geometry.box_corners(shape.center, shape.size, shape.angle)
                    if obstacle.kind == "box"
                    else geometry.make_ccw(shape.points)
                )
                spec = {"kind": "polygon", "points": [(float(x), float(y)) for x, y in corners]}
            spec["index"] = index
            specs.append(spec)
        return specs

    def to_dict(self) -> dict:
        """The fully-defaulted document (JSON-serialisable); ``parse_scenario`` reads it back."""
        return self.model_dump(mode="json")

    def model_copy(self, *, update: Optional[Mapping[str, Any]] = None, deep: bool = False) -> Scenario:
        """A copy. With ``update`` (top-level keys and their new values, as in pydantic) the changed
        document is checked and laid out again as a loaded file is, so that ``run()`` sees every
        change (the robots' start, a new ``robot:`` default in every group that did not set its own)
        and a bad value is a ``ScenarioError`` naming the key. Pydantic's own copy checks nothing
        and would keep the old robot layout."""
        if not update:
            return super().model_copy(deep=deep)
        return self.checked_copy(update, "model_copy(update=...)")

    def checked_copy(self, update: Mapping[str, Any], why: str) -> Scenario:
        """This scenario with top-level keys replaced, checked like a loaded file; a problem in a
        replaced key says ``why`` it was replaced."""
        from .loading import parse_scenario  # the loader imports this module

        if not isinstance(update, Mapping):
            raise TypeError(f"Scenario.{why.split('(')[0]}: update must be a mapping of top-level keys, "
                            f"got {type(update).__name__}")
        doc = dict(self._doc) if self._doc is not None else self.to_dict()
        for key, value in update.items():
            doc[key] = _plain(value)
        try:
            return parse_scenario(doc, source=self.source)
        except ScenarioError as exc:
            if exc.path and exc.path[0] in update:
                raise ScenarioError(exc.source, exc.path, f"{exc.reason} (set by {why})", exc.also) from None
            raise

    def _replaced(self, **update: Any) -> Scenario:
        """Pydantic's unchecked copy, for the loader's own normalising steps."""
        copy = super().model_copy(update=update)
        if "obstacles" in update:
            copy._obstacle_specs = None
        if update.keys() - {"world", "obstacles", "name", "description"}:  # groups, robot, sensing, ...
            copy._group_models = None
        return copy

    def __eq__(self, other: object) -> bool:
        # Equal when they describe the same scenario (the source and caches do not count).
        return isinstance(other, Scenario) and self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]  # mutable-looking dict fields; never used as keys



def _plain(value: Any) -> Any:
    """Models (a World, a Group, ...) as the documents they were read from, for a new check."""
    if isinstance(value, BaseModel):
        return value.model_dump(mode="json")
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


# --- pydantic errors -> ScenarioError ---------------------------------------------------


def _model_at(root: type, loc: tuple) -> type[BaseModel] | None:
    """The model class that validates the mapping at ``loc``, if any."""
    t: Any = root
    for key in loc:
        t = _unwrap(t)
        if isinstance(key, int) and typing.get_origin(t) is list:
            t = typing.get_args(t)[0]
        elif isinstance(key, str) and _is_model(t) and key in t.model_fields:
            t = t.model_fields[key].annotation
        else:
            return None
    t = _unwrap(t)
    return t if isinstance(t, type) and issubclass(t, BaseModel) else None


_UNION_TYPES = (typing.Union, getattr(types, "UnionType", typing.Union))  # X | Y exists from 3.10


def _is_model(t: Any) -> typing.TypeGuard[type[BaseModel]]:
    return isinstance(t, type) and issubclass(t, BaseModel)


def _unwrap(t: Any) -> Any:
    while True:
        origin = typing.get_origin(t)
        if origin is Annotated:
            t = typing.get_args(t)[0]
        elif origin in _UNION_TYPES:
            t = next(a for a in typing.get_args(t) if a is not type(None))
        else:
            return t


def _reason(error: Mapping[str, Any]) -> str:
    kind, value, loc = error["type"], error.get("input"), error["loc"]
    if kind == "swarmnav":
        return error["ctx"]["reason"]
    if kind == "extra_forbidden":
        model = _model_at(Scenario, loc[:-1])
        allowed = list(model.model_fields) if model else []
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=3)
        hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""
        listing = f"; allowed here: {', '.join(allowed)}" if allowed else ""
        return f"unknown key {str(loc[-1])!r}{hint}{listing}"
    if kind == "missing":
        return "required key is missing"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"expected a mapping (key: value), got {type_word(value)}"
    if kind in ("list_type", "tuple_type"):
        return f"expected a list, got {type_word(value)}"
    return error["msg"]


def from_pydantic(exc: ValidationError, source: str, overridden: list) -> ScenarioError:
    problems = []
    # A misspelt key also makes the right one "missing": report the unknown key first.
    errors = sorted(exc.errors(include_url=False), key=lambda e: e["type"] != "extra_forbidden")
    for error in errors:
        # Drop pydantic's internal markers (e.g. '[key]' for a bad dict key) from paths.
        path = tuple(k for k in error["loc"] if k != "[key]")
        problems.append((path, _reason(error)))
    (path, reason), also = problems[0], tuple(problems[1:6])
    return blame_override(ScenarioError(source, path, reason, also), overridden)


def blame_override(exc: ScenarioError, overridden: list) -> ScenarioError:
    """Say which override put the bad value there, when one did."""
    for path, text in reversed(overridden):
        if exc.path[: len(path)] == path:
            return ScenarioError(exc.source, exc.path, f"{exc.reason} (set by override {text!r})", exc.also)
    return exc
