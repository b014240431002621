#!/usr/bin/env bash
# Quick start 1: set up, build and run the main part on its default (simulated) sensors.
# Arguments go to the part, e.g.  tools/run-part.sh --duration 10s --set axis.trajectory.max_velocity=0.5
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh  # a line every ten percent; the compiler's output in build.build.log
if [ $# -eq 0 ]; then set -- --duration 5s; fi
exec build/parts/grasp_part config/grasp_part.yaml "$@"
