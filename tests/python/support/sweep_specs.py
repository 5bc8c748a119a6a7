"""Sweep specs and helpers the sweep and CLI tests share: small fast sweeps on open-field."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from swarmnav.sweeps import JOURNAL

REPO = Path(__file__).resolve().parents[3]
SCENARIOS = REPO / "scenarios"
OPEN = str(SCENARIOS / "open-field.yaml")
# Runs that arrive (success) in about 16 s of simulated time, a few ms of engine time.
FAST = {"world.duration": 30}
TIMING = ["wall_time", "task_time"]


def spec_doc(**extra) -> dict:
    doc = {"scenarios": [OPEN], "seeds": 2, "overrides": dict(FAST)}
    doc.update(extra)
    return doc


def env() -> dict:
    e = dict(os.environ, MPLBACKEND="Agg")
    e.pop("PYTHONWARNINGS", None)
    return e


def cli(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "swarmnav", *args], cwd=cwd, env=env(), capture_output=True,
                          text=True, timeout=timeout)


def journal_lines(out: Path) -> list:
    path = out / JOURNAL
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()] if path.is_file() else []


def comparable(df):
    return df.drop(columns=TIMING).reset_index(drop=True)


def write_spec(path: Path, doc: dict) -> Path:
    path.write_text(json.dumps(doc))  # JSON is YAML
    return path
