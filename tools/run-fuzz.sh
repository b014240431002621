#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang++, MCA_FUZZ=ON, in build-fuzz/) and runs
# each for SECONDS (default 60) with its seed corpus, one job, nice'd (restarted after a crash
# until the time is used up):
#   tools/run-fuzz.sh [SECONDS] [TARGET...]        (default: every target)
#   MCA_FUZZ_NO_BUILD=1 tools/run-fuzz.sh ...      (skip the build, e.g. for a second run at once)
#   MCA_FUZZ_IGNORE="text|text" tools/run-fuzz.sh  (step over known findings: tests/fuzz/fuzz_util.h)
# Seeds come from tests/fuzz/corpus/<target>/ (read only); new corpus units go to
# build-fuzz/corpus/<target>/. Prints per target the executions, coverage and whether it found
# a crash; new crash, timeout and OOM inputs are copied into tests/fuzz/crashes/<target>/
# (move them to tests/fuzz/pending/<target>/ until the code is fixed, see tests/fuzz/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds="${1:-60}"
shift || true
all=(config scene frames calibration dsacon points image_list mcap live launch)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
build_dir="${FUZZ_BUILD_DIR:-build-fuzz}"

if [ -z "${MCA_FUZZ_NO_BUILD:-}" ]; then
  mkdir -p "$build_dir"
  nice -n 10 cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMCA_FUZZ=ON \
    -DMCA_BUILD_TESTS=OFF -DMCA_BUILD_BENCHMARKS=OFF > "$build_dir.cmake.log" 2>&1 || { cat "$build_dir.cmake.log"; exit 1; }
  nice -n 10 cmake --build "$build_dir" --target fuzz -j "$(nproc)"
fi

status=0
for t in "${targets[@]}"; do
  exe="$build_dir/tests/fuzz/fuzz_$t"
  [ -x "$exe" ] || { echo "$t: no fuzzer $exe (build first)"; status=1; continue; }
  work="$build_dir/corpus/$t"
  art="$build_dir/artifacts/$t"
  log="$build_dir/fuzz-$t.log"
  cwd="$build_dir/fuzz-cwd/$t"  # modules' relative output folders land here
  mkdir -p "$work" "$art" "$cwd"
  rm -f "$art"/crash-* "$art"/timeout-* "$art"/oom-* "$art"/leak-* "$art"/slow-unit-* "$log"
  # libFuzzer stops at the first crash: start it again (new crash inputs kept) until the time
  # is used up; executions add up over the runs, coverage is the last run's
  start=$SECONDS execs=0 cov="" ft="" runs=0
  while [ $((SECONDS - start)) -lt "$seconds" ] && [ $runs -lt 20 ]; do
    runs=$((runs + 1))
    (cd "$cwd" && nice -n 19 "$root/$exe" -timeout=25 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
       -max_total_time=$((seconds - (SECONDS - start))) -artifact_prefix="$root/$art/" "$root/$work" "$root/tests/fuzz/corpus/$t") \
       > "$log.run" 2>&1 || true
    cat "$log.run" >> "$log"
    n=$(sed -nE 's/^stat::number_of_executed_units: ([0-9]+)/\1/p' "$log.run" | tail -1)
    [ -n "$n" ] || n=$(grep -E '^#[0-9]+' "$log.run" | tail -1 | sed -nE 's/^#([0-9]+).*/\1/p')
    execs=$((execs + ${n:-0}))
    last=$(grep -E '^#[0-9]+.* cov: ' "$log.run" | tail -1 || true)
    c=$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<< "$last"); [ -z "$c" ] || cov=$c
    f=$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<< "$last"); [ -z "$f" ] || ft=$f
    grep -qE '^(==[0-9]+== ERROR|SUMMARY|.*FINDING)' "$log.run" || break  # ended without a crash: time is up
  done
  rm -f "$log.run"
  shopt -s nullglob
  found=("$art"/crash-* "$art"/timeout-* "$art"/oom-* "$art"/leak-* "$art"/slow-unit-*)
  shopt -u nullglob
  new=0
  if [ ${#found[@]} -gt 0 ]; then
    mkdir -p "tests/fuzz/crashes/$t"
    for f in "${found[@]}"; do
      case "$(basename "$f")" in slow-unit-*) continue ;; esac
      b=$(basename "$f")
      if [ ! -e "tests/fuzz/crashes/$t/$b" ] && [ ! -e "tests/fuzz/pending/$t/$b" ]; then
        cp "$f" "tests/fuzz/crashes/$t/"
        new=$((new + 1))
      fi
    done
  fi
  crashes=$(find "$art" -maxdepth 1 \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'leak-*' \) | wc -l)
  if [ "$crashes" -gt 0 ]; then verdict="CRASH: $crashes input(s), $new new in tests/fuzz/crashes/$t/"; status=1; else verdict="no crash"; fi
  printf '%-12s %4ss  execs %-10s cov %-6s ft %-6s runs %-2s %s  (log %s)\n' "$t" "$((SECONDS - start))" "$execs" "${cov:-?}" "${ft:-?}" "$runs" "$verdict" "$log"
done
exit $status
