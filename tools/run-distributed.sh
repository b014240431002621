#!/usr/bin/env bash
# The grasp system as two processes over Cyclone DDS: config/hand_part.yaml and
# config/vision_part.yaml, each its own `mca run`, their lines prefixed [hand] / [vision].
# Watches both: when one ends (or Ctrl-C, SIGTERM), the other is stopped with SIGINT, so both
# print their summaries. The network is CYCLONEDDS_URI (default: config/dds/loopback.xml, this
# machine only). `mca launch config/grasp_distributed.yaml` does the same as a supervisor with
# a launch file (required parts, SIGTERM/SIGKILL escalation, respawn). Arguments go to both
# parts (default --duration 6s), e.g.
#   tools/run-distributed.sh --duration 10s
#   SKIP_BUILD=1 tools/run-distributed.sh            (use build/ as it is)
#   SKIP_BUILD=1 MCA=build-asan/tools/mca tools/run-distributed.sh   (another build's mca)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${SKIP_BUILD:-}" ]; then
  tools/setup.sh
  tools/build.sh > build.log 2>&1 || { tail -50 build.log; exit 1; }
fi
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$PWD/config/dds/loopback.xml}"
if [ $# -eq 0 ]; then set -- --duration 6s; fi
mca="${MCA:-build/tools/mca}"
# Ctrl-C in a terminal reaches both children (one process group); a SIGINT/SIGTERM sent to
# this script alone is forwarded.
stop_both() { kill -INT "$hand" "$vision" 2>/dev/null || true; }
trap stop_both INT TERM
"$mca" run config/hand_part.yaml "$@" > >(sed -u 's/^/[hand] /') 2>&1 &
hand=$!
"$mca" run config/vision_part.yaml "$@" > >(sed -u 's/^/[vision] /') 2>&1 &
vision=$!
# The exit code of a child; a wait cut short by the trap is waited again.
code_of() {
  local pid=$1 code
  while :; do
    wait "$pid"
    code=$?
    kill -0 "$pid" 2>/dev/null || return "$code"
  done
}
wait -n "$hand" "$vision" || true   # one ended (or a signal came)
stop_both
rc=0
code_of "$hand" || rc=$?
code_of "$vision" || { c=$?; [ "$rc" -ne 0 ] || rc=$c; }
exit "$rc"
