"""What to do when a tool a test needs is missing from this machine.

Python packages the README installs (``pip install ".[test,sweep,dask]"``) are imported
plainly: without them the tests fail. System tools (Chromium, ffmpeg) come from
.ci/browser-deps.sh, which ``make test`` runs; a test that needs one skips when it is absent,
unless its flag is set (CI sets both), and then it fails.
"""
from __future__ import annotations

import os
from typing import NoReturn

import pytest

#: The flag that turns each tool's skip into a failure.
FLAGS = {"browser": "SWARMNAV_REQUIRE_BROWSER", "ffmpeg": "SWARMNAV_REQUIRE_FFMPEG"}


def missing(tool: str, reason: str) -> NoReturn:
    flag = FLAGS[tool]
    if os.environ.get(flag) == "1":
        pytest.fail(f"{reason} ({flag}=1; run .ci/browser-deps.sh)")
    pytest.skip(reason)
