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
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-tools
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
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
# The Node packages of tests/node (versions pinned by its package-lock.json): installed when
# node_modules is missing, and again whenever the lock file changed since the last install
# (node_modules/.mcakit-lock-stamp holds a copy of the lock it was installed from).
root="$(cd "$(dirname "$0")/.." && pwd)"
node_dir="$root/tests/node"
if [ -f "$node_dir/package-lock.json" ] &&
   ! cmp -s "$node_dir/package-lock.json" "$node_dir/node_modules/.mcakit-lock-stamp"; then
  echo "setup: npm ci in tests/node"
  if (cd "$node_dir" && npm ci --no-audit --no-fund --loglevel=error); then
    cp "$node_dir/package-lock.json" "$node_dir/node_modules/.mcakit-lock-stamp"
  else
    echo "setup: warning: npm ci in tests/node failed (no network?); the Node client tests fail until it works"
  fi
fi
