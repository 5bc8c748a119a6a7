#!/usr/bin/env bash
# CI: the thread cases under ThreadSanitizer: the C++ core and the GoogleTest suite built with
# -fsanitize=thread in build/tsan, then the tests that run threads (one world shared between
# threads, the thread pool's determinism). Any data race fails the test (halt_on_error).
# Usage: .ci/tsan.sh [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${1:-${JOBS:-2}}"
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}"
bash scripts/install-system-deps.sh
cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSWARMNAV_TSAN=ON -DSWARMNAV_BUILD_BENCH=OFF
cmake --build build/tsan -j "$JOBS" --target swarmnav_tests
# The Box2D library is not instrumented; its calls happen on one thread at a time.
ctest --test-dir build/tsan --output-on-failure -j "$JOBS" -R "${SWARMNAV_TSAN_TESTS:-SharedWorld|ThreadDeterminism|ThreadPool}"
