#!/usr/bin/env bash
# CI: the C++ core and the GoogleTest suite built with AddressSanitizer and
# UndefinedBehaviorSanitizer (-fno-sanitize-recover=all: the first finding fails the test),
# then ctest. Build folder: build/sanitize. Usage: .ci/sanitize.sh [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
# Leaks and stack use after return count too; the first report of either sanitizer fails the test.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:detect_stack_use_after_return=1:strict_init_order=1:check_initialization_order=1:abort_on_error=0:detect_odr_violation=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
make sanitize JOBS="${1:-${JOBS:-2}}"
