#!/usr/bin/env bash
# Installs the Debian 12 packages mcakit needs; idempotent (installs only what is missing,
# runs 'apt-get update' once, and only when something is missing).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libopencv-dev libyaml-cpp-dev libboost-dev libboost-program-options-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  opencv-doc graphviz
  libzstd-dev liblz4-dev nlohmann-json3-dev
  cyclonedds-dev cyclonedds-tools
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm for the independent MCAP reader test (tests/node); a machine that already has
# node and npm (e.g. from nodesource) keeps them.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then missing+=(nodejs npm); fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
else
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# The Node packages of tests/node (versions pinned by its package-lock.json).
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ -f "$root/tests/node/package-lock.json" ] && [ ! -d "$root/tests/node/node_modules" ]; then
  echo "setup: npm ci in tests/node"
  (cd "$root/tests/node" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "setup: warning: npm ci in tests/node failed (no network?); the Node reader tests fail until it works"
fi
