"""What a run will cost, estimated before anything is built, and the budgets it must fit.

A run that cannot fit is refused with one line that says how much it needs and which key to
change, before any robot is placed or any step is taken:

- robots: at most ``MAX_ROBOTS`` in a scenario (checked on the counts alone, before placement);
- the recording (trajectory, headings and, when asked for, introspection) against
  ``world.max_record_bytes``, counted by the engine (``_core.recording_frame_bytes``, the layout
  ``World.recording_bytes`` counts with, and the size of the controller's term table);
- the whole run's memory (the loader's robot table, the engine's robots, what each robot sees
  at the start, the recording and its copy for the result) against ``world.max_memory_bytes``
  (default: this machine's memory).

The per-robot figures were measured on the engine (peak RSS of 20,000 and 100,000 robots on a
grid, vision radius 2 to 16 m and 10^6 m); they are rounded up, since the check refuses runs that
surely do not fit rather than predicting the exact peak.
"""
from __future__ import annotations

import math
import os
from typing import Any, Optional

import numpy as np

from .engine_check import engine
from .errors import ScenarioError
from .controller import DEFAULT_KIND, PYTHON_KIND
from .schema import RobotTable, Scenario

#: The most robots one scenario may have (the engine counts robots in 32-bit ints; far beyond
#: this a run takes hours per simulated minute).
MAX_ROBOTS = 1_000_000
#: Bytes the loader holds per robot (the robot table, the placement's work arrays).
LOADER_BYTES_PER_ROBOT = 700
#: Bytes the engine holds per robot besides what it sees (state, Box2D body, cell grid, buffers).
ENGINE_BYTES_PER_ROBOT = 2_000
#: Bytes per neighbour in a robot's perception record (measured 50 B at 20 to 3,000 neighbours).
NEIGHBOUR_BYTES = 64
#: Seconds per robot-step and per neighbour seen, on one core (BENCHMARKS.md; rough, for the message).
SECONDS_PER_ROBOT_STEP = 1.6e-6
SECONDS_PER_NEIGHBOUR = 2.5e-7
#: Robots whose neighbours are counted exactly when estimating what a swarm sees.
NEIGHBOUR_SAMPLE = 256


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB"


def robot_count(s: Scenario) -> int:
    return sum(g.count for g in s.groups)


def check_robot_count(s: Scenario, src: str) -> None:
    """At most MAX_ROBOTS robots, before any of them is placed."""
    n = robot_count(s)
    if n > MAX_ROBOTS:
        g = max(range(len(s.groups)), key=lambda k: s.groups[k].count)
        raise ScenarioError(src, ("groups", g, "count"),
                            f"{n:,} robots in all, more than the {MAX_ROBOTS:,} a scenario may have; "
                            f"lower groups[{g}].count ({s.groups[g].count:,})")


def steps_of(duration: float, dt: float) -> int:
    """The steps a run of ``duration`` s takes at ``dt`` (as ``swarmnav.run`` counts them)."""
    return int(math.floor(duration / dt + 1e-9))


def _engine() -> Any:
    core = engine()
    if core is None:
        raise RuntimeError("the engine counts the recording's bytes, and swarmnav._core is not built")
    return core


def term_count(s: Scenario, python: bool = False) -> int:
    """Entries of the term table the scenario's controller (``python``: a Python controller)
    records: the engine's registry, or the engine's PythonController, says."""
    core = _engine()
    kind = str(s.controller.get("kind", DEFAULT_KIND))
    if python or kind == PYTHON_KIND:
        return len(core.PythonController(None).term_names())
    return len(core.controller_terms(kind))


def recording_bytes_per_frame(s: Scenario, introspection: bool, terms: Optional[int] = None) -> tuple[int, int]:
    """(bytes per robot per frame, bytes per frame besides the robots), as the engine records them
    (``_core.recording_frame_bytes``: the layout and the controller's term table are the engine's).
    ``terms``: the size of the term table (None: that of the scenario's controller)."""
    core = _engine()
    headings = any(g.kinematics == "unicycle" for g in s.groups)
    terms = term_count(s) if terms is None else terms
    per_robot, per_frame = core.recording_frame_bytes(terms, introspection=introspection, headings=headings)
    return int(per_robot), int(per_frame)


def recording_bytes(s: Scenario, steps: int, introspection: bool = False, terms: Optional[int] = None) -> int:
    """Bytes the recording of ``steps`` steps holds: the start frame and every record_every-th."""
    per_robot, per_frame = recording_bytes_per_frame(s, introspection, terms)
    frames = steps // s.world.record_every + 1
    return frames * (per_robot * robot_count(s) + per_frame)


def check_recording(s: Scenario, src: str, steps: int, introspection: bool = False,
                    duration: Optional[float] = None, terms: Optional[int] = None) -> None:
    """The recording must fit in world.max_record_bytes; the message says how to make it fit."""
    if engine() is None:  # the engine counts the recording's bytes: without it, the run checks
        return
    w = s.world
    robots = robot_count(s)
    needed = recording_bytes(s, steps, introspection, terms)
    if needed <= w.max_record_bytes:
        return
    per_robot, per_frame = recording_bytes_per_frame(s, introspection, terms)
    frames = steps // w.record_every + 1
    budget_frames = w.max_record_bytes // (per_robot * robots + per_frame)
    # steps // k + 1 <= budget  <=>  k > steps / budget: the smallest such k.
    fix = (f"set world.record_every to at least {steps // budget_frames + 1}, shorten world.duration, or "
           if budget_frames >= 1 else "use fewer robots, or ")
    what = "the trajectory and its introspection" if introspection else "the trajectory"
    span = f"world.duration {w.duration:g} s" if duration is None else f"a run of {duration:g} s"
    raise ScenarioError(
        src, ("world", "record_every"),
        f"{what} would need {needed:,} bytes = {needed / 2**30:.3g} GiB ({frames:,} frames of {span} x "
        f"{robots:,} robots x {per_robot} bytes), more than world.max_record_bytes = {w.max_record_bytes:,}; "
        f"{fix}raise world.max_record_bytes")


def machine_memory() -> Optional[int]:
    """This machine's physical memory in bytes (None where the system does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def memory_budget(s: Scenario) -> tuple[Optional[int], str]:
    limit = s.world.max_memory_bytes
    if limit is not None:
        return limit, f"world.max_memory_bytes = {limit:,}"
    total = machine_memory()
    return total, f"this machine's {_gib(total)} (world.max_memory_bytes)" if total else ""


def mean_neighbours(table: RobotTable) -> float:
    """The mean number of robots each robot has within its vision radius at the start."""
    return sample_neighbours(table.position, table.vision_radius)[0]


def sample_neighbours(pos: np.ndarray, vision: np.ndarray) -> tuple[float, float]:
    """(mean number of robots within each robot's vision radius, mean distance to them) at the
    positions ``pos``: counted exactly for up to NEIGHBOUR_SAMPLE robots spread over the swarm
    (in index order, so over every group), each against the whole swarm."""
    n = len(pos)
    if n < 2:
        return 0.0, 0.0
    if n <= NEIGHBOUR_SAMPLE:  # every robot is sampled, in one chunk: the same sums, fewer steps
        d = np.sqrt(((pos[None, :, :] - pos[:, None, :]) ** 2).sum(axis=2))
        seen = d <= vision[:, None]
        counts = (seen.sum(axis=1) - 1).astype(np.float64)
        total = counts.sum()
        return float(counts.mean()), float((d * seen).sum(axis=1).sum() / total) if total else 0.0
    pick = np.unique(np.linspace(0, n - 1, min(n, NEIGHBOUR_SAMPLE)).astype(np.int64))
    counts = np.empty(len(pick))
    lengths = np.empty(len(pick))
    chunk = max(1, 2_000_000 // n)  # distances of `chunk` robots to all: bounded memory
    for a in range(0, len(pick), chunk):
        rows = pick[a:a + chunk]
        d = np.sqrt(((pos[None, :, :] - pos[rows, None, :]) ** 2).sum(axis=2))
        seen = d <= vision[rows, None]
        counts[a:a + chunk] = seen.sum(axis=1) - 1  # not itself
        lengths[a:a + chunk] = (d * seen).sum(axis=1)
    total = counts.sum()
    return float(counts.mean()), float(lengths.sum() / total) if total else 0.0


def start_neighbours(s: Scenario) -> float:
    """``mean_neighbours`` of the scenario's placed robots, as sampled when they were placed (the
    loader keeps it: a run's budget check and ``validate`` do not sample the swarm again), or
    sampled now when the loader's memory check did not need it (check_start_memory)."""
    if s._start_neighbours is None:
        s._start_neighbours = mean_neighbours(s.robot_table())
    return s._start_neighbours


def run_memory(s: Scenario, neighbours: float, steps: int, introspection: bool,
               terms: Optional[int] = None) -> dict:
    """The parts of a run's memory in bytes: robots, what they see at the start (``neighbours``:
    the mean robots in sight of each, ``mean_neighbours``), the recording (held by the engine and
    copied once into the result)."""
    n = robot_count(s)
    return {"robots": n * (LOADER_BYTES_PER_ROBOT + ENGINE_BYTES_PER_ROBOT),
            "sight": int(n * neighbours * NEIGHBOUR_BYTES), "neighbours": neighbours,
            "recording": 2 * recording_bytes(s, steps, introspection, terms) if engine() is not None else 0}


def step_seconds(n: int, neighbours: float) -> float:
    """A rough time per step on one core (for messages, never for a refusal)."""
    return n * (SECONDS_PER_ROBOT_STEP + neighbours * SECONDS_PER_NEIGHBOUR)


def check_memory(s: Scenario, src: str, neighbours: float, steps: int, introspection: bool = False,
                 terms: Optional[int] = None) -> dict:
    """The run's estimated memory must fit the budget; returns the estimate (run_memory)."""
    est = run_memory(s, neighbours, steps, introspection, terms)
    total = est["robots"] + est["sight"] + est["recording"]
    limit, name = memory_budget(s)
    if limit is None or total <= limit:
        return est
    n = robot_count(s)
    parts = [f"{_gib(est['robots'])} for {n:,} robots"]
    if est["sight"]:
        vision = max(g.vision_radius for g in s.groups)
        parts.append(f"{_gib(est['sight'])} for what they see ({est['neighbours']:,.0f} others each at the start, "
                     f"vision_radius up to {vision:g} m)")
    if est["recording"]:
        parts.append(f"{_gib(est['recording'])} for the recording and its copy")
    path: tuple
    if est["sight"] > max(est["robots"], est["recording"]):
        fix, path = "a smaller robot.vision_radius (or groups[*].vision_radius), fewer robots", ("robot",
                                                                                              "vision_radius")
    elif est["recording"] > est["robots"]:
        fix, path = "a larger world.record_every, a shorter world.duration", ("world", "record_every")
    else:
        g = max(range(len(s.groups)), key=lambda k: s.groups[k].count)
        fix, path = f"fewer robots (groups[{g}].count)", ("groups", g, "count")
    raise ScenarioError(src, path, f"the run would need about {_gib(total)} of memory ({', '.join(parts)}), more "
                                   f"than {name}; use {fix}, or raise world.max_memory_bytes")


def check_start_memory(s: Scenario, src: str, table: RobotTable, steps: int) -> Optional[float]:
    """check_memory for the placed robots; returns the start's neighbour sample, or None when it
    was not needed: the estimate grows with the neighbours, so a run that fits even if every
    robot saw every other fits with the sample too (the sample is then taken when asked for,
    ``start_neighbours``). A run that may not fit is checked with the sample, as always."""
    bound = float(max(len(table) - 1, 0))  # the sample's mean counts at most the n - 1 others
    est = run_memory(s, bound, steps, introspection=False)
    limit, _ = memory_budget(s)
    if limit is None or est["robots"] + est["sight"] + est["recording"] <= limit:
        return None
    neighbours = mean_neighbours(table)
    check_memory(s, src, neighbours, steps)
    return neighbours


def check_run(s: Scenario, *, steps: int, introspection: bool, duration: Optional[float] = None,
              python_controller: bool = False) -> dict:
    """Every budget a run must fit, with its own duration and introspection (``swarmnav.run``);
    ``python_controller``: the run's controller is a Python object given instead of the scenario's."""
    src = s.source
    terms = term_count(s, python=True) if python_controller else None
    check_robot_count(s, src)
    check_recording(s, src, steps, introspection, duration, terms)
    return check_memory(s, src, start_neighbours(s), steps, introspection, terms)


__all__ = ["MAX_ROBOTS", "check_memory", "check_recording", "check_robot_count", "check_run", "check_start_memory", "mean_neighbours",
           "recording_bytes", "run_memory", "sample_neighbours", "start_neighbours", "step_seconds", "steps_of"]
