#!/usr/bin/env bash
# Fresh Debian 12, as root: install what is missing, build, and run the main job on the
# default shipped data.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh" -DPHOTIC_BUILD_TESTS=OFF
"${PHOTIC_BUILD_DIR:-$root/build}/cli/photic" info "$root/datasets/meshes/torus_grid13.off"
"${PHOTIC_BUILD_DIR:-$root/build}/cli/photic" render "$root/datasets/scenes/torus.json" -o torus.png --stats
