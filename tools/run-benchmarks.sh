#!/usr/bin/env bash
# Builds and runs every benchmark in tests/bench; each prints ratios against a floor
# measured in the same run and exits 1 when one of its targets is missed or a targeted line's
# spread is too wide to judge (tests/bench/judgement.h). bench_live runs
# twice: as is, and placed as a deployed real-time part runs (--realtime --isolate --busy).
# Takes about ten minutes. Exits 1 when any benchmark missed a target or could not judge one.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh > build.log 2>&1 || { tail -50 build.log; exit 1; }
missed=""
run() {
  echo "=== $* ==="
  "$@" || missed="$missed $(basename "$1")"
}
for b in build/tests/bench/bench_*; do
  run "$b" "$@"
  if [ "$(basename "$b")" = bench_live ]; then run "$b" --realtime --isolate --busy "$@"; fi
done
if [ -n "$missed" ]; then
  echo "targets missed or too wide to judge (or a run failed) in:$missed"
  exit 1
fi
