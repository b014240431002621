#!/usr/bin/env bash
# Runs ctest with the given arguments (in the current build directory) and fails when a test
# did not run. No test of mcakit skips itself; GoogleTest reports the tests of a suite whose
# SetUpTestSuite failed as skipped, and ctest counts a skipped test as not failed, so a suite
# whose setup broke (a child failing under a sanitizer, say) would pass unseen.
#   tools/ctest-all-run.sh [CTEST_ARGS...]
set -uo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
ctest "$@" 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
if grep -q "The following tests did not run" "$log"; then
  echo "ctest-all-run: the tests listed as not run count as failed (a skip here means a suite's setup failed; see its output above)" >&2
  [ "$rc" -ne 0 ] || rc=1
fi
exit "$rc"
