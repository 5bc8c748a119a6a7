"""Every kind of bad input is refused clearly, by every entry point (issue 7).

One table of bad scenario *files* (real YAML text, so YAML 1.1 surprises are the real ones)
goes through three doors:

- the Python API: ``load_scenario`` raises ``ScenarioError`` (a ``ValueError``) whose first
  line is ``<file>: <key.path>: <reason>``;
- ``swarmnav validate FILE``: exit 2, the same message in one line on stderr, no traceback;
- ``swarmnav run FILE --out DIR``: exit 2 and nothing written (``DIR`` is not even made).

The engine's own table of bad values (``swarmnav._core.World`` called directly) is in
tests/python/engine/test_engine_bad_inputs.py.

The dict-level loader table (74 documents, through ``parse_scenario``) lives in
test_scenario.py; this file is about files and the CLI. docs/robustness.md lists
every kind covered here and how it is reported.
"""

from __future__ import annotations

import copy
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from swarmnav import cli
from swarmnav.scenario import ScenarioError, format_path, load_scenario

# --- building bad files ---------------------------------------------------------------------

#: A small valid scenario: 4 robots in a 2x2 grid, one circle off the straight path.
BASE = {
    "name": "bad-input",
    "version": 1,
    "world": {"dt": 0.03, "duration": 10, "seed": 0},
    "robot": {"radius": 0.25, "max_speed": 2.0, "vision_radius": 4.0, "rays": 16},
    "groups": [
        {"name": "swarm", "count": 4, "target": [20, 0], "goal_radius": 2.0,
         "start": {"grid": {"center": [0, 0], "spacing": 2.0, "columns": 2}}},
    ],
    "obstacles": [{"circle": {"center": [10, 5], "radius": 1.0}}],
}  # fmt: skip

DELETE = object()


class Y:
    """A scalar written into the YAML text exactly as given (``Y("1e3")``, ``Y(".nan")``, ``Y("no")``)."""

    def __init__(self, text: str):
        self.text = text


def render(edits: dict) -> str:
    """BASE with ``{key path: value}`` edits applied (an index one past a list appends), as YAML text."""
    doc = copy.deepcopy(BASE)
    verbatim: dict[str, str] = {}

    def mark(value):
        if isinstance(value, Y):
            token = f"VERBATIM{len(verbatim)}TOKEN"
            verbatim[token] = value.text
            return token
        if isinstance(value, list):
            return [mark(v) for v in value]
        if isinstance(value, dict):
            return {k: mark(v) for k, v in value.items()}
        return value

    for path, value in edits.items():
        node = doc
        for key in path[:-1]:
            node = node[key]
        if value is DELETE:
            del node[path[-1]]
        elif isinstance(node, list) and path[-1] == len(node):
            node.append(mark(value))
        else:
            node[path[-1]] = mark(value)
    text = yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=1000)
    for token, raw in verbatim.items():
        text = text.replace(f"'{token}'", raw).replace(token, raw)
    return text


def polygon(points) -> dict:
    return {("obstacles",): [{"polygon": {"points": points}}]}


def wall(points, thickness=0.2) -> dict:
    return {("obstacles",): [{"wall": {"points": points, "thickness": thickness}}]}


NONAGON = [[round(10 + math.cos(2 * math.pi * k / 9), 4), round(5 + math.sin(2 * math.pi * k / 9), 4)] for k in range(9)]
SECOND_GROUP = {"name": "swarm", "count": 1, "target": [20, 0], "start": {"positions": [[0, 10]]}}

# (id, edits of BASE, key path of the error, a fragment of the reason). Grouped by the kinds
# of issue 7; docs/robustness.md lists the same kinds.
BAD_FILES = [
    # unknown or misspelt keys
    ("unknown-top-key", {("obstacle",): []}, "obstacle", "unknown key 'obstacle' (did you mean 'obstacles'?)"),
    ("misspelt-world-key", {("world", "sede"): 3}, "world.sede", "did you mean 'seed'?"),
    ("misspelt-robot-key", {("robot", "raduis"): 0.3}, "robot.raduis", "unknown key 'raduis'"),
    ("misspelt-grid-key", {("groups", 0, "start", "grid", "colums"): 2}, "groups[0].start.grid.colums",
     "did you mean 'columns'?"),
    ("unknown-controller-parameter", {("controller",): {"d_formaton": 4}}, "controller.d_formaton",
     "did you mean 'd_formation'?"),
    # missing required keys
    ("missing-name", {("name",): DELETE}, "name", "required key is missing"),
    ("missing-groups", {("groups",): DELETE}, "groups", "required key is missing"),
    ("missing-count", {("groups", 0, "count"): DELETE}, "groups[0].count", "required key is missing"),
    ("missing-circle-radius", {("obstacles", 0, "circle", "radius"): DELETE}, "obstacles[0].circle.radius",
     "required key is missing"),
    # wrong types
    ("count-text", {("groups", 0, "count"): "nine"}, "groups[0].count", "expected an integer, got the text 'nine'"),
    ("target-text", {("groups", 0, "target"): "far away"}, "groups[0].target", "expected a point [x, y]"),
    ("world-a-number", {("world",): 5}, "world", "expected a mapping"),
    ("obstacles-a-mapping", {("obstacles",): {"circle": {"center": [10, 5], "radius": 1}}}, "obstacles",
     "expected a list, got a mapping"),
    ("quoted-number", {("groups", 0, "goal_radius"): Y("'2.0'")}, "groups[0].goal_radius", "remove the quotes"),
    ("unsupported-version", {("version",): 2}, "version", "unsupported schema version 2"),
    ("controller-bad-choice", {("controller",): {"group_law": "sgned"}}, "controller.group_law",
     "did you mean 'signed'?"),
    # YAML 1.1 surprises
    ("yaml-1e-2-is-text", {("world", "dt"): Y("1e-2")}, "world.dt", "write 1.0e-2 or 0.01"),
    ("yaml-1.0e2-is-text", {("world", "duration"): Y("1.0e2")}, "world.duration", "write 1.0e+2 or 100"),
    ("yaml-no-is-false", {("robot", "max_speed"): Y("no")}, "robot.max_speed", "got the boolean false"),
    ("yaml-on-is-true", {("groups", 0, "name"): Y("on")}, "groups[0].name", "put it in quotes"),
    ("yaml-1e3-in-controller", {("controller",): {"u_max": Y("1e3")}}, "controller.u_max", "write 1.0e+3 or 1000"),
    # NaN and infinities anywhere
    ("nan-dt", {("world", "dt"): Y(".nan")}, "world.dt", "must be a finite number (got .nan)"),
    ("inf-duration", {("world", "duration"): Y(".inf")}, "world.duration", "finite number (got .inf)"),
    ("minus-inf-target", {("groups", 0, "target"): [Y("-.inf"), 0]}, "groups[0].target[0]", "(got -.inf)"),
    ("nan-circle-centre", {("obstacles", 0, "circle", "center"): [Y(".NaN"), 5]}, "obstacles[0].circle.center[0]",
     "(got .nan)"),
    ("nan-polygon-vertex", polygon([[10, 5], [12, 5], [Y(".nan"), 7]]), "obstacles[0].polygon.points[2][0]",
     "finite number"),
    ("inf-grid-spacing", {("groups", 0, "start", "grid", "spacing"): Y(".inf")}, "groups[0].start.grid.spacing",
     "finite number"),
    ("nan-jitter", {("groups", 0, "start", "jitter"): Y(".nan")}, "groups[0].start.jitter", "finite number"),
    ("inf-box-angle", {("obstacles",): [{"box": {"center": [10, 5], "size": [1, 1], "angle": Y(".inf")}}]},
     "obstacles[0].box.angle", "finite number"),
    ("nan-controller-value", {("controller",): {"d_formation": Y(".nan")}}, "controller.d_formation",
     "finite number"),
    # zero or negative sizes, speeds, times and counts
    ("radius-zero", {("robot", "radius"): 0}, "robot.radius", "radius must be >= 0.01 m (got 0)"),
    ("radius-below-the-engines", {("robot", "radius"): 0.005}, "robot.radius", "radius must be >= 0.01 m (got 0.005)"),
    ("group-radius-negative", {("groups", 0, "radius"): -0.25}, "groups[0].radius",
     "radius must be >= 0.01 m (got -0.25)"),
    ("speed-negative", {("robot", "max_speed"): -2}, "robot.max_speed", "max_speed must be > 0 (got -2)"),
    ("vision-radius-zero", {("robot", "vision_radius"): 0}, "robot.vision_radius", "vision_radius must be > 0 (got 0)"),
    ("dt-zero", {("world", "dt"): 0}, "world.dt", "must be > 0 (got 0)"),
    ("dt-negative", {("world", "dt"): -0.03}, "world.dt", "must be > 0 (got -0.03)"),
    ("duration-zero", {("world", "duration"): 0}, "world.duration", "must be > 0"),
    ("goal-radius-negative", {("groups", 0, "goal_radius"): -1}, "groups[0].goal_radius", "must be > 0 (got -1)"),
    ("count-zero", {("groups", 0, "count"): 0}, "groups[0].count", "must be >= 1 (got 0)"),
    ("count-negative", {("groups", 0, "count"): -3}, "groups[0].count", "must be >= 1 (got -3)"),
    ("circle-radius-zero", {("obstacles", 0, "circle", "radius"): 0}, "obstacles[0].circle.radius",
     "radius must be finite and at least 0.005 m (got 0)"),
    ("wall-thickness-negative", wall([[10, 5], [12, 5]], -0.2), "obstacles[0].wall.thickness",
     "thickness must be finite and at least 0.01 m (got -0.2)"),
    # lengths larger than the world (they only overflowed the geometry checks)
    ("box-larger-than-the-world", {("obstacles",): [{"box": {"center": [10, 5], "size": [Y("3.0e+6"), 1]}}]},
     "obstacles[0].box.size[0]", "must be <= 2e+06 (got 3000000.0): lengths must fit in the world's ±1e6 m"),
    ("circle-radius-1e300", {("obstacles", 0, "circle", "radius"): Y("1.0e+300")}, "obstacles[0].circle.radius",
     "must be <= 2e+06 (got 1e+300)"),
    ("controller-value-negative", {("controller",): {"d_formation": -4}}, "controller.d_formation",
     "must be within [0, 10000] m (got -4)"),
    ("rays-too-few", {("robot", "rays"): 2}, "robot.rays", "rays must be 3 to 4096 (got 2)"),
    ("threads-beyond-the-engine", {("world", "threads"): 5000}, "world.threads", "must be <= 1024"),
    ("record-every-beyond-int32", {("world", "record_every"): 2**40}, "world.record_every", "must be <="),
    # a step so long that a robot crosses its own radius
    ("dt-crosses-the-radius", {("world", "dt"): 0.125}, "world.dt", "moves 0.25 m per step, not less than its radius"),
    # polygons Box2D cannot take
    ("polygon-2-points", polygon([[10, 5], [12, 5]]), "obstacles[0].polygon.points", "needs 3 to 8 points (got 2)"),
    ("polygon-9-points", polygon(NONAGON), "obstacles[0].polygon.points", "needs 3 to 8 points (got 9)"),
    ("polygon-collinear", polygon([[10, 5], [11, 5], [12, 5]]), "obstacles[0].polygon.points", "collinear"),
    ("polygon-duplicate-point", polygon([[10, 5], [12, 5], [12, 5], [11, 7]]), "obstacles[0].polygon.points",
     "count as duplicates"),
    ("polygon-self-intersecting", polygon([[10, 5], [12, 7], [12, 5], [10, 7]]), "obstacles[0].polygon.points",
     "self-intersecting"),
    ("polygon-non-convex", polygon([[10, 5], [14, 5], [12, 6], [14, 8], [10, 8]]), "obstacles[0].polygon.points",
     "not convex"),
    ("polygon-degenerate-in-float32", polygon([[9.99e5, 9.99e5], [9.99e5 + 1, 9.99e5], [9.99e5, 9.99e5 + 0.006]]),
     "obstacles[0].polygon", "float32"),
    ("box-degenerate-in-float32", {("obstacles",): [{"box": {"center": [9.99e5, 9.99e5], "size": [0.02, 0.02]}}]},
     "obstacles[0].box", "float32"),
    ("wall-degenerate-in-float32", wall([[9.99e5, 9.99e5], [9.99e5 + 1, 9.99e5]], 0.01), "obstacles[0].wall",
     "float32"),
    # walls
    ("wall-one-point", wall([[10, 5]]), "obstacles[0].wall.points", "needs at least 2 points (got 1)"),
    ("wall-repeated-point", wall([[10, 5], [10, 5], [12, 5]]), "obstacles[0].wall.points", "0 m apart"),
    # robots overlapping each other or an obstacle at the start; a target inside an obstacle
    ("robots-overlap-in-grid", {("groups", 0, "start", "grid", "spacing"): 0.3}, "groups[0].start",
     "overlaps robot 0 of group 'swarm'"),
    ("robots-overlap-in-positions",
     {("groups", 0, "count"): 2, ("groups", 0, "start"): {"positions": [[0, 0], [0.2, 0.2]]}},
     "groups[0].start.positions[1]", "overlaps robot 0"),
    ("robots-of-two-groups-overlap", {("groups", 1): {**SECOND_GROUP, "name": "late", "start": {"positions": [[1.2, 1]]}}},
     "groups[1].start.positions[0]", "overlaps robot 3 of group 'swarm'"),
    ("robot-inside-circle", {("obstacles", 0, "circle", "center"): [1, 1]}, "groups[0].start", "overlaps obstacles[0] (circle)"),
    ("robot-inside-wall", wall([[-5, 1], [5, 1]], 0.4), "groups[0].start", "overlaps obstacles[0] (wall)"),
    ("target-inside-circle", {("obstacles", 0, "circle", "center"): [20, 0]}, "groups[0].target",
     "is inside obstacles[0] (circle)"),
    ("target-inside-wall", wall([[20, -5], [20, 5]], 0.4), "groups[0].target", "is inside obstacles[0] (wall)"),
    # empty groups, starts that cannot hold the count
    ("no-groups", {("groups",): []}, "groups", "needs at least one group"),
    ("groups-null", {("groups",): None}, "groups", "expected a list, got null"),
    ("duplicate-group-name", {("groups", 1): SECOND_GROUP}, "groups[1].name", "duplicate group name 'swarm'"),
    ("positions-fewer-than-count", {("groups", 0, "start"): {"positions": [[0, 0]]}}, "groups[0].start.positions",
     "has 1 positions but the group's count is 4"),
    ("random-area-too-small-for-count",
     {("groups", 0, "count"): 50,
      ("groups", 0, "start"): {"random": {"center": [0, 0], "size": [2, 2], "min_separation": 0.6}}},
     "groups[0].start.random", "cannot place 50 robots"),
    ("grid-spacing-below-diameter", {("groups", 0, "start", "grid", "spacing"): 0.49}, "groups[0].start",
     "radii sum 0.5 m"),
    # seeds
    ("seed-negative", {("world", "seed"): -1}, "world.seed", "must be >= 0 (got -1)"),
    ("seed-not-integer", {("world", "seed"): 1.5}, "world.seed", "expected an integer, got the number 1.5"),
    ("seed-text", {("world", "seed"): "lucky"}, "world.seed", "expected an integer, got the text 'lucky'"),
    ("seed-beyond-64-bits", {("world", "seed"): 2**64}, "world.seed", "must be <="),
    # recordings that would not fit in memory (the message says how much they need)
    ("too-many-robots", {("groups", 0, "count"): 10**7}, "groups[0].count",
     "10,000,000 robots in all, more than the 1,000,000 a scenario may have"),
    # 10 s = 333 steps: 334 frames x (4 robots x 32 B + 8 B of time) = 45,424 B
    ("recording-too-large", {("world", "max_record_bytes"): 45_423}, "world.record_every",
     "the trajectory would need 45,424 bytes"),
    ("recording-too-long", {("world", "duration"): Y("1.0e+7")}, "world.record_every", "GiB"),
    ("steps-beyond-the-engine", {("world", "duration"): Y("1.0e+9")}, "world.duration",
     "more than the engine's 2,147,483,647"),
]  # fmt: skip

# Whole files that are not a scenario document at all: (id, text, key path, reason fragment).
BAD_TEXTS = [
    ("empty-file", "", "", "got an empty document"),
    ("top-level-list", "- name: a\n- name: b\n", "", "got a list"),
    ("yaml-syntax-error", "name: x\ngroups: [\n", "", "YAML syntax error at line"),
    ("duplicate-key", render({}) + "name: again\n", "", "the key 'name' is given twice"),
    ("tab-indentation", "name: x\nworld:\n\tdt: 0.03\n", "", "YAML syntax error"),
    ("nul-character", "name: x\x00\n", "", "YAML syntax error at character 8: unacceptable character #x0000"),
]

# Files the loader passes but the engine refuses when the world is built (validate builds it).
ENGINE_REFUSED = [
    ("box-corner-beyond-1e6", {("obstacles",): [{"box": {"center": [Y("9.0e+5"), 5], "size": [Y("3.0e+5"), 1]}}]},
     "obstacles[0].box", "beyond ±1e6 m"),
    ("circle-centre-at-1e6", {("obstacles", 0, "circle", "center"): [Y("1.0e+6"), 0]}, "obstacles[0].circle.center",
     "beyond ±1e6 m"),
]  # fmt: skip


def test_the_table_covers_at_least_25_kinds():
    ids = [c[0] for c in BAD_FILES + BAD_TEXTS + ENGINE_REFUSED]
    assert len(ids) == len(set(ids))
    assert len(ids) >= 25


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _first_line(exc: BaseException) -> str:
    return str(exc).splitlines()[0]


def _expected_prefix(path: Path, key_path: str) -> str:
    return f"{path}: {key_path}: " if key_path else f"{path}: "


FILE_CASES = [pytest.param(render(e), p, r, id=i) for i, e, p, r in BAD_FILES] + [
    pytest.param(t, p, r, id=i) for i, t, p, r in BAD_TEXTS
]

#: Files on which only the float32 shape check stands between the user and a Box2D abort (the
#: engine's, which the loader asks: scenario/engine_check.py): the CLI runs them in a process of
#: its own, so that a regression fails these tests instead of killing the test session.
ABORT_IF_UNCHECKED = {"polygon-degenerate-in-float32", "box-degenerate-in-float32", "wall-degenerate-in-float32"}


def _cli(request, args: list[str], capsys) -> tuple[int, str, str]:
    """``swarmnav ARGS``: in this process, or in a child process for ABORT_IF_UNCHECKED cases."""
    if request.node.callspec.id in ABORT_IF_UNCHECKED:
        proc = subprocess.run([sys.executable, "-m", "swarmnav", *args], capture_output=True, text=True, timeout=120)
        return proc.returncode, proc.stdout, proc.stderr
    code = cli.main(args)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(("text", "key_path", "reason"), FILE_CASES)
def test_load_scenario_refuses(tmp_path, text, key_path, reason):
    path = _write(tmp_path, "bad", text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    exc = info.value
    assert isinstance(exc, ValueError)
    assert format_path(exc.path) == key_path
    assert reason in exc.reason
    assert _first_line(exc).startswith(_expected_prefix(path, key_path)), str(exc)
    assert _first_line(exc).endswith(exc.reason)


def _check_cli_error(capsys, path: Path, key_path: str, reason: str, output=None) -> list[str]:
    out, err = output if output is not None else capsys.readouterr()
    assert out == ""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert lines, "no error message"
    assert lines[0].startswith("swarmnav: error: " + _expected_prefix(path, key_path)), err
    assert reason in lines[0], err
    # Further lines only list further problems of the same document.
    assert all(line.startswith("  also ") for line in lines[1:]), err
    return lines


@pytest.mark.parametrize(("text", "key_path", "reason"), FILE_CASES)
def test_cli_validate_refuses(request, tmp_path, capsys, text, key_path, reason):
    path = _write(tmp_path, "bad", text)
    code, out, err = _cli(request, ["validate", str(path)], capsys)
    assert code == cli.EXIT_INVALID, err
    _check_cli_error(capsys, path, key_path, reason, (out, err))


@pytest.mark.parametrize(("text", "key_path", "reason"), FILE_CASES)
def test_cli_run_refuses_and_writes_nothing(request, tmp_path, capsys, text, key_path, reason):
    path = _write(tmp_path, "bad", text)
    out = tmp_path / "out"
    code, stdout, err = _cli(request, ["run", str(path), "--out", str(out), "--quiet"], capsys)
    assert code == cli.EXIT_INVALID, err
    _check_cli_error(capsys, path, key_path, reason, (stdout, err))
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


@pytest.mark.parametrize(("edits", "key_path", "reason"), [c[1:] for c in ENGINE_REFUSED],
                         ids=[c[0] for c in ENGINE_REFUSED])
def test_engine_refusals_reach_every_door(tmp_path, capsys, edits, key_path, reason):
    path = _write(tmp_path, "bad", render(edits))
    with pytest.raises(ScenarioError) as info:  # the loader asks the engine, which refuses it
        load_scenario(path)
    assert format_path(info.value.path) == key_path and reason in info.value.reason
    assert _first_line(info.value).startswith(_expected_prefix(path, key_path))
    assert cli.main(["validate", str(path)]) == cli.EXIT_INVALID
    _check_cli_error(capsys, path, key_path, reason)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == cli.EXIT_INVALID
    _check_cli_error(capsys, path, key_path, reason)
    assert not out.exists()


@pytest.mark.parametrize(
    "override, key_path, reason",
    [
        ("world.dt=1e-2", "world.dt", "write 1.0e-2 or 0.01 (set by override 'world.dt=1e-2')"),
        ("groups[0].count=0", "groups[0].count", "must be >= 1 (got 0)"),
        ("world.seed=-4", "world.seed", "must be >= 0"),
        ("controller.d_formation=.nan", "controller.d_formation", "finite"),
    ],
)
def test_cli_overrides_are_refused_the_same_way(tmp_path, capsys, override, key_path, reason):
    path = _write(tmp_path, "good", render({}))
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet", "--set", override]) == cli.EXIT_INVALID
    lines = _check_cli_error(capsys, path, key_path, reason)
    assert len(lines) == 1
    assert not out.exists()


def test_cli_usage_errors_exit_2(tmp_path, capsys):
    path = _write(tmp_path, "good", render({}))
    for threads in ("-1", "5000", "two"):
        with pytest.raises(SystemExit) as info:
            cli.main(["run", str(path), "--out", str(tmp_path / "out"), "--threads", threads])
        assert info.value.code == 2
        assert "argument --threads" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_missing_file_is_a_clean_error(tmp_path, capsys):
    path = tmp_path / "nowhere.yaml"
    assert cli.main(["validate", str(path)]) == cli.EXIT_INVALID
    _check_cli_error(capsys, path, "", "cannot read the scenario file: No such file or directory")


@pytest.mark.parametrize("command", ["validate", "run"])
def test_real_process_exit_code_and_one_line(tmp_path, command):
    """``python -m swarmnav`` in a process of its own: exit 2, one line on stderr, nothing else."""
    path = _write(tmp_path, "bad", render({("world", "dt"): Y("1e-2")}))
    out = tmp_path / "out"
    extra = ["--out", str(out)] if command == "run" else []
    proc = subprocess.run([sys.executable, "-m", "swarmnav", command, str(path), *extra],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert proc.stderr.splitlines() == [
        f"swarmnav: error: {path}: world.dt: expected a number, got the text '1e-2': YAML 1.1 reads an "
        "exponent without a dot and a sign as text; write 1.0e-2 or 0.01"
    ]
    assert not out.exists()
