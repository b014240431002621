#!/usr/bin/env bash
# Condenses a build's output into a line every ten percent: reads the compiler's lines on
# stdin, appends them all to LOG, and prints "build: 40% (95 s)" each time the progress of make
# ("[ 42%] ...") or ninja ("[12/345] ...") passes the next ten percent.
#   cmake --build build 2>&1 | tools/build-progress.sh build.build.log
set -uo pipefail
log="${1:?usage: build-progress.sh LOG}"
: > "$log"
last=0 start=$SECONDS
while IFS= read -r line; do
  printf '%s\n' "$line" >> "$log"
  if [[ $line =~ ^\[\ *([0-9]+)%\] ]]; then
    pct=${BASH_REMATCH[1]}
  elif [[ $line =~ ^\[([0-9]+)/([0-9]+)\] ]]; then
    pct=$((100 * BASH_REMATCH[1] / BASH_REMATCH[2]))
  else
    continue
  fi
  step=$((pct / 10 * 10))
  if [ "$step" -gt "$last" ]; then
    last=$step
    echo "build: $step% ($((SECONDS - start)) s)"
  fi
done
