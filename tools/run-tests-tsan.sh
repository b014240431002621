#!/usr/bin/env bash
# Builds the suite with ThreadSanitizer in build-tsan/ and runs it through ctest: every test,
# or those ctest arguments select (CI: `-L threads`, the binaries that start threads: loops on
# the real clock, the live server, the recorder, DDS, launch, device drivers, the cameras, the
# grasp parts). Any report fails the test that printed it (TSan's exit code 66);
# tests/tsan.supp silences only third-party libraries that are not built with TSan (GDAL and
# TBB inside OpenCV, GStreamer and GLib, Cyclone DDS). Time bounds and children's memory
# limits scale by the build's slowdown factor (tests/support/slowdown.h).
# CI runs it with -L threads after tools/run-tests-asan.sh; tools/run-sanitizers.sh runs the
# whole suite under both.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
echo "building with ThreadSanitizer (log in build-tsan.log) ..."
BUILD_DIR=build-tsan tools/build.sh -DMCA_SANITIZE=thread -DMCA_BUILD_BENCHMARKS=OFF > build-tsan.log 2>&1 || {
  tail -80 build-tsan.log; exit 1; }
cd build-tsan
TSAN_OPTIONS="suppressions=$PWD/../tests/tsan.supp:halt_on_error=0:exitcode=66" UBSAN_OPTIONS="print_stacktrace=1" \
  ../tools/ctest-all-run.sh --output-on-failure -j "$(nproc)" --timeout 5400 "$@"
