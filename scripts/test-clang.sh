#!/usr/bin/env bash
# The whole test suite built with Clang (Debian 12's clang 14) instead of GCC, into build-clang/
# (or $PHOTIC_BUILD_DIR): installs what is missing (clang too), builds, runs every test. As root
# on a fresh machine, like scripts/test.sh; CI runs that one (GCC) only.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh" clang
export PHOTIC_BUILD_DIR="${PHOTIC_BUILD_DIR:-$root/build-clang}"
CXX=clang++ bash "$root/scripts/build.sh" -DPHOTIC_BUILD_TESTS=ON
cd "$PHOTIC_BUILD_DIR"
ctest --output-on-failure -j"$(nproc)"
