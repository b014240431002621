#!/usr/bin/env bash
# tools/build-progress.sh: a line per ten percent of make's and ninja's progress, every input
# line in the log. Exit 0 when it holds.
set -uo pipefail
tool="$1/tools/build-progress.sh"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
fail=0
got=$(printf '[  1%%] a\n[  5%%] b\nwarning: x\n[ 12%%] c\n[ 11%%] d\n[ 35%%] e\n[100%%] f\n' | "$tool" "$log" | sed -E 's/ \([0-9]+ s\)$//')
want=$'build: 10%\nbuild: 30%\nbuild: 100%'
[ "$got" = "$want" ] || { echo "make progress: got '$got', want '$want'"; fail=1; }
[ "$(wc -l < "$log")" -eq 7 ] || { echo "the log holds $(wc -l < "$log") lines, not 7"; fail=1; }
got=$(printf '[1/40] a\n[4/40] b\n[21/40] c\n[40/40] d\n' | "$tool" "$log" | sed -E 's/ \([0-9]+ s\)$//')
want=$'build: 10%\nbuild: 50%\nbuild: 100%'
[ "$got" = "$want" ] || { echo "ninja progress: got '$got', want '$want'"; fail=1; }
exit $fail
