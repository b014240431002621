#!/usr/bin/env bash
# Instructions (callgrind) and D1 cache lines missed (cachegrind) per module step of the
# benchmark chain (tests/bench/chain_driver.cpp), for the floor and mcakit: counts, not
# seconds, so the figures repeat on a busy machine. Usage: tools/count-step-instructions.sh [N]
# (default 100; the cache figure always uses N = 1000, whose footprint exceeds L1).
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-100}"
command -v valgrind >/dev/null || { echo "count-step-instructions: needs valgrind (apt-get install valgrind)" >&2; exit 1; }
[ -x build/tests/bench/chain_driver ] || { tools/setup.sh >/dev/null; tools/build.sh > build.log 2>&1 || { tail -50 build.log; exit 1; }; }
drv=build/tests/bench/chain_driver
instr() {  # mode n cycles -> total instructions
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$drv" "$1" "$2" "$3" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
d1() {  # mode n cycles -> D1 misses
  valgrind --tool=cachegrind --cache-sim=yes --cachegrind-out-file=/dev/null "$drv" "$1" "$2" "$3" 2>&1 |
    sed -n 's/.*D1  misses: *\([0-9,]*\).*/\1/p' | tr -d ,
}
printf '%-8s %22s %26s\n' mode "instr/step (N=$n)" "D1 lines/step (N=1000)"
for mode in floor off sampled set; do
  a=$(instr "$mode" "$n" 1000); b=$(instr "$mode" "$n" 3000)
  c=$(d1 "$mode" 1000 300); d=$(d1 "$mode" 1000 900)
  awk -v m="$mode" -v a="$a" -v b="$b" -v n="$n" -v c="$c" -v d="$d" \
    'BEGIN { printf "%-8s %22.1f %26.2f\n", m, (b - a) / (2000 * (n + 1)), (d - c) / (600 * 1001) }'
done
