#!/usr/bin/env bash
# Installs the Debian 12 packages mcakit needs; idempotent (installs only what is missing,
# runs 'apt-get update' once, and only when something is missing).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libopencv-dev libyaml-cpp-dev libboost-dev libboost-program-options-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  opencv-doc graphviz
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "setup: installing ${missing[*]}"
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
