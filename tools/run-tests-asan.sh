#!/usr/bin/env bash
# Builds the suite with AddressSanitizer + UndefinedBehaviorSanitizer (any finding is fatal:
# -fno-sanitize-recover=all) in build-asan/ and runs it through ctest. CI runs it after
# tools/run-tests.sh; tools/run-sanitizers.sh adds ThreadSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
echo "building with ASan+UBSan (log in build-asan.log) ..."
BUILD_DIR=build-asan tools/build.sh -DMCA_SANITIZE=address -DMCA_BUILD_BENCHMARKS=OFF > build-asan.log 2>&1 || {
  tail -80 build-asan.log; exit 1; }
cd build-asan
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  ../tools/ctest-all-run.sh --output-on-failure -j "$(nproc)" --timeout 900
