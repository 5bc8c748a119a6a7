"""swarmnav: local distributed navigation control for robot swarms.

A C++ engine (Box2D obstacles and ray-cast sensing, Eigen force math, threads) runs the
controller of Terrones et al., "Local distributed control for multi-robot navigation";
Python sets scenarios up, runs them, and analyses and plots the results.

>>> import swarmnav
>>> s = swarmnav.load_scenario("scenarios/paper-wall.yaml")
>>> r = swarmnav.run(s, progress=False)
>>> r.metrics["arrived"], r.positions.shape[1:]
(9, (9, 2))
"""
import sys as _sys

from ._engine import core as _core  # noqa: F401  (fails early, with build instructions)
from .engine import build_world, run
from .result import Result, load_run
from .scenario import ScenarioError, load_scenario, parse_scenario, traps

# ``swarmnav.traps`` (the random trap families) lives in the scenario room; the old name stays
# importable (``import swarmnav.traps``, ``from swarmnav.traps import scenario``).
_sys.modules[__name__ + ".traps"] = traps


def sweep(spec, out, client=None, **options):
    """Runs a parameter sweep (see ``swarmnav.sweeps.sweep``); returns the run table (pandas).

    >>> import swarmnav
    >>> df = swarmnav.sweep({"scenarios": ["scenarios/open-field.yaml"], "seeds": 2}, out="runs/two", workers=0)
    >>> df["success"].tolist()
    [True, True]
    """
    from .sweeps import sweep as _sweep

    return _sweep(spec, out=out, client=client, **options)


__all__ = ["Result", "ScenarioError", "build_world", "load_run", "load_scenario", "parse_scenario", "run",
           "sweep"]
__version__ = "0.1.0"
