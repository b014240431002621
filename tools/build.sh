#!/usr/bin/env bash
# Configures and builds mcakit into build/ (Release). Extra arguments go to cmake, e.g.
#   tools/build.sh -DMCA_SANITIZE=address      (use BUILD_DIR=build-asan to keep both)
# Says how far the build is, a line every ten percent ("build: 40% (95 s)"); the compiler's
# whole output goes to build.build.log (BUILD_DIR.build.log), whose end is shown on a failure.
# MCA_BUILD_VERBOSE=1 shows the compiler's own lines instead.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
log="$build_dir.build.log"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@" > "$build_dir.cmake.log" 2>&1 || {
  cat "$build_dir.cmake.log"; exit 1; }
if [ -n "${MCA_BUILD_VERBOSE:-}" ]; then
  exec cmake --build "$build_dir" -j "$(nproc)"
fi

echo "build: compiling into $build_dir/ with $(nproc) jobs (a first build takes several minutes; the log: $log)"
if ! cmake --build "$build_dir" -j "$(nproc)" 2>&1 | tools/build-progress.sh "$log"; then
  echo "build: FAILED; the end of $log:"
  tail -40 "$log"
  exit 1
fi
echo "build: done"
