"""A run long enough to interrupt (about 90 s of work), for the Ctrl-C tests."""
from __future__ import annotations

import signal

LONG_RUN = """\
name: long-open-run
description: 100 robots head for a target 100 km away; about 90 s of work if nobody stops it
world: {dt: 0.03, duration: 3000, seed: 0, record_every: 10}
groups:
  - name: swarm
    count: 100
    target: [100000, 0]
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 10}
"""
LONG_RUN_STEPS = 100000


def _default_sigint():
    # A shell that starts CI in the background leaves SIGINT ignored, and Python then keeps
    # it ignored: give the child the default disposition so Python installs its handler.
    signal.signal(signal.SIGINT, signal.SIG_DFL)
