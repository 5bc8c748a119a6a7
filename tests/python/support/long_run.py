"""A run long enough to interrupt, for the Ctrl-C and folder-lock tests: a million steps of 100
robots, some 20 s of work on two threads of this machine (at 100,000 steps it took 2 s, and a
signal sent a second in could find the run already done)."""
from __future__ import annotations

LONG_RUN = """\
name: long-open-run
description: 100 robots head for a target 100 km away; a million steps if nobody stops them
world: {dt: 0.03, duration: 30000, seed: 0, record_every: 100}
groups:
  - name: swarm
    count: 100
    target: [100000, 0]
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 10}
"""
LONG_RUN_STEPS = 1000000
LONG_RUN_RECORD_EVERY = 100
