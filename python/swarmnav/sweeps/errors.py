"""The sweep's errors: a bad spec or folder, an interrupt, a failed executor."""
from __future__ import annotations

import signal
from typing import Any

from ..scenario import ScenarioError


class SweepError(ScenarioError):
    """A sweep spec (or output folder) that cannot run: ``"<source>: <key.path>: <reason>"``."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) stopped the sweep; every finished row was kept. ``.outcome`` (an
    ``Outcome``) holds them; ``.signum`` is the signal that stopped it (swarmnav.interrupts)."""

    outcome: Any = None
    signum: int = signal.SIGINT


class SweepAborted(RuntimeError):
    """The executor failed (cluster gone, worker cannot import swarmnav); finished rows were kept."""
