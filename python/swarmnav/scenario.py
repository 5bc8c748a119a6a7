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
  grid spaced exactly ``2 * radius`` is accepted despite rounding.
- The trajectory estimate counts ``floor(duration / dt)`` steps (up to 1e-9 relative
  rounding), ``steps // record_every + 1`` frames, and 32 bytes per robot and frame.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import math
import os
import re
import types
import typing
from typing import Annotated, Any, ClassVar, Optional

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)
from pydantic_core import PydanticCustomError

from swarmnav import geometry

__all__ = [
    "RobotTable",
    "Scenario",
    "ScenarioError",
    "apply_overrides",
    "load_scenario",
    "parse_scenario",
]

SCHEMA_VERSION = 1
#: Coordinates beyond this (m) are rejected: the engine's Box2D works in float32.
COORDINATE_LIMIT = 1.0e6
#: C++ takes integers as 64-bit at most.
INT_LIMIT = 2**63 - 1
#: The engine counts steps in a 32-bit int.
MAX_STEPS = 2**31 - 1
#: The engine's thread pool takes at most this many threads.
MAX_THREADS = 1024
#: Shapes closer than this (m) touch rather than overlap (absorbs rounding in layouts).
OVERLAP_TOLERANCE = 1e-9
#: Bytes per robot per recorded frame: position and velocity, 2 x float64 each.
BYTES_PER_ROBOT_FRAME = 2 * 8 * 2
#: ``controller.kind`` picks the controller; every other controller key is a parameter.
CONTROLLER_KINDS = ("paper", "potential_field", "target_only")


# --- errors ----------------------------------------------------------------------------


def format_path(path: tuple) -> str:
    """``('groups', 0, 'start')`` -> ``'groups[0].start'``."""
    out = ""
    for key in path:
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else str(key))
    return out


class ScenarioError(ValueError):
    """A scenario that cannot run: ``"<source>: <key.path>: <reason>"``.

    ``also`` holds further ``(path, reason)`` problems found in the same pass; they are
    listed on extra lines of the message.
    """

    def __init__(self, source: str, path: tuple, reason: str, also: tuple = ()):
        self.source, self.path, self.reason, self.also = str(source), tuple(path), reason, tuple(also)
        where = f"{format_path(self.path)}: " if self.path else ""
        lines = [f"{self.source}: {where}{reason}"]
        lines += [f"  also {format_path(p)}: {r}" for p, r in self.also]
        super().__init__("\n".join(lines))

    def __reduce__(self):  # keep it picklable (runs cross process boundaries)
        return (type(self), (self.source, self.path, self.reason, self.also))


def _fail(reason: str) -> PydanticCustomError:
    # The reason travels in the context, so braces in it are never format fields.
    return PydanticCustomError("swarmnav", "{reason}", {"reason": reason})


# --- strict scalar types ---------------------------------------------------------------


def _show(value: Any) -> str:
    """A value as the user wrote it in YAML, for messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
    if value is None:
        return "null"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _type_word(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {_show(value)} (YAML reads yes/no/on/off/true/false as booleans)"
    if isinstance(value, (int, float)):
        return f"the number {_show(value)}"
    if isinstance(value, str):
        return f"the text {_show(value)}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return type(value).__name__


_NUMBER_TEXT = re.compile(r"[-+]?(\d[\d_]*\.?[\d_]*|\.\d[\d_]*)([eE][-+]?\d+)?")


def _looks_numeric(text: str) -> bool:
    return bool(_NUMBER_TEXT.fullmatch(text.strip()))


def _yaml_spellings(text: str) -> str:
    """How to write the number in ``text`` so that YAML 1.1 reads a number: '1.0e+3 or 1000'."""
    value = float(text.replace("_", ""))
    mantissa, exponent = f"{value:e}".split("e")
    mantissa = mantissa.rstrip("0")
    forms = [f"{mantissa}{'0' if mantissa.endswith('.') else ''}e{int(exponent):+d}"]
    plain = repr(value)
    if "e" not in plain:
        forms.append(plain.removesuffix(".0"))
    return " or ".join(forms)


def _not_a_number(value: Any) -> PydanticCustomError:
    if isinstance(value, str) and _looks_numeric(value):
        if "e" in value.lower():
            # YAML 1.1 wants a dot and a signed exponent: 1e3 and 1.0e3 load as text.
            return _fail(
                f"expected a number, got the text {_show(value)}: YAML 1.1 reads an exponent without "
                f"a dot and a sign as text; write {_yaml_spellings(value)}"
            )
        return _fail(f"expected a number, got the text {_show(value)}: remove the quotes")
    return _fail(f"expected a number, got {_type_word(value)}")


def _bounds_reason(value, gt, ge, lt, le, hint: str) -> str | None:
    for ok, op, bound in (
        (gt is None or value > gt, ">", gt),
        (ge is None or value >= ge, ">=", ge),
        (lt is None or value < lt, "<", lt),
        (le is None or value <= le, "<=", le),
    ):
        if not ok:
            return f"must be {op} {bound:g} (got {_show(value)}){hint}"
    return None


def _float_validator(gt=None, ge=None, lt=None, le=None, hint=""):
    def check(value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _not_a_number(value)
        if not math.isfinite(value):
            raise _fail(f"must be a finite number (got {_show(value)})")
        reason = _bounds_reason(value, gt, ge, lt, le, hint)  # before float(): says "got -1"
        if reason:
            raise _fail(reason)
        return float(value)

    return check


def Num(*, gt=None, ge=None, lt=None, le=None, hint: str = "") -> Any:
    """A finite float; ints are accepted, bools and numeric-looking text are not."""
    return Annotated[float, BeforeValidator(_float_validator(gt, ge, lt, le, hint))]


def Int(*, gt=None, ge=None, lt=None, le=INT_LIMIT) -> Any:
    """An integer; bools and floats (even 4.0) are not."""

    def check(value):
        if isinstance(value, bool) or not isinstance(value, int):
            hint = f": write {int(value)}" if isinstance(value, float) and value.is_integer() else ""
            raise _fail(f"expected an integer, got {_type_word(value)}{hint}")
        reason = _bounds_reason(value, gt, ge, lt, le, "")
        if reason:
            raise _fail(reason)
        return value

    return Annotated[int, BeforeValidator(check)]


def _check_bool(value):
    if not isinstance(value, bool):
        raise _fail(f"expected true or false, got {_type_word(value)}")
    return value


def _check_str(value):
    if not isinstance(value, str):
        raise _fail(f"expected text, got {_type_word(value)}; put it in quotes if it is meant as text")
    return value


def _check_name(value):
    if not _check_str(value).strip():
        raise _fail("must not be empty")
    return value


def _check_version(value):
    if isinstance(value, bool) or value != SCHEMA_VERSION:
        raise _fail(f"unsupported schema version {_show(value)}: this swarmnav reads version {SCHEMA_VERSION}")
    return value


def _pair_checker(what: str):
    def check(value):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            shown = f"{len(value)} items" if isinstance(value, (list, tuple)) else _type_word(value)
            raise _fail(f"expected {what}, got {shown}")
        return value

    return check


Bool = Annotated[bool, BeforeValidator(_check_bool)]
Text = Annotated[str, BeforeValidator(_check_str)]
Name = Annotated[str, BeforeValidator(_check_name)]
_Coord = Num(ge=-COORDINATE_LIMIT, le=COORDINATE_LIMIT, hint=": coordinates must lie within ±1e6 m")
Point = Annotated[tuple[_Coord, _Coord], BeforeValidator(_pair_checker("a point [x, y]"))]
#: No length in a scenario (a size, a radius, a spacing) exceeds the world's ±1e6 m extent;
#: larger ones would only overflow the geometry checks.
MAX_LENGTH = 2 * COORDINATE_LIMIT


def Length(**bounds) -> Any:
    """A finite float within ``bounds`` and at most MAX_LENGTH."""
    # Before-validators run last to first: ``bounds`` sees the value as written ("got -1").
    return Annotated[
        float,
        BeforeValidator(_float_validator(le=MAX_LENGTH, hint=": lengths must fit in the world's ±1e6 m")),
        BeforeValidator(_float_validator(**bounds)),
    ]


_Extent = Length(ge=geometry.MIN_VERTEX_DISTANCE, hint=": Box2D cannot build shapes thinner than 5 mm")
Size = Annotated[tuple[_Extent, _Extent], BeforeValidator(_pair_checker("a size [width, height]"))]


def _check_controller_value(value):
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise _fail(f"must be a finite number (got {_show(value)})")
        return value
    if isinstance(value, str):
        if _looks_numeric(value):
            raise _not_a_number(value)
        return value
    raise _fail(f"expected a number, true/false or a name, got {_type_word(value)}")


ControllerValue = Annotated[Any, BeforeValidator(_check_controller_value)]


# --- the schema ------------------------------------------------------------------------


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
            raise _fail(f"{self.WHAT} needs exactly one of {', '.join(self.KINDS)} (got {got})")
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
    dt: Num(gt=0) = 0.03
    duration: Num(gt=0) = 120.0
    seed: Int(ge=0) = 0
    threads: Optional[Int(ge=1, le=MAX_THREADS)] = None
    record_every: Int(ge=1, le=MAX_STEPS) = 1
    line_of_sight: Bool = True
    max_record_bytes: Int(gt=0) = 4 * 2**30


class RobotDefaults(_Model):
    radius: Num(gt=0) = 0.25
    max_speed: Num(gt=0) = 2.0
    vision_radius: Num(gt=0) = 4.0
    rays: Int(ge=3, le=1024) = 32


class Grid(_Model):
    center: Point
    spacing: Length(gt=0)
    columns: Int(ge=1)


class RandomStart(_Model):
    center: Point
    size: Annotated[tuple[Length(gt=0), Length(gt=0)], BeforeValidator(_pair_checker("a size [width, height]"))]
    min_separation: Length(ge=0)


class Start(_OneOf):
    KINDS: ClassVar[tuple[str, ...]] = ("grid", "positions", "random")
    WHAT: ClassVar[str] = "start"

    grid: Optional[Grid] = None
    positions: Optional[list[Point]] = None
    random: Optional[RandomStart] = None
    jitter: Length(ge=0) = 0.0


ROBOT_KEYS = ("radius", "max_speed", "vision_radius", "rays")


class Group(_Model):
    name: Name
    count: Int(ge=1)
    target: Point
    goal_radius: Num(gt=0) = 2.0
    start: Start
    # Per-group overrides of the robot defaults; parse_scenario fills them in.
    radius: Optional[Num(gt=0)] = None
    max_speed: Optional[Num(gt=0)] = None
    vision_radius: Optional[Num(gt=0)] = None
    rays: Optional[Int(ge=3, le=1024)] = None


class Circle(_Model):
    center: Point
    radius: Length(gt=0)


class Box(_Model):
    center: Point
    size: Size
    angle: Num() = 0.0


class Polygon(_Model):
    points: list[Point]

    @field_validator("points")
    @classmethod
    def _convex(cls, points):
        if not 3 <= len(points) <= 8:
            raise _fail(
                f"a polygon needs 3 to 8 points (got {len(points)}); Box2D allows at most 8, "
                "split larger shapes into several polygons"
            )
        problem = geometry.polygon_problem(points)
        if problem:
            raise _fail(problem)
        return points


class Wall(_Model):
    points: list[Point]
    thickness: _Extent = 0.2

    @field_validator("points")
    @classmethod
    def _polyline(cls, points):
        if len(points) < 2:
            raise _fail(f"a wall needs at least 2 points (got {len(points)})")
        for i in range(len(points) - 1):
            gap = math.dist(points[i], points[i + 1])
            if gap < geometry.MIN_VERTEX_DISTANCE:
                raise _fail(
                    f"points[{i}] and points[{i + 1}] are {gap:.4g} m apart; consecutive wall "
                    f"points must be at least {geometry.MIN_VERTEX_DISTANCE} m apart"
                )
        return points


OBSTACLE_KINDS = ("circle", "box", "polygon", "wall")


class Obstacle(_OneOf):
    KINDS: ClassVar[tuple[str, ...]] = OBSTACLE_KINDS
    WHAT: ClassVar[str] = "an obstacle"

    circle: Optional[Circle] = None
    box: Optional[Box] = None
    polygon: Optional[Polygon] = None
    wall: Optional[Wall] = None

    @property
    def shape(self) -> BaseModel:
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
    version: Annotated[int, BeforeValidator(_check_version)] = SCHEMA_VERSION
    world: World = World()
    robot: RobotDefaults = RobotDefaults()
    groups: list[Group]
    obstacles: list[Obstacle] = []
    controller: dict[Text, ControllerValue] = Field(default_factory=dict)

    _source: str = PrivateAttr(default="<dict>")
    _table: Optional[RobotTable] = PrivateAttr(default=None)

    @field_validator("groups")
    @classmethod
    def _some_groups(cls, groups):
        if not groups:
            raise _fail("needs at least one group of robots")
        return groups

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

        Boxes become 4-corner polygons and all polygons are counter-clockwise.
        """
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

    def __eq__(self, other: object) -> bool:
        # Equal when they describe the same scenario (the source and caches do not count).
        return isinstance(other, Scenario) and self.to_dict() == other.to_dict()

    __hash__ = None  # mutable-looking dict fields; never used as keys


# --- overrides -------------------------------------------------------------------------

_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*|\d+")
_PART = re.compile(r"^(?P<key>[^\[\]]+)?(?P<index>(\[\d+\])*)$")


def _parse_key_path(key_path: str) -> tuple | None:
    """``'groups[0].count'`` or ``'groups.0.count'`` -> ``('groups', 0, 'count')``."""
    path: list = []
    for part in key_path.split("."):
        m = _PART.match(part)
        if not part or not m or (m["key"] is None and not m["index"]):
            return None
        if m["key"] is not None:
            if not _KEY.fullmatch(m["key"]):
                return None
            path.append(int(m["key"]) if m["key"].isdigit() else m["key"])
        path += [int(i) for i in re.findall(r"\[(\d+)\]", m["index"])]
    return tuple(path) if path and isinstance(path[0], str) else None


def _parse_overrides(overrides, source: str) -> list[tuple[tuple, Any, str]]:
    """``(path, value, text)`` for each override; a lone string counts as one override."""
    if isinstance(overrides, str):
        overrides = [overrides]
    return [(*_split_override(o, source), o) for o in overrides]


def _split_override(override: Any, source: str) -> tuple[tuple, Any]:
    text = override if isinstance(override, str) else None
    key_path, sep, raw = (text or "").partition("=")
    path = _parse_key_path(key_path.strip()) if sep else None
    if path is None:
        raise ScenarioError(
            source,
            (),
            f"override {_show(override)} must look like KEY.PATH=VALUE, e.g. world.seed=4 or groups[0].count=5",
        )
    if not raw.strip():
        raise ScenarioError(source, path, f"override {_show(override)} gives no value after '='")
    try:
        value = yaml.load(raw, Loader=_StrictLoader)
    except yaml.YAMLError as exc:
        raise ScenarioError(source, path, f"override {_show(override)}: {_yaml_error_reason(exc)}") from None
    return path, value


def apply_overrides(doc: dict, overrides, source: str) -> dict:
    """A copy of ``doc`` with each ``"KEY.PATH=VALUE"`` set (VALUE read as YAML).

    Missing mappings on the way are created; list entries must exist. Validation is
    left to ``parse_scenario``.

    >>> apply_overrides({"world": {"dt": 0.03}}, ["world.seed=4", "controller.mode=signed"], "x")
    {'world': {'dt': 0.03, 'seed': 4}, 'controller': {'mode': 'signed'}}
    """
    return _apply_parsed(doc, _parse_overrides(overrides, source), source)


def _apply_parsed(doc: dict, parsed: list, source: str) -> dict:
    doc = copy.deepcopy(doc)
    for path, value, override in parsed:
        node: Any = doc
        for depth, key in enumerate(path):
            where = format_path(path[:depth]) or "the top level"
            last = depth == len(path) - 1
            if isinstance(node, list):
                if not isinstance(key, int) or not 0 <= key < len(node):
                    raise ScenarioError(
                        source,
                        path[: depth + 1],
                        f"override {_show(override)}: {where} is a list of {len(node)}, it has no entry {key!r}",
                    )
            elif isinstance(node, dict):
                key = str(key)
                if not last and key not in node:
                    node[key] = {}
            else:
                raise ScenarioError(
                    source,
                    path[:depth],
                    f"override {_show(override)}: {where} is {_type_word(node)}, not a mapping or list",
                )
            if last:
                node[key] = value
            else:
                node = node[key]
    return doc


# --- YAML ------------------------------------------------------------------------------


class _StrictLoader(yaml.SafeLoader):
    """``yaml.safe_load`` semantics, but a key given twice is an error, not a silent overwrite."""


def _construct_mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    seen: dict = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if isinstance(key, typing.Hashable) and key in seen:
            raise yaml.constructor.ConstructorError(
                f"while reading the mapping that starts at line {node.start_mark.line + 1}",
                node.start_mark,
                f"the key {key!r} is given twice (first at line {seen[key] + 1})",
                key_node.start_mark,
            )
        if isinstance(key, typing.Hashable):
            seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _yaml_error_reason(exc: yaml.YAMLError) -> str:
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML does not allow (NUL, ...)
        char = exc.character
        code = f"byte #x{char[0]:02x}" if isinstance(char, bytes) else f"character #x{char:04x}"
        return f"YAML syntax error at character {exc.position + 1}: unacceptable {code}: {exc.reason}"
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    reason = f"YAML syntax error{where}: {problem}" + (f" ({context})" if context else "")
    return " ".join(reason.split())  # one line, whatever PyYAML put in its message


# --- entry points ----------------------------------------------------------------------


def load_scenario(path, overrides=()) -> Scenario:
    """Read, validate and lay out the scenario file at ``path``.

    ``overrides`` are ``"KEY.PATH=VALUE"`` strings (VALUE read as YAML), applied before
    validation. Raises ``ScenarioError`` for any problem with the file.

    >>> s = load_scenario("scenarios/open-field.yaml", ["world.seed=4"])  # doctest: +SKIP
    >>> s.world.seed, len(s.robot_table())  # doctest: +SKIP
    (4, 9)
    """
    source = os.fspath(path)
    try:
        with open(source, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ScenarioError(source, (), f"cannot read the scenario file: {reason}") from None
    try:
        doc = yaml.load(text, Loader=_StrictLoader)
    except yaml.YAMLError as exc:
        raise ScenarioError(source, (), _yaml_error_reason(exc)) from None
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
        got = "an empty document" if doc is None else _type_word(doc)
        raise ScenarioError(source, (), f"the top level must be a mapping of keys (name:, groups:, ...), got {got}")
    parsed = _parse_overrides(overrides, source)
    doc = _apply_parsed(doc, parsed, source)
    overridden = [(path, text) for path, _, text in parsed]
    try:
        scenario = Scenario.model_validate(doc)
    except ValidationError as exc:
        raise _from_pydantic(exc, source, overridden) from None
    try:
        scenario = _resolve(scenario, source)
        scenario._source = source
        scenario._table = _check_and_place(scenario)
    except ScenarioError as exc:
        raise _blame_override(exc, overridden) from None
    return scenario


def _resolve(scenario: Scenario, source: str) -> Scenario:
    """Fill each group's robot keys from the defaults; check and normalise the controller."""
    groups = [
        g.model_copy(update={k: getattr(scenario.robot, k) for k in ROBOT_KEYS if getattr(g, k) is None})
        for g in scenario.groups
    ]
    controller = _checked_controller(scenario.controller, source)
    return scenario.model_copy(update={"groups": groups, "controller": controller})


# --- pydantic errors -> ScenarioError ---------------------------------------------------


def _model_at(root: type, loc: tuple) -> type | None:
    """The model class that validates the mapping at ``loc``, if any."""
    t: Any = root
    for key in loc:
        t = _unwrap(t)
        if isinstance(key, int) and typing.get_origin(t) is list:
            t = typing.get_args(t)[0]
        elif isinstance(key, str) and isinstance(t, type) and issubclass(t, BaseModel) and key in t.model_fields:
            t = t.model_fields[key].annotation
        else:
            return None
    t = _unwrap(t)
    return t if isinstance(t, type) and issubclass(t, BaseModel) else None


_UNION_TYPES = (typing.Union, getattr(types, "UnionType", typing.Union))  # X | Y exists from 3.10


def _unwrap(t: Any) -> Any:
    while True:
        origin = typing.get_origin(t)
        if origin is Annotated:
            t = typing.get_args(t)[0]
        elif origin in _UNION_TYPES:
            t = next(a for a in typing.get_args(t) if a is not type(None))
        else:
            return t


def _reason(error: dict) -> str:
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
        return f"expected a mapping (key: value), got {_type_word(value)}"
    if kind in ("list_type", "tuple_type"):
        return f"expected a list, got {_type_word(value)}"
    return error["msg"]


def _from_pydantic(exc: ValidationError, source: str, overridden: list) -> ScenarioError:
    problems = []
    # A misspelt key also makes the right one "missing": report the unknown key first.
    errors = sorted(exc.errors(include_url=False), key=lambda e: e["type"] != "extra_forbidden")
    for error in errors:
        # Drop pydantic's internal markers (e.g. '[key]' for a bad dict key) from paths.
        path = tuple(k for k in error["loc"] if k != "[key]")
        problems.append((path, _reason(error)))
    (path, reason), also = problems[0], tuple(problems[1:6])
    return _blame_override(ScenarioError(source, path, reason, also), overridden)


def _blame_override(exc: ScenarioError, overridden: list) -> ScenarioError:
    """Say which override put the bad value there, when one did."""
    for path, text in reversed(overridden):
        if exc.path[: len(path)] == path:
            return ScenarioError(exc.source, exc.path, f"{exc.reason} (set by override {text!r})", exc.also)
    return exc


# --- cross-field checks and placement ---------------------------------------------------


def _check_and_place(s: Scenario) -> RobotTable:
    """Everything one model cannot check alone; returns the robot table."""
    src = s.source
    _check_groups(s, src)
    _check_time(s, src)
    specs = s.obstacle_specs()
    _check_float32_shapes(s, specs, src)
    _check_targets(s, specs, src)
    table = _place_robots(s, specs, src)
    _check_start_overlaps(s, table, specs, src)
    return table


def _check_groups(s: Scenario, src: str) -> None:
    seen: dict[str, int] = {}
    for g, group in enumerate(s.groups):
        if group.name in seen:
            reason = f"duplicate group name {group.name!r} (also groups[{seen[group.name]}])"
            raise ScenarioError(src, ("groups", g, "name"), reason)
        seen[group.name] = g
        start = group.start
        if start.positions is not None and len(start.positions) != group.count:
            raise ScenarioError(
                src,
                ("groups", g, "start", "positions"),
                f"has {len(start.positions)} positions but the group's count is {group.count}",
            )
        if start.random is not None and start.random.min_separation < 2 * group.radius:
            raise ScenarioError(
                src,
                ("groups", g, "start", "random", "min_separation"),
                f"must be at least twice the robot radius ({2 * group.radius:g}) so robots "
                f"do not start overlapping (got {start.random.min_separation:g})",
            )


def _controller_parameters() -> dict | None:
    """The engine's parameter table by name, or None while the engine is not built."""
    try:
        from swarmnav import _core
    except ImportError:
        return None
    listing = getattr(_core, "controller_parameters", None)
    if listing is None:
        return None
    table = {p["name"]: p for p in listing()}
    # Not an engine parameter: which controller to build.
    table["kind"] = {"name": "kind", "kind": "choice", "choices": list(CONTROLLER_KINDS)}
    return table


def _checked_controller(controller: dict, src: str) -> dict:
    """The controller section: ``kind`` always, the parameters against the engine's table
    when there is one (without an engine the engine checks them when the run starts)."""
    kind = controller.get("kind", CONTROLLER_KINDS[0])
    if kind not in CONTROLLER_KINDS:
        close = difflib.get_close_matches(str(kind), CONTROLLER_KINDS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        reason = f"must be one of {', '.join(CONTROLLER_KINDS)}; got {_show(kind)}{hint}"
        raise ScenarioError(src, ("controller", "kind"), reason)
    params = _controller_parameters()
    if params is None:
        return dict(controller)
    out = {}
    for key, value in controller.items():
        path = ("controller", key)
        if key == "kind":
            out[key] = value
            continue
        if key not in params:
            close = difflib.get_close_matches(key, list(params), n=3, cutoff=0.6)
            hint = f"did you mean {' or '.join(map(repr, close))}?" if close else f"known: {', '.join(sorted(params))}"
            raise ScenarioError(src, path, f"unknown controller parameter {key!r}; {hint}")
        reason = _controller_value_problem(params[key], value)
        if reason:
            raise ScenarioError(src, path, reason)
        # Floats stay floats even when written as ints, for to_dict() and the engine.
        out[key] = float(value) if params[key]["kind"] == "float" else value
    return out


def _controller_value_problem(param: dict, value: Any) -> str | None:
    kind = param["kind"]
    if kind == "bool":
        return None if isinstance(value, bool) else f"expected true or false, got {_type_word(value)}"
    if kind == "choice":
        choices = list(param.get("choices") or [])
        if isinstance(value, str) and value in choices:
            return None
        close = difflib.get_close_matches(str(value), choices, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return f"must be one of {', '.join(choices)}; got {_show(value)}{hint}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"expected a number, got {_type_word(value)}"
    if not math.isfinite(value):
        return f"must be a finite number (got {_show(value)})"
    # The engine marks an open end with a huge bound (1e300) rather than infinity.
    lo, hi = param.get("min"), param.get("max")
    lo = None if lo is None or lo <= -1e300 else lo
    hi = None if hi is None or hi >= 1e300 else hi
    unit = f" {param['unit']}" if param.get("unit") and param["unit"] != "-" else ""
    if lo is not None and hi is not None and not lo <= value <= hi:
        return f"must be within [{lo:g}, {hi:g}]{unit} (got {_show(value)})"
    if lo is not None and value < lo:
        return f"must be >= {lo:g}{unit} (got {_show(value)})"
    if hi is not None and value > hi:
        return f"must be <= {hi:g}{unit} (got {_show(value)})"
    return None


def _check_time(s: Scenario, src: str) -> None:
    w = s.world
    # Relative slack so that 120 / 0.03 = 3999.9999999999995 counts as 4000 steps.
    ratio = w.duration / w.dt * (1 + 1e-9)
    if ratio < 1:
        raise ScenarioError(src, ("world", "duration"), f"{w.duration:g} s is shorter than one step (dt = {w.dt:g} s)")
    if ratio > MAX_STEPS:  # before floor(): the ratio may even be inf
        reason = f"needs {ratio:.3g} steps of {w.dt:g} s, more than the engine's {MAX_STEPS:,}"
        raise ScenarioError(src, ("world", "duration"), reason)
    steps = math.floor(ratio)
    for g, group in enumerate(s.groups):
        if group.max_speed * w.dt >= group.radius:
            raise ScenarioError(
                src,
                ("world", "dt"),
                f"too large: at max_speed {group.max_speed:g} m/s a robot of group {group.name!r} moves "
                f"{group.max_speed * w.dt:g} m per step, not less than its radius {group.radius:g} m; "
                f"use dt < {group.radius / group.max_speed:g} s",
            )
    robots = sum(g.count for g in s.groups)
    frames = steps // w.record_every + 1
    needed = frames * robots * BYTES_PER_ROBOT_FRAME
    if needed > w.max_record_bytes:
        budget_frames = w.max_record_bytes // (robots * BYTES_PER_ROBOT_FRAME)
        # steps // k + 1 <= budget  <=>  k > steps / budget: the smallest such k.
        fix = (
            f"set world.record_every to at least {steps // budget_frames + 1}, shorten world.duration, or "
            if budget_frames >= 1
            else "use fewer robots, or "
        )
        raise ScenarioError(
            src,
            ("world", "record_every"),
            f"the trajectory would need {needed:,} bytes = {needed / 2**30:.3g} GiB ({frames:,} frames "
            f"of world.duration {w.duration:g} s x {robots:,} robots x {BYTES_PER_ROBOT_FRAME} bytes), more than "
            f"world.max_record_bytes = {w.max_record_bytes:,}; {fix}raise world.max_record_bytes",
        )


def _check_float32_shapes(s: Scenario, specs: list[dict], src: str) -> None:
    """Polygons (boxes, polygons, wall segments) must stay valid once rounded to float32.

    Box2D stores vertices as float32: far from the origin their spacing grows to 0.0625 m
    at 1e6 m, and a small or thin shape out there collapses into a degenerate one, on which
    Box2D's assertions abort the whole process.
    """
    for spec in specs:
        if spec["kind"] == "circle":
            continue
        if spec["kind"] == "polygon":
            pieces = [np.asarray(spec["points"], dtype=np.float64)]
        else:
            pieces = geometry.wall_segment_boxes(spec["points"], spec["thickness"])
        for piece in pieces:
            if not np.all(np.abs(piece) < COORDINATE_LIMIT):
                continue  # the engine refuses these itself: "point ... is beyond ±1e6 m"
            problem = geometry.polygon_problem(np.asarray(piece, dtype=np.float32).astype(np.float64))
            if problem:
                i = spec["index"]
                far = float(np.abs(piece).max())
                raise ScenarioError(
                    src,
                    ("obstacles", i, s.obstacles[i].kind),
                    f"too small or thin for its distance from the origin: the engine stores shapes in "
                    f"float32, whose coordinates are {float(np.spacing(np.float32(far))):g} m apart at {far:.3g} m, "
                    f"and rounded so the shape is degenerate ({problem}); enlarge it or move it closer to the origin",
                )


def _check_targets(s: Scenario, specs: list[dict], src: str) -> None:
    for g, group in enumerate(s.groups):
        for spec, obstacle in zip(specs, s.obstacles):
            if geometry.signed_distance(spec, [group.target])[0] < 0:
                raise ScenarioError(
                    src,
                    ("groups", g, "target"),
                    f"target {_xy(group.target)} of group {group.name!r} is inside "
                    f"obstacles[{spec['index']}] ({obstacle.kind})",
                )


def _xy(p) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f})"


def _group_rng(seed: int, group: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, group, stream]))


def _grid_positions(grid: Grid, count: int) -> np.ndarray:
    columns = min(grid.columns, count)
    rows = -(-count // columns)
    k = np.arange(count)
    x = (k % columns - (columns - 1) / 2) * grid.spacing
    y = (k // columns - (rows - 1) / 2) * grid.spacing
    return np.column_stack([x, y]) + np.asarray(grid.center)


def _clearance(points: np.ndarray, specs: list[dict], pad: float) -> np.ndarray:
    """Smallest signed distance from each point to any obstacle (inf with no obstacles).

    Only points within ``pad`` of an obstacle's bounding box are measured against it.
    """
    clear = np.full(len(points), np.inf)
    for spec in specs:
        lo, hi = geometry.obstacle_bounds(spec)
        near = np.flatnonzero(np.all((points >= lo - pad) & (points <= hi + pad), axis=1))
        if near.size:
            clear[near] = np.minimum(clear[near], geometry.signed_distance(spec, points[near]))
    return clear


def _random_positions(
    spec: RandomStart, count: int, radius: float, rng: np.random.Generator, specs: list[dict],
    fixed: np.ndarray, fixed_radius: np.ndarray, src: str, path: tuple,
) -> np.ndarray:
    """Rejection sampling in batches (see the module docstring for the rules).

    ``fixed``/``fixed_radius``: the robots of earlier groups, which the new ones must clear.
    """  # fmt: skip
    center, half = np.asarray(spec.center), np.asarray(spec.size) / 2
    sep = spec.min_separation
    reach = max(sep, radius + (fixed_radius.max() if len(fixed_radius) else 0.0))
    # Earlier robots that could conflict with a point of the rectangle.
    near = np.all(np.abs(fixed - center) <= half + reach, axis=1) if len(fixed) else np.zeros(0, bool)
    fixed, fixed_radius = fixed[near], fixed_radius[near]
    placed = np.empty((0, 2))
    tries, limit = 0, 10000 * count
    # Disjoint disks of diameter sep with centres in the rectangle cannot exceed its area
    # (grown by sep/2 all round): fail at once rather than after 10000 * count tries.
    room = (spec.size[0] + sep) * (spec.size[1] + sep) / (math.pi * sep * sep / 4)
    while len(placed) < count:
        if tries >= limit or count > room:
            what = f"at most {int(room)} fit" if count > room else f"{limit:,} tries placed {len(placed)}"
            raise ScenarioError(
                src,
                path,
                f"cannot place {count} robots of radius {radius:g} in the {spec.size[0]:g} x {spec.size[1]:g} m "
                f"rectangle at {_xy(spec.center)}, {sep:g} m apart and clear of obstacles and other robots "
                f"({what}); enlarge size or lower count or min_separation",
            )
        # Batches grow with the tries so far: few batches even when most candidates fail.
        batch = min(limit - tries, max(1024, 4 * (count - len(placed)), tries // 2), 1 << 20)
        tries += batch
        cand = center + rng.uniform(-half, half, size=(batch, 2))
        cand = cand[_clearance(cand, specs, radius) >= radius - OVERLAP_TOLERANCE]
        # Against robots already there: earlier groups by radii, this group by sep.
        old = np.concatenate([fixed, placed])
        need = np.concatenate([radius + fixed_radius, np.full(len(placed), sep)])
        clash = np.zeros(len(cand), bool)
        for q, j in geometry.near_pairs(cand, old, reach):
            clash[q[np.hypot(*(old[j] - cand[q]).T) < need[j] - OVERLAP_TOLERANCE]] = True
        cand = cand[~clash]
        # Among the new candidates: keep the first of each too-close pair (draw order).
        drop = np.zeros(len(cand), bool)
        for i, j in geometry.close_pairs(cand, sep):
            drop[j[np.hypot(*(cand[j] - cand[i]).T) < sep - OVERLAP_TOLERANCE]] = True
        placed = np.concatenate([placed, cand[~drop][: count - len(placed)]])
    return placed


def _place_robots(s: Scenario, specs: list[dict], src: str) -> RobotTable:
    positions: list[np.ndarray] = []
    per_robot = {k: [] for k in ("radius", "max_speed", "vision_radius", "rays", "group", "target", "goal_radius")}
    for g, group in enumerate(s.groups):
        start, n = group.start, group.count
        if start.kind == "grid":
            pos = _grid_positions(start.grid, n)
        elif start.kind == "positions":
            pos = np.asarray(start.positions, dtype=np.float64).reshape(n, 2)
        else:
            earlier = np.concatenate(positions) if positions else np.empty((0, 2))
            earlier_radius = np.concatenate(per_robot["radius"]) if positions else np.empty(0)
            rng = _group_rng(s.world.seed, g, 0)
            path = ("groups", g, "start", "random")
            pos = _random_positions(start.random, n, group.radius, rng, specs, earlier, earlier_radius, src, path)
        if start.jitter > 0:
            pos = pos + _group_rng(s.world.seed, g, 1).uniform(-start.jitter, start.jitter, size=(n, 2))
        far = np.flatnonzero(np.any(np.abs(pos) > COORDINATE_LIMIT, axis=1))
        if far.size:
            reason = f"robot {far[0]} starts at {_xy(pos[far[0]])}, outside ±1e6 m"
            raise ScenarioError(src, ("groups", g, "start"), reason)
        positions.append(pos)
        for key in ("radius", "max_speed", "vision_radius", "goal_radius"):
            per_robot[key].append(np.full(n, getattr(group, key), dtype=np.float64))
        per_robot["rays"].append(np.full(n, group.rays, dtype=np.int64))
        per_robot["group"].append(np.full(n, g, dtype=np.int64))
        per_robot["target"].append(np.tile(np.asarray(group.target, dtype=np.float64), (n, 1)))
    return RobotTable(position=np.concatenate(positions), **{k: np.concatenate(v) for k, v in per_robot.items()})


def _describe_robot(s: Scenario, table: RobotTable, k: int) -> tuple[tuple, str]:
    """The key path that placed robot ``k``, and how to name it in a message."""
    g = int(table.group[k])
    local = k - int(np.searchsorted(table.group, g))
    path = ("groups", g, "start") + (("positions", local) if s.groups[g].start.kind == "positions" else ())
    return path, f"robot {local} of group {s.groups[g].name!r} at {_xy(table.position[k])}"


def _check_start_overlaps(s: Scenario, table: RobotTable, specs: list[dict], src: str) -> None:
    pos, rad = table.position, table.radius
    # Robot against obstacle: report the first robot that overlaps any obstacle.
    worst: tuple[int, int] | None = None
    for spec in specs:
        lo, hi = geometry.obstacle_bounds(spec)
        near = np.flatnonzero(np.all((pos >= lo - rad[:, None]) & (pos <= hi + rad[:, None]), axis=1))
        if near.size:
            bad = near[geometry.signed_distance(spec, pos[near]) < rad[near] - OVERLAP_TOLERANCE]
            if bad.size and (worst is None or bad[0] < worst[0]):
                worst = (int(bad[0]), spec["index"])
    if worst is not None:
        k, o = worst
        path, who = _describe_robot(s, table, k)
        raise ScenarioError(src, path, f"{who} overlaps obstacles[{o}] ({s.obstacles[o].kind})")
    # Robot against robot: cell hashing, chunked, so 1e5 robots take well under a second.
    for i, j in geometry.close_pairs(pos, 2 * float(rad.max())):
        gap = np.hypot(*(pos[j] - pos[i]).T)
        bad = np.flatnonzero(gap < rad[i] + rad[j] - OVERLAP_TOLERANCE)
        if bad.size:
            pick = bad[np.lexsort((j[bad], i[bad]))[0]]
            a, b = sorted((int(i[pick]), int(j[pick])))
            path, who = _describe_robot(s, table, b)
            _, other = _describe_robot(s, table, a)
            raise ScenarioError(
                src,
                path,
                f"{who} overlaps {other} (centres {gap[pick]:.3g} m apart, radii sum {rad[a] + rad[b]:.3g} m)",
            )
