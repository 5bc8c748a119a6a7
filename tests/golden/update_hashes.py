#!/usr/bin/env python3
"""Golden trajectory hashes of the paper's three scenarios (tests/golden/paper_hashes.json).

    python tests/golden/update_hashes.py            # regenerate the file (threads=1)
    python tests/golden/update_hashes.py --print    # print the hashes as JSON, write nothing
    python tests/golden/update_hashes.py --check    # exit 1 if they differ from the file

A hash is the sha256 of the recorded positions (frames x robots x 2, float64, little-endian,
C order) of a run of the whole ``world.duration`` at the scenario's own seed (0), with no
early stop when every robot has arrived. tests/python/test_determinism.py compares against
the file; docs/determinism.md says when regenerating is legitimate (an intended change of
the dynamics), and when it is not (to hide a difference between thread counts or processes).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import platform
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).resolve().with_name("paper_hashes.json")
SCENARIOS = ("paper-wall", "paper-corridor", "paper-c-shape")


def platform_tag() -> str:
    """What the hashes are promised for: this build on this kind of machine."""
    return f"{platform.system()}-{platform.machine()}"


def trajectory_hash(name: str, threads: int) -> dict:
    """The hash and the shape of one paper scenario's trajectory."""
    import numpy as np

    import swarmnav

    scenario = swarmnav.load_scenario(REPO / "scenarios" / f"{name}.yaml")
    result = swarmnav.run(scenario, threads=threads, progress=False, stop_when_arrived=False)
    positions = np.ascontiguousarray(result.positions, dtype="<f8")
    return {
        "sha256": hashlib.sha256(positions.tobytes()).hexdigest(),
        "frames": int(positions.shape[0]),
        "robots": int(positions.shape[1]),
        "steps": int(result.metrics["steps"]),
        "seed": int(scenario.world.seed),
    }


def compute(threads: int = 1) -> dict:
    return {name: trajectory_hash(name, threads) for name in SCENARIOS}


def document(hashes: dict) -> dict:
    return {
        "about": "sha256 of the float64 positions of each paper scenario run for its whole duration at seed 0; "
        "regenerate with `python tests/golden/update_hashes.py` only after an intended change of the "
        "dynamics (see docs/determinism.md)",
        "platform": platform_tag(),
        "scenarios": hashes,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1, help="engine threads (default 1)")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--print", action="store_true", help="print the hashes as JSON, write nothing")
    group.add_argument("--check", action="store_true", help="compare with the file, write nothing")
    args = parser.parse_args(argv)
    hashes = compute(args.threads)
    if args.print:
        print(json.dumps(hashes, sort_keys=True))
        return 0
    if args.check:
        golden = json.loads(GOLDEN.read_text())["scenarios"]
        bad = [name for name in SCENARIOS if golden.get(name) != hashes[name]]
        for name in bad:
            print(f"{name}: {golden.get(name)} != {hashes[name]}", file=sys.stderr)
        return 1 if bad else 0
    GOLDEN.write_text(json.dumps(document(hashes), indent=2, sort_keys=False) + "\n")
    print(f"wrote {GOLDEN.relative_to(REPO)}")
    for name, h in hashes.items():
        print(f"  {name}: {h['sha256'][:16]}... ({h['frames']} frames x {h['robots']} robots)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
