"""Controllers written in Python: one ``decide(batch)`` call per step for every robot at once.

A Python controller is any object with a ``decide(batch)`` method; the engine senses every
robot in C++, hands the perceptions over as numpy arrays built without any per-robot Python
work, calls ``decide`` once (with the GIL), checks the answer, and commits it like the forces of
a C++ controller. Row i of every array is robot i's own perception (the locality rule holds:
a row never mixes robots).

.. code-block:: python

    class Towards:
        memory_size = 1          # optional: floats of own memory per robot (batch.memory)
        output = "force"         # optional: "force" (default, m/s²) or "velocity" (m/s)

        def decide(self, batch):
            batch.memory[:, 0] += batch.dt            # each robot's own clock
            return np.clip(batch.target - batch.position, -2, 2)

The batch (``swarmnav._core.PerceptionBatch``; every array read-only except ``memory``):

==========================  ===========  =====================================================
``step``, ``time``, ``dt``  scalars      the step being decided (0 first), its start time, s
``position``, ``velocity``  N × 2        own state q_i, p_i
``target``, ``goal_radius`` N × 2, N     own group's target and goal radius
``radius``, ``max_speed``,  N            own body radius, speed limit, sensing range
``vision_radius``
``neighbour_count``         N (int32)    neighbours seen (within vision, line of sight)
``neighbour_offset``        N × K × 2    q_j − q_i, rows past the count are zero
``neighbour_velocity``      N × K × 2    p_j − p_i, padded with zeros
``neighbour_distance``      N × K        ‖q_j − q_i‖, padded with zeros
``ray_distance``            N × R        distance to the hit along each ray, +inf: no hit
``ray_offset``              N × R × 2    robot centre to the hit point, zero: no hit
``rays``                    N (int32)    rays in the robot's ring (ray k at angle 2πk/rays)
``memory``                  N × M        the robot's own memory, writable, kept across steps
==========================  ===========  =====================================================

K is the largest neighbour count so far (it only grows, at least 1), R the largest ring.
Neighbours come in the engine's canonical order (by offset), rays in ring order.

``decide`` returns an N × 2 float array (forces, or velocities with ``output = "velocity"``:
the engine then applies the force (v − p)/dt, which reaches v up to rounding and the speed
limit). A wrong shape or dtype, a non-finite value, a finite one too large for the engine (beyond
float64, or a velocity whose force (v − p)/dt overflows), or an exception inside ``decide`` stops
the run with a ``ControllerError`` that names the controller as the scenario does
(``ctl/controllers.py:Name``), the step (and the robot for a bad value); the run's result so far is
kept on the exception as ``exc.result``, as for Ctrl-C.
"""
from __future__ import annotations

import importlib
import importlib.util
import inspect
import os
import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np

OUTPUTS = ("force", "velocity")

#: The largest finite float64: no force may exceed it, and a velocity's force (v − p)/dt neither.
FLOAT_MAX = float(np.finfo(np.float64).max)

#: The file of each module loaded from a path, as the scenario wrote it (``ctl/controllers.py``),
#: by the module's own generated name: messages name a controller as its user does.
_written_as: dict[str, str] = {}


class ControllerError(RuntimeError):
    """A Python controller failed or answered wrongly; names the step (and robot when known)."""


def _describe(controller: Any) -> str:
    """``where:Class`` with ``where`` as the scenario wrote it: ``ctl/controllers.py:Raises`` for a
    class loaded from a file, ``package.module:Class`` otherwise."""
    cls = type(controller)
    return f"{_written_as.get(cls.__module__, cls.__module__)}:{cls.__qualname__}"


def load_class(spec: str, base: Optional[os.PathLike] = None):
    """The class named by ``"package.module:Class"`` or ``"path/to/file.py:Class"`` (a path is
    looked up relative to the current folder, then to ``base``). ValueError says what failed."""
    if not isinstance(spec, str) or spec.count(":") != 1 or not all(p.strip() for p in spec.split(":")):
        raise ValueError(f"write module:Class or path/to/file.py:Class (got {spec!r})")
    where, name = (p.strip() for p in spec.split(":"))
    if where.endswith(".py"):
        candidates = [Path(where)] + ([Path(base) / where] if base is not None else [])
        path = next((c for c in candidates if c.is_file()), None)
        if path is None:
            raise ValueError(f"no file {where} (looked in {', '.join(str(c.parent.resolve()) for c in candidates)})")
        module_name = f"swarmnav_user_{path.stem}_{abs(hash(str(path.resolve()))):x}"
        module = sys.modules.get(module_name)
        if module is None:
            loader_spec = importlib.util.spec_from_file_location(module_name, path)
            if loader_spec is None or loader_spec.loader is None:
                raise ValueError(f"{where} cannot be loaded as a Python module")
            module = importlib.util.module_from_spec(loader_spec)
            sys.modules[module_name] = module
            # As when the file runs as a script: its own folder is importable while it loads.
            folder = str(path.resolve().parent)
            sys.path.insert(0, folder)
            try:
                loader_spec.loader.exec_module(module)
            except Exception as exc:
                del sys.modules[module_name]
                raise ValueError(f"importing {where} failed: {type(exc).__name__}: {exc}") from exc
            finally:
                sys.path.remove(folder)
        _written_as[module_name] = where  # the latest spelling: the controller being made now
    else:
        try:
            module = importlib.import_module(where)
        except ImportError as exc:
            raise ValueError(f"cannot import {where}: {exc}") from exc
    cls = getattr(module, name, None)
    if cls is None:
        raise ValueError(f"{where} has no {name!r}")
    return cls


def make(spec: Any, options: Optional[dict] = None, base: Optional[os.PathLike] = None):
    """A controller object from a ``module:Class`` text (called with ``**options``) or an object."""
    if isinstance(spec, str):
        cls = load_class(spec, base)
        try:
            return cls(**(options or {}))
        except Exception as exc:
            raise ValueError(f"{spec}({', '.join(f'{k}={v!r}' for k, v in (options or {}).items())}) failed: "
                             f"{type(exc).__name__}: {exc}") from exc
    if options:
        raise ValueError("options are for a controller named by module:Class, not for an object")
    return spec


class BatchCaller:
    """What the engine calls once per step: ``decide(batch)``, then the checks of its answer.

    ``memory_size`` and ``output`` are read from the controller once, here.
    """

    def __init__(self, controller: Any):
        decide = getattr(controller, "decide", None)
        if inspect.isclass(controller) or not callable(decide):
            raise ValueError(f"a Python controller is an object with a decide(batch) method "
                             f"(got {controller!r}{'; make an instance' if inspect.isclass(controller) else ''})")
        self.controller = controller
        self.name = _describe(controller)
        self.memory_size = getattr(controller, "memory_size", 0)
        if isinstance(self.memory_size, bool) or not isinstance(self.memory_size, (int, np.integer)) \
                or not 0 <= self.memory_size <= 4096:
            raise ValueError(f"{self.name}.memory_size must be a whole number 0..4096 (got {self.memory_size!r})")
        self.memory_size = int(self.memory_size)
        self.output = getattr(controller, "output", "force")
        if self.output not in OUTPUTS:
            raise ValueError(f"{self.name}.output must be 'force' or 'velocity' (got {self.output!r})")
        self._decide = decide

    def __call__(self, batch) -> np.ndarray:
        step = batch.step
        try:
            out = self._decide(batch)
        except KeyboardInterrupt:
            raise
        except Exception as exc:
            n = len(batch.position)
            raise ControllerError(f"{self.name}.decide raised {type(exc).__name__} at step {step} "
                                  f"(deciding for robots 0..{n - 1}): {exc}") from exc
        return self.checked(out, batch)

    def checked(self, out: Any, batch) -> np.ndarray:
        """``out`` as a C-contiguous N × 2 float64 force array, or ControllerError."""
        step = batch.step
        n = len(batch.position)
        what = "velocities" if self.output == "velocity" else "forces"
        if not isinstance(out, np.ndarray):
            raise ControllerError(f"{self.name}.decide at step {step} returned {type(out).__name__}; "
                                  f"expected a numpy array of {what}, shape ({n}, 2)")
        if out.shape != (n, 2):
            raise ControllerError(f"{self.name}.decide at step {step} returned shape {out.shape}; "
                                  f"expected ({n}, 2): one row of {what} per robot")
        if out.dtype.kind != "f":
            raise ControllerError(f"{self.name}.decide at step {step} returned dtype {out.dtype}; "
                                  f"expected floating point (float64 or float32)")
        # An overflow is found by value below and said in the error: numpy's RuntimeWarning would
        # only name a line of swarmnav, and the check would then blame decide for an inf it never returned.
        with np.errstate(over="ignore", invalid="ignore"):
            as_float = np.ascontiguousarray(out, dtype=np.float64)
            force = (as_float - batch.velocity) / batch.dt if self.output == "velocity" else as_float
        if not np.isfinite(force).all():  # the per-row searches only when something is wrong
            raise self._not_finite(out, as_float, force, batch)
        return force

    def _not_finite(self, out: np.ndarray, as_float: np.ndarray, force: np.ndarray, batch) -> ControllerError:
        """Which of decide's answer, its float64 copy or the force it asks for is not finite, and where."""
        kind = "velocity" if self.output == "velocity" else "force"
        if not np.isfinite(out).all():
            return self._bad_rows(out, np.isfinite(out), batch.step, f"a non-finite {kind}")
        if not np.isfinite(as_float).all():  # a long double beyond float64
            return self._bad_rows(out, np.isfinite(as_float), batch.step, f"the {kind}",
                                  why=f", finite but too large for float64 (at most {FLOAT_MAX:.2g})")
        return self._bad_rows(out, np.isfinite(force), batch.step, "the velocity",
                              why=f", finite but too large: the force (v − p)/dt it asks for overflows; a velocity "
                                  f"must stay within {FLOAT_MAX * batch.dt:.3g} m/s of the robot's own "
                                  f"(dt {batch.dt:g} s)")

    def _bad_rows(self, out: np.ndarray, fine: np.ndarray, step: int, what: str, why: str = "") -> ControllerError:
        """The error for the rows of ``out`` where ``fine`` is false: the first one's robot and values."""
        bad = ~fine.all(axis=1)
        i = int(np.flatnonzero(bad)[0])
        values = ", ".join(_shown(v) for v in out[i])
        return ControllerError(f"robot {i} at step {step}: {self.name}.decide returned {what} ({values}){why}; "
                               f"{int(bad.sum())} robot(s) affected")


def _shown(v) -> str:
    """A returned value as Python prints a float (nan, 1e+308, 0.0); a long double beyond float64 as
    numpy prints it (1e+400)."""
    with np.errstate(over="ignore"):
        f = float(v)
    return repr(f) if np.isfinite(f) or not np.isfinite(v) else np.format_float_scientific(v, trim="-")


def engine_controller(controller: Any):
    """The engine object (``swarmnav._core.PythonController``) that runs ``controller``."""
    from ._engine import core

    caller = BatchCaller(controller)
    return core.PythonController(caller, caller.memory_size, caller.name)
