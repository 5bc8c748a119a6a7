#!/usr/bin/env bash
# What the sweep tests need beyond the package: pandas and pyarrow (the results tables) and
# Dask distributed (the cluster executor; tests/python/sweeps/test_sweep_dask.py starts a real
# scheduler and workers). The same as `pip install ".[sweep,dask]"`.
set -euo pipefail
"${PYTHON:-python3}" -m pip install --quiet "dask[distributed]>=2023.1" "pandas>=1.5" "pyarrow>=10"
"${PYTHON:-python3}" -c "import distributed, pandas, pyarrow"
