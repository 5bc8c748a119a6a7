"""The limits a scenario must respect: the engine's numeric ranges and the file format's version."""
from __future__ import annotations

SCHEMA_VERSION = 1
#: Coordinates beyond this (m) are rejected: the engine's Box2D works in float32.
COORDINATE_LIMIT = 1.0e6
#: C++ takes integers as 64-bit at most.
INT_LIMIT = 2**63 - 1
#: The engine takes a robot's ray count as a 32-bit int (its range, 3 to 4096, is the engine's check).
INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1
#: The engine counts steps in a 32-bit int.
MAX_STEPS = 2**31 - 1
#: The engine's thread pool takes at most this many threads.
MAX_THREADS = 1024
#: Shapes closer than this (m) touch rather than overlap (absorbs rounding in layouts): the
#: engine's start check (kTouchTolerance, World::checkStart) allows as much, and random placement
#: keeps to it.
OVERLAP_TOLERANCE = 1e-9
