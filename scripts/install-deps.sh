#!/usr/bin/env bash
# Installs the Debian 12 packages photic builds with, only those that are missing. Run as root.
# Extra packages to install alongside may be given as arguments (scripts/test-clang.sh: clang).
set -euo pipefail
packages=(
  g++ gcc cmake make pkg-config python3
  libtet1.5-dev libcgal-dev libembree-dev libglm-dev libopenimageio-dev libpng-dev libtbb-dev
  nlohmann-json3-dev libcli11-dev zlib1g-dev libgtest-dev libgmock-dev libbenchmark-dev
  fonts-dejavu-core
  libopenmpi-dev openmpi-bin
  "$@"
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: must run as root to install packages" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
