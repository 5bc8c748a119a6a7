"""Determinism pinned (issue 7): the paper scenarios' trajectories are bit-identical across
1, 2 and 4 threads, across separate processes, and equal to the golden hashes of
tests/golden/paper_hashes.json (this build on this platform). docs/determinism.md says what
is and is not promised beyond that.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import swarmnav
from swarmnav.scenario import parse_scenario

REPO = Path(__file__).resolve().parents[3]
SCRIPT = REPO / "tests" / "golden" / "update_hashes.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("update_hashes", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


golden_script = _load_script()
GOLDEN = json.loads(golden_script.GOLDEN.read_text())
SCENARIOS = golden_script.SCENARIOS

REGENERATE = (
    "Regenerate the golden hashes with `python tests/golden/update_hashes.py` (and commit the file, saying "
    "why) ONLY when the trajectories were meant to change: a change of the controller, its default "
    "parameters, the integration or sensing in the engine, or the paper scenario files; or a new "
    "platform or compiler (docs/determinism.md). Never regenerate to make a difference between thread "
    "counts or between processes go away: those must be equal bit for bit, and a difference is a bug."
)


@functools.lru_cache(maxsize=None)
def hashes(threads: int) -> dict:
    return golden_script.compute(threads)


def test_golden_file_covers_the_three_paper_scenarios():
    assert set(GOLDEN["scenarios"]) == set(SCENARIOS) == {"paper-wall", "paper-corridor", "paper-c-shape"}
    for h in GOLDEN["scenarios"].values():
        assert len(h["sha256"]) == 64 and h["seed"] == 0 and h["frames"] == h["steps"] + 1


@pytest.mark.parametrize("name", SCENARIOS)
def test_trajectory_matches_the_golden_hash(name):
    if GOLDEN["platform"] != golden_script.platform_tag():
        pytest.skip(f"golden hashes were made on {GOLDEN['platform']}, this is {golden_script.platform_tag()}: "
                    "bit-identical results are promised only on the same platform and build")
    got, want = hashes(1)[name], GOLDEN["scenarios"][name]
    assert got == want, f"{name}: the trajectory at threads=1 is {got}, the golden file says {want}. {REGENERATE}"


@pytest.mark.parametrize("threads", [2, 4])
@pytest.mark.parametrize("name", SCENARIOS)
def test_same_trajectory_on_any_thread_count(name, threads):
    assert hashes(threads)[name] == hashes(1)[name], (
        f"{name}: threads={threads} gives another trajectory than threads=1. This is a determinism bug "
        "(an order- or thread-dependent sum, a race, or uninitialised memory), not a reason to regenerate."
    )


def test_same_trajectories_in_two_separate_processes():
    procs = [subprocess.Popen([sys.executable, str(SCRIPT), "--print", "--threads", str(threads)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
             for threads in (1, 2)]  # fmt: skip
    runs = []
    for proc in procs:
        stdout, stderr = proc.communicate(timeout=300)
        assert proc.returncode == 0, stderr
        runs.append(json.loads(stdout.splitlines()[-1]))
    assert runs[0] == runs[1] == hashes(1), (
        "another process computed other trajectories (address-dependent order, uninitialised memory or "
        "a seed that does not come from the scenario). This is a determinism bug, not a reason to regenerate."
    )


def test_check_mode_of_the_script_agrees():
    if GOLDEN["platform"] != golden_script.platform_tag():
        pytest.skip("golden hashes were made on another platform")
    assert golden_script.main(["--check"]) == 0


# --- seeds come from the scenario, and only from it --------------------------------------------

JITTERED = {"name": "jittered", "world": {"duration": 3, "seed": 0},
            "groups": [{"name": "a", "count": 6, "target": [15, 0],
                        "start": {"grid": {"center": [0, 0], "spacing": 2.0, "columns": 3}, "jitter": 0.4}},
                       {"name": "b", "count": 5, "target": [-15, 0],
                        "start": {"random": {"center": [0, 10], "size": [8, 4], "min_separation": 1.0}}}]}  # fmt: skip


def _trajectory_hash(seed: int, threads: int) -> str:
    doc = json.loads(json.dumps(JITTERED))
    doc["world"]["seed"] = seed
    r = swarmnav.run(parse_scenario(doc), threads=threads, progress=False, stop_when_arrived=False)
    return hashlib.sha256(np.ascontiguousarray(r.positions, dtype="<f8").tobytes()).hexdigest()


def test_the_seed_fixes_every_random_choice():
    first = _trajectory_hash(0, 1)
    assert _trajectory_hash(0, 1) == first  # nothing random but the scenario's seed ...
    assert _trajectory_hash(0, 2) == first  # ... and no thread count changes it
    assert _trajectory_hash(1, 1) != first  # while another seed gives other start positions
