#!/usr/bin/env bash
# photic vs VTK 9.1 on the same scenes: installs what is missing (as root), then runs
# bench/compare_vtk.py under xvfb-run with Debian's /usr/bin/python3 (the one VTK's bindings
# are built for; the python3 first on the PATH may be another interpreter).
#
#   bash bench/run_vtk_compare.sh [--size 1024] [--runs 3] [--mappers raycast,zsweep,pt]
#                                 [--scenes torus64,oxygen_post,torso | all] [--out DIR]
#
# Environment: PHOTIC (the photic binary; default build/cli/photic), PHOTIC_DATASETS_DIR (the
# shared data sets; default ../shared/datasets beside the repository).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$here")

packages=(python3-vtk9 xvfb xauth python3-numpy python3-pil fonts-dejavu-core)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [ "$(id -u)" -ne 0 ]; then
    echo "run_vtk_compare.sh: missing Debian packages: ${missing[*]} (run as root to install them)" >&2
    exit 2
  fi
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  if ! apt-get install -y "${missing[@]}"; then
    apt-get update
    apt-get install -y "${missing[@]}"
  fi
fi

photic=${PHOTIC:-$repo/build/cli/photic}
if [ ! -x "$photic" ]; then
  echo "building photic"
  cmake --build "$repo/build" -j2 --target photic
fi

# -a: a free display number (other developers may run xvfb-run at the same time).
exec xvfb-run -a -s "-screen 0 1280x1024x24" /usr/bin/python3 "$here/compare_vtk.py" --photic "$photic" "$@"
