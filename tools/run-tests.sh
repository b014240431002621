#!/usr/bin/env bash
# Quick start 2: set up, build and run the whole test suite through ctest.
# Benchmarks are not part of it: run tools/run-benchmarks.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
echo "building (log in build.log) ..."
tools/build.sh > build.log 2>&1 || { tail -80 build.log; exit 1; }
cd build
ctest --output-on-failure -j "$(nproc)" --timeout 600
