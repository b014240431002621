#!/usr/bin/env bash
# Builds and runs every benchmark in tests/bench; each prints ratios against a floor
# measured in the same run. Takes about a minute (the loop latency part 20 s).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh > build.log 2>&1 || { tail -50 build.log; exit 1; }
for b in build/tests/bench/bench_*; do
  echo "=== $(basename "$b") ==="
  "$b" "$@"
done
