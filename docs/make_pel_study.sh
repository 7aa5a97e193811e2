#!/usr/bin/env bash
# The paper's parameter studies (its Figs. 7-9) on the torso: alpha 1/4/8, beta 1/3/5 and
# epsilon 0.01/0.05/0.2 (the scaled test), one row each, the other two at their defaults,
# into docs/pel_parameters.png. Needs a built photic (build/cli/photic) and oiiotool
# (Debian's openimageio-tools) for the labels and the mosaic.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
photic="${PHOTIC:-$root/build/cli/photic}"
scene="$root/datasets/scenes/torso_pel.json"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
frames=()
for row in "alpha 1 4 8" "beta 1 3 5" "epsilon 0.01 0.05 0.2"; do
  set -- $row
  key=$1
  shift
  for value in "$@"; do
    f="$out/${key}_${value}.png"
    "$photic" render "$scene" -q --size 384x384 --set "isosurfaces.0.pel.$key=$value" -o "$f"
    oiiotool "$f" --text:x=12:y=30:size=22:color=0,0,0:font=DejaVuSans "$key = $value" -o "$f"
    frames+=("$f")
  done
done
oiiotool "${frames[@]}" --mosaic:pad=4 3x3 -o "$here/pel_parameters.png"
echo "wrote $here/pel_parameters.png"
