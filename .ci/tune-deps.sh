#!/usr/bin/env bash
# What the tuning tests need beyond the package: optuna (the study and its SQLite storage) on
# top of the sweep machinery. The same as `pip install ".[tune]"`.
set -euo pipefail
"${PYTHON:-python3}" -m pip install --quiet "optuna>=3.4" "pandas>=1.5" "pyarrow>=10"
"${PYTHON:-python3}" -c "import optuna, pandas, pyarrow"
