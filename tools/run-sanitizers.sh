#!/usr/bin/env bash
# Builds and runs the whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (build-asan/) and ThreadSanitizer (build-tsan/). Takes about 20 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
for kind in address thread; do
  dir="build-${kind/address/asan}"
  dir="${dir/thread/tsan}"
  echo "=== $kind sanitizer: building in $dir (log in $dir.log) ==="
  BUILD_DIR="$dir" tools/build.sh -DMCA_SANITIZE="$kind" -DMCA_BUILD_BENCHMARKS=OFF > "$dir.log" 2>&1 || { tail -50 "$dir.log"; exit 1; }
  (cd "$dir" && TSAN_OPTIONS="suppressions=$PWD/../tests/tsan.supp halt_on_error=0" \
     UBSAN_OPTIONS="print_stacktrace=1" ctest --output-on-failure -j "$(nproc)" --timeout 900)
done
