#!/usr/bin/env bash
# The test of this example (ctest examples.two_loops): runs the part for 2 s of virtual time,
# traces what the fast loop sees and checks it.
#   check.sh PATH/TO/example_two_loops
set -euo pipefail
exe="$1"
csv="$(mktemp)"; trap 'rm -f "$csv"' EXIT
"$exe" --sim-clock --duration 2s --trace "$csv" \
  --probe follower.trajectory.ci.target --probe follower.axis.so.position
# Columns: time_s, cycle, target (as the follower sees it), position. One row per 1 ms cycle.
awk -F, '
  NR == 1 { next }
  { rows++; last_t = $1; last_pos = $4; last_target = $3 }
  !first_04 && $3 == 0.4 { first_04 = $1 }
  !first_m02 && $3 == -0.2 { first_m02 = $1 }
  END {
    ok = 1
    if (rows != 2000) { print "FAIL: " rows " fast cycles in 2 s, expected 2000"; ok = 0 }
    # The planner writes 0.4 at t = 0 and -0.2 at t = 1 s. Both loops are due then; the
    # fast one (higher priority) runs first, so it takes the new value from the mailbox at
    # the start of its next cycle, 1 ms later.
    if (first_04 != "0.001") { print "FAIL: target 0.4 first seen at t = " first_04 " s, expected 0.001"; ok = 0 }
    if (first_m02 != "1.001") { print "FAIL: target -0.2 first seen at t = " first_m02 " s, expected 1.001"; ok = 0 }
    d = last_pos - (-0.2); if (d < 0) d = -d
    if (d > 0.001) { print "FAIL: the axis ends at " last_pos " m, not within 1 mm of -0.2"; ok = 0 }
    if (!ok) exit 1
    print "two_loops: target seen at 0.001 s and 1.001 s; the axis ends at " last_pos " m (target " last_target " m)"
  }' "$csv"
