#!/usr/bin/env bash
# tools/soak.sh DURATION_S [CSV]: the DSACON32 hand loop (config/grasp_dsacon.yaml) on the real
# clock against build/tools/dsacon32_sim disconnecting every 5 s (every 1000th frame at 200 Hz),
# for DURATION_S seconds of wall time, then stopped with SIGINT (it must exit 0 with its summary).
# Samples RSS (kB), open file descriptors and threads of the part every second into CSV
# (default out/soak.csv) and fails when any of them grows after the warm-up (the first
# quarter, at least 10 s): RSS by more than 1 MiB, fds or threads by more than one (a
# reconnect holds a socket briefly). Not part of ctest. Needs a build in build/.
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:?usage: tools/soak.sh DURATION_S [CSV]}
csv=${2:-out/soak.csv}
mkdir -p "$(dirname "$csv")"
tmp=$(mktemp -d)
sim_pid=""; part_pid=""
cleanup() {
  [ -n "$part_pid" ] && kill "$part_pid" 2>/dev/null || true
  [ -n "$sim_pid" ] && kill "$sim_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  cp "$tmp/part.log" "${csv%.csv}.part.log" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

mkfifo "$tmp/sim.out"
build/tools/dsacon32_sim --port 0 --fault disconnect --fault-every 1000 > "$tmp/sim.out" &
sim_pid=$!
exec 3< "$tmp/sim.out"
read -r line <&3   # "dsacon32_sim: serving on tcp:127.0.0.1:PORT" - its readiness line
address=${line##* }
case "$address" in tcp:*) ;; *) echo "soak: simulator said: $line" >&2; exit 1 ;; esac
cat <&3 > "$tmp/sim.log" &

mkfifo "$tmp/part.err"
build/tools/mca run config/grasp_dsacon.yaml \
  --set hand.tactile.address="$address" --set hand.heatmap.output_dir="$tmp/hm" \
  > "$tmp/part.out" 2> "$tmp/part.err" &
part_pid=$!
exec 4< "$tmp/part.err"
while read -r line <&4; do   # wait for the readiness line, never a fixed delay
  echo "$line" >> "$tmp/part.log"
  [ "$line" = "mca: running" ] && break
done
[ "$line" = "mca: running" ] || { echo "soak: the part did not start:" >&2; cat "$tmp/part.log" >&2; exit 1; }
cat <&4 >> "$tmp/part.log" &

echo "t_s,rss_kb,fds,threads" > "$csv"
start=$SECONDS
while ((SECONDS - start < duration)); do   # until SIGINT: the part runs as long as we sample
  sleep 1
  status=$(cat /proc/$part_pid/status 2>/dev/null) || { echo "soak: the part ended early" >&2; cat "$tmp/part.log" >&2; exit 1; }
  rss=$(awk '/^VmRSS:/ {print $2}' <<< "$status")
  threads=$(awk '/^Threads:/ {print $2}' <<< "$status")
  fds=$(ls /proc/$part_pid/fd | wc -l)
  echo "$((SECONDS - start)),$rss,$fds,$threads" >> "$csv"
done
kill -INT "$part_pid"
rc=0; wait "$part_pid" || rc=$?
part_pid=""
kill -TERM "$sim_pid"; wait "$sim_pid" || true; sim_pid=""
grep -E "i/o health|hand.tactile:|hand.heatmap:" "$tmp/part.out" || true
echo "part exit code $rc"

warm=$((duration / 4)); [ "$warm" -lt 10 ] && warm=10
awk -F, -v warm="$warm" '
  NR == 1 { next }
  $1 <= warm { next }
  first == 0 { first = 1; r0 = $2; f0 = $3; h0 = $4; rmax = $2; fmax = $3; hmax = $4; rmin = $2 }
  { if ($2 > rmax) rmax = $2; if ($2 < rmin) rmin = $2; if ($3 > fmax) fmax = $3; if ($4 > hmax) hmax = $4; n++;
    rl = $2; fl = $3; hl = $4 }
  END {
    if (!first) { print "soak: too short for a warm-up of " warm " s"; exit 1 }
    printf "after %d s warm-up, %d samples: rss %d..%d kB (first %d, last %d), fds first %d max %d last %d, threads first %d max %d last %d\n",
           warm, n, rmin, rmax, r0, rl, f0, fmax, fl, h0, hmax, hl
    bad = 0
    if (rl - r0 > 1024) { print "soak: FAIL: RSS grew by " (rl - r0) " kB"; bad = 1 }
    if (fl > f0 + 1) { print "soak: FAIL: file descriptors grew from " f0 " to " fl; bad = 1 }
    if (hl > h0 + 1 || hmax > h0 + 1) { print "soak: FAIL: threads grew from " h0 " to " hmax; bad = 1 }
    exit bad
  }' "$csv"
[ "$rc" -eq 0 ] || { echo "soak: FAIL: the part exited with $rc" >&2; exit 1; }
echo "soak: OK ($csv)"
