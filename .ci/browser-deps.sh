#!/usr/bin/env bash
# Installs what the picture tests need, so that none of them is skipped in CI:
#   - Debian's `chromium` and Playwright for Python, for tests/python/pictures/test_replay_browser.py
#     (Playwright drives the Debian browser through executable_path; its own browser
#     download is never used);
#   - Debian's `ffmpeg`, for the MP4 animation test in tests/python/pictures/test_pictures.py.
# Safe to run again: whatever is already there is left alone.
# After it, run pytest with SWARMNAV_REQUIRE_BROWSER=1 so a missing browser fails, not skips.
set -euo pipefail

PYTHON="${PYTHON:-python}"
need=()
command -v chromium >/dev/null 2>&1 || need+=(chromium)
command -v ffmpeg >/dev/null 2>&1 || need+=(ffmpeg)
if [ "${#need[@]}" -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${need[@]}" fonts-dejavu-core >/dev/null
fi
"$PYTHON" -c "import playwright.sync_api" 2>/dev/null || "$PYTHON" -m pip install --quiet --disable-pip-version-check "playwright>=1.40"

echo "browser-deps: $(chromium --version 2>/dev/null | head -n1 || echo 'no chromium'); " \
     "playwright $("$PYTHON" -c 'from importlib.metadata import version; print(version("playwright"))'); " \
     "$(ffmpeg -version 2>/dev/null | head -n1 | cut -d' ' -f1-3 || echo 'no ffmpeg')"
