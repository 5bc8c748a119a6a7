"""A run's result: metrics (SPEC section 7), the recorded trajectory, and optional introspection.

A run directory holds ``metrics.json``, ``scenario.json`` (the exact scenario that ran),
``trajectory.npz`` and, when recorded, ``introspection.npz``; ``load_run`` reads it back.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any, Optional

import numpy as np

from . import atomic
from .scenario import Scenario, parse_scenario
from .world import build_world

#: Files the product writes into a run folder besides the run's own data: an older run's copies
#: are removed when a new run is saved, so that a folder never shows one run's data with another
#: run's pictures (other files in the folder are left alone).
DERIVED_FILES = ("introspection.npz", "trajectories.png", "snapshots.png", "replay.html", "report.html",
                 "animation.gif", "animation.mp4")


@dataclasses.dataclass(eq=False)
class Result:
    """What one run produced.

    ``positions`` is frames × robots × 2 (frames every ``world.record_every`` steps, frame 0 =
    start), ``times`` the frame times in s, ``arrival_step`` the step each robot first arrived
    (−1: never), ``collisions`` a K×4 array (step, with_obstacle, robot, other robot or obstacle).
    ``introspection`` (when asked for) maps ``event`` (F×N), ``weights`` (F×N×T) and ``terms``
    (F×N×T×2, unweighted) for the T force terms of the controller's term table, ``term_names``
    and ``term_signs`` (T: u = Σ sign·weight·term; the paper's: target, group, obstacle and
    damping with −1), ``force`` (F×N×2) and ``event_names``.
    """

    scenario: Scenario
    metrics: dict
    times: np.ndarray
    positions: np.ndarray
    velocities: Optional[np.ndarray]
    arrival_step: np.ndarray
    collisions: np.ndarray
    introspection: Optional[dict] = None
    headings: Optional[np.ndarray] = None  # frames × robots, rad: recorded when some robot is a unicycle
    _sight_world: Any = dataclasses.field(default=None, repr=False)  # an engine World, built on first use

    @property
    def robots(self):
        """Per-robot parameters (radius, vision_radius, group, target, goal_radius, ...)."""
        return self.scenario.robot_table()

    def __getstate__(self) -> dict:
        # The engine world sight_pairs() built is not picklable; it is built again on first use.
        return {**self.__dict__, "_sight_world": None}

    def sight_pairs(self, frame: int) -> np.ndarray:
        """Pairs (i, j) of robots that saw each other at a recorded frame (K×2 int array)."""
        if self._sight_world is None:
            self._sight_world = build_world(self.scenario, threads=1, record_every=0)
        return self._sight_world.sight_pairs(np.ascontiguousarray(self.positions[frame]))

    def save(self, out_dir) -> Path:
        """Writes the run directory (every file atomically) and returns its path."""
        out = Path(out_dir)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise atomic.cannot_write(out, exc.errno, atomic.in_words(exc, out)) from exc
        stale = [out / name for name in DERIVED_FILES
                 if not (name == "introspection.npz" and self.introspection is not None) and (out / name).exists()]
        with atomic.staged(remove=stale):  # all files or none: never a new trajectory beside an old metrics.json
            self._write(out)
        return out

    def _write(self, out: Path) -> None:
        t = self.robots
        arrays = dict(times=self.times, positions=self.positions, arrival_step=self.arrival_step,
                      collisions=self.collisions, radius=t.radius, vision_radius=t.vision_radius,
                      group=t.group, target=t.target, goal_radius=t.goal_radius,
                      dt=np.float64(self.scenario.world.dt))
        if self.velocities is not None:
            arrays["velocities"] = self.velocities
        if self.headings is not None:
            arrays["headings"] = self.headings
        atomic.write_npz(out / "trajectory.npz", **arrays)
        if self.introspection is not None:
            atomic.write_npz(out / "introspection.npz", **self.introspection)
        atomic.write_json(out / "scenario.json", self.scenario.to_dict())
        atomic.write_json(out / "metrics.json", self.metrics)  # last: its presence marks a complete run


def _kind_term_signs(scenario: Scenario) -> Optional[list]:
    """The term signs of the scenario's controller kind, from the engine's registry (for run
    folders written before introspection.npz held them)."""
    from . import _core

    kind = scenario.controller.get("kind", "paper")
    return list(_core.controller_term_signs(kind)) if kind in _core.controller_kinds() else None


def load_run(run_dir) -> Result:
    """Reads a run directory written by ``Result.save`` (or ``swarmnav run``).

    Every file is checked first (``swarmnav.run_folder``): a missing, damaged or disagreeing
    file raises ``RunFolderError`` (a ``ValueError``) naming the file and the problem.
    """
    from . import arguments
    from . import run_folder as rf

    d = Path(arguments.path("swarmnav.load_run", "run_dir", run_dir))
    for name in rf.RUN_FILES:
        if not (d / name).is_file():
            raise FileNotFoundError(f"{d}: not a swarmnav run directory (no {name})")
    metrics = rf.check_metrics(rf.read_json(d / "metrics.json", "metrics file"), d / "metrics.json")
    scenario = parse_scenario(rf.read_json(d / "scenario.json", "scenario file"), source=str(d / "scenario.json"))
    traj = rf.check_trajectory(rf.read_npz(d / "trajectory.npz"), d / "trajectory.npz",
                               len(scenario.robot_table().radius))
    frames = traj["positions"].shape[0]
    if metrics["robots"] != traj["positions"].shape[1]:
        raise rf.RunFolderError(d / "metrics.json", "robots", f"says {metrics['robots']} robots, trajectory.npz "
                                f"holds {traj['positions'].shape[1]}: the files are not of the same run")
    rf.check_steps(metrics, traj["times"], scenario.world.record_every, scenario.world.dt, d)
    intro = None
    if (d / "introspection.npz").is_file():
        intro = rf.check_introspection(rf.read_npz(d / "introspection.npz"), d / "introspection.npz", frames,
                                       traj["positions"].shape[1], _kind_term_signs(scenario))
    return Result(scenario=scenario, metrics=metrics, times=traj["times"], positions=traj["positions"],
                  velocities=traj.get("velocities"), arrival_step=traj["arrival_step"],
                  collisions=traj["collisions"], introspection=intro, headings=traj.get("headings"))
