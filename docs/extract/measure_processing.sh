#!/usr/bin/env bash
# The README's table for `photic extract --remesh/--smooth`: counts, angles, processing time,
# and what the processing does to the object-space lines, scored with `photic compare`
# (F1 within 1/2/3 px) against (a) the object-space lines of the finest grid's plain surface
# (bumpy sphere, as in make_figures.sh) and (b) the ray caster's lines (as in
# ../make_pel_comparison.sh). Writes docs/extract/bumpy_sphere_48_remeshed.png. Needs a
# build in build/ (or PHOTIC=path/to/photic), oiiotool and ../shared/datasets; a few
# minutes and about 2.5 GB for the 144^3 grid.
set -euo pipefail
cd "$(dirname "$0")/../.."
P=${PHOTIC:-build/cli/photic}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
variants=("" "--smooth 5" "--smooth 5 --smooth-method tangential" "--remesh auto" "--remesh auto --smooth 5")

f1() { $P compare "$1" "$2" --json | /usr/bin/python3 -c \
  'import json,sys; d=json.load(sys.stdin)["lines"]; print("%.2f / %.2f / %.2f" % tuple(d["f1"]))'; }
row() {  # label json reference candidate
  /usr/bin/python3 - "$1" "$2" "$(f1 "$3" "$4")" <<'EOF'
import json, sys
label, path, f1 = sys.argv[1:]
j = json.load(open(path))
q = j.get("processing", {})
print("| %s | %s | %d | %.1f..%.1f | %.1f | %s | %.2f s | %s |" % (
    label, q.get("triangles_before", j["triangles"]), j["triangles"], j["min_angle"], j["max_angle"],
    j["angle_deviation"], "%d -> %d" % (q["self_intersections_before"], q["self_intersections"]) if q else "",
    j["times"]["processing"], f1))
EOF
}
echo "| surface | options | triangles before | after | angles (deg) | rms from 60 | self-intersections | time | F1 within 1 / 2 / 3 px |"
echo "|---|---|---:|---:|---|---:|---|---:|---|"

# (a) The bumpy sphere on 48^3 and 96^3 grids against the plain 144^3 surface's lines.
bumpy=(--scene datasets/scenes/torus.json --set 'mesh.grid.fields=["bumpy_sphere"]' --set isosurfaces.0.value=0
       --set camera.azimuth=20 --set camera.elevation=25 --set camera.distance=3.0)
$P extract "${bumpy[@]}" --set "mesh.grid.points=[144,144,144]" --line-image "$TMP/b144.png" -q
for n in 48 96; do
  for i in "${!variants[@]}"; do
    # shellcheck disable=SC2086
    $P extract "${bumpy[@]}" --set "mesh.grid.points=[$n,$n,$n]" ${variants[$i]} --line-image "$TMP/b$n.$i.png" \
      --json >"$TMP/j.json"
    row "bumpy sphere $n^3 vs 144^3 | \`${variants[$i]:-(none)}\`" "$TMP/j.json" "$TMP/b144.png" "$TMP/b$n.$i.png"
  done
done
oiiotool "$TMP/b48.0.png" "$TMP/b48.3.png" "$TMP/b144.png" --mosaic 3x1 -o docs/extract/bumpy_sphere_48_remeshed.png

# (b) Object-space lines against the ray caster's, 512x512.
against_ray_cast() {  # label scene [--set ...]
  local label=$1 scene=$2
  shift 2
  $P render "$scene" --size 512x512 "$@" --set isosurfaces.0.pel.enabled=true --set render.style=lines \
    -o "$TMP/rc.exr" -q
  for i in "${!variants[@]}"; do
    # shellcheck disable=SC2086
    $P extract --scene "$scene" --size 512x512 "$@" ${variants[$i]} --line-image "$TMP/os.png" --json >"$TMP/j.json"
    row "$label vs ray cast | \`${variants[$i]:-(none)}\`" "$TMP/j.json" "$TMP/os.png" "$TMP/rc.exr"
  done
}
against_ray_cast "bumpy sphere 96^3 (epsilon 0.01, beta 5)" datasets/scenes/bumpy_sphere.json \
  --set "mesh.grid.points=[96,96,96]" --set isosurfaces.0.pel.epsilon=0.01 --set isosurfaces.0.pel.beta=5
against_ray_cast "torso (torso_pel.json)" datasets/scenes/torso_pel.json
against_ray_cast "Blunt Fin (bluntfin.json)" datasets/scenes/bluntfin.json
