#!/usr/bin/env bash
# Quick start 2: set up, build and run the whole test suite through ctest.
# Benchmarks are not part of it: run tools/run-benchmarks.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh  # a line every ten percent; the compiler's output in build.build.log
cd build
../tools/ctest-all-run.sh --output-on-failure -j "$(nproc)" --timeout 600
