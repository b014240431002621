#!/usr/bin/env bash
# Builds and runs the whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (build-asan/, tools/run-tests-asan.sh) and ThreadSanitizer (build-tsan/,
# tools/run-tests-tsan.sh), one after the other.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/run-tests-asan.sh
tools/run-tests-tsan.sh
