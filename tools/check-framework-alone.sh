#!/usr/bin/env bash
# Builds the core library alone (-DMCAKIT_FRAMEWORK_ONLY=ON) in build-core/ and runs its own
# tests, then checks that nothing of it touched a feature's or module's dependency: no
# compiled file of the core included a header of Boost, nlohmann-json, zstd, lz4, Cyclone DDS,
# OpenCV or Eigen (read from the compiler's own dependency files), and libmcakit links none of
# their libraries. CI runs it; it needs only a compiler, CMake, yaml-cpp and GoogleTest.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${BUILD_DIR:-build-core}"
echo "framework alone: configuring and building in $dir/ ..."
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DMCAKIT_FRAMEWORK_ONLY=ON > "$dir.cmake.log" 2>&1 || {
  cat "$dir.cmake.log"; exit 1; }
cmake --build "$dir" -j "$(nproc)" > "$dir.log" 2>&1 || { tail -40 "$dir.log"; exit 1; }
forbidden='/(boost|nlohmann|zstd|lz4|dds|ddsc|opencv4?|eigen3)/|/zstd\.h|/lz4[a-z]*\.h'
deps=$(find "$dir/framework" -name '*.d' -o -name 'compiler_depend.make' | xargs cat 2>/dev/null | grep -E "$forbidden" | sort -u || true)
if [ -n "$deps" ]; then
  echo "framework alone: the core includes headers of a feature's dependency:"; echo "$deps" | head -20; exit 1
fi
lib=$(find "$dir/framework" -name 'libmcakit.so' | head -1)
[ -n "$lib" ] || { echo "framework alone: libmcakit.so was not built"; exit 1; }
libs=$(ldd "$lib" | grep -E 'boost|zstd|lz4|ddsc|opencv|nlohmann' || true)
if [ -n "$libs" ]; then echo "framework alone: libmcakit links a feature's library:"; echo "$libs"; exit 1; fi
n_dep=$(find "$dir/framework" -name '*.d' | wc -l)
echo "framework alone: $n_dep compiled files checked, none includes a feature's dependency; libmcakit links none"
cd "$dir"
../tools/ctest-all-run.sh --output-on-failure -j "$(nproc)" --timeout 300
