#!/usr/bin/env bash
# Ray-cast photic extremum lines against object-space PELs of the extracted isosurface (the
# paper's Figs. 5-6, with a number): for the torso (datasets/scenes/torso_pel.json) and Blunt
# Fin (datasets/scenes/bluntfin.json, density 1.3) at 512x512, the line image of
# `photic extract` | the ray caster's lines (render.style lines) side by side in
# docs/pel_vs_object_space_*.png, and the F1 of `photic compare`. Then the bumpy sphere on
# three grids (the README's table). Needs build/cli/photic, oiiotool and ../shared/datasets;
# the 144^3 grid takes a few minutes and about 4 GB.
set -euo pipefail
cd "$(dirname "$0")/.."
P=build/cli/photic
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
f1() { $P compare "$1" "$2" --json | /usr/bin/python3 -c \
  'import json,sys; d=json.load(sys.stdin)["lines"]; print("F1 within 1/2/3 px %.2f / %.2f / %.2f" % tuple(d["f1"]))'; }
side_by_side() {  # name scene [--set ...]
  local name=$1 scene=$2
  shift 2
  $P extract --scene "$scene" --size 512x512 "$@" --line-image "$TMP/$name.os.png" -q
  $P render "$scene" --size 512x512 "$@" --set isosurfaces.0.pel.enabled=true --set render.style=lines \
    -o "$TMP/$name.rc.exr" -q
  oiiotool "$TMP/$name.rc.exr" --ch R,G,B -o "$TMP/$name.rc.png"
  oiiotool "$TMP/$name.os.png" --ch R,G,B "$TMP/$name.rc.png" --mosaic:pad=8 2x1 -o "docs/pel_vs_object_space_$name.png"
  echo "$name: $(f1 "$TMP/$name.os.png" "$TMP/$name.rc.exr")"
}
side_by_side torso datasets/scenes/torso_pel.json
side_by_side bluntfin datasets/scenes/bluntfin.json
for n in 48 96 144; do
  grid=(--set "mesh.grid.points=[$n,$n,$n]" --set isosurfaces.0.pel.epsilon=0.01 --set isosurfaces.0.pel.beta=5)
  $P extract --scene datasets/scenes/bumpy_sphere.json "${grid[@]}" --line-image "$TMP/b$n.os.png" -q
  $P render datasets/scenes/bumpy_sphere.json "${grid[@]}" --set render.style=lines -o "$TMP/b$n.rc.exr" -q
  echo "bumpy sphere $n^3 (epsilon 0.01, beta 5): $(f1 "$TMP/b$n.os.png" "$TMP/b$n.rc.exr")"
done
