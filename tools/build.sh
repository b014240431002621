#!/usr/bin/env bash
# Configures and builds mcakit into build/ (Release). Extra arguments go to cmake, e.g.
#   tools/build.sh -DMCA_SANITIZE=address      (use BUILD_DIR=build-asan to keep both)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@" > "$build_dir.cmake.log" 2>&1 || {
  cat "$build_dir.cmake.log"; exit 1; }
cmake --build "$build_dir" -j "$(nproc)"
