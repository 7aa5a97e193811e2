#!/usr/bin/env bash
# Fresh Debian 12, as root: install what is missing, build with the tests, run them all.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh" -DPHOTIC_BUILD_TESTS=ON
cd "${PHOTIC_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j"$(nproc)"
