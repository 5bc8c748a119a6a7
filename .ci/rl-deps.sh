#!/usr/bin/env bash
# What the environment tests need beyond the package: PettingZoo and Gymnasium (their API test
# helpers run in tests/python/test_envs.py). The same as `pip install ".[rl]"`.
set -euo pipefail
"${PYTHON:-python3}" -m pip install --quiet "pettingzoo>=1.24" "gymnasium>=0.29"
"${PYTHON:-python3}" -c "import pettingzoo.test, gymnasium.utils.env_checker"
