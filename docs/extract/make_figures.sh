#!/usr/bin/env bash
# Rebuilds the figures of docs/extract/ (README "photic extract"): object-space PELs of
# extracted isosurfaces, beside the renderer's shaded isosurface. Needs a build in build/,
# oiiotool, and ../shared/datasets. About a minute and 2.5 GB for the 144^3 grid.
set -euo pipefail
cd "$(dirname "$0")/../.."
P=build/cli/photic
OUT=docs/extract
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# The bumpy sphere of papers/README.md, camera azimuth 20, elevation 25, distance 3 (as the
# PEL scene datasets/scenes/bumpy_sphere.json), on three grids.
bumpy=(--scene datasets/scenes/torus.json --set 'mesh.grid.fields=["bumpy_sphere"]' --set isosurfaces.0.value=0
       --set camera.azimuth=20 --set camera.elevation=25 --set camera.distance=3.0)
for n in 48 96 144; do
  $P extract "${bumpy[@]}" --set "mesh.grid.points=[$n,$n,$n]" --line-image "$TMP/b$n.png" -q
done
for n in 48 96; do $P compare "$TMP/b144.png" "$TMP/b$n.png"; done
oiiotool "$TMP/b48.png" "$TMP/b96.png" "$TMP/b144.png" --mosaic 3x1 -o "$OUT/bumpy_sphere_48_96_144.png"

# The torso's harmonic potential, isosurface 0 (the PEL scene datasets/scenes/torso_pel.json):
# shaded isosurface | object-space PELs.
torso=(--set mesh.file=../shared/datasets/torso/torso_skin_harmonic.off --set 'camera.target=[-33,53,247]'
       --set camera.distance=520)
$P extract --scene datasets/scenes/torso.json "${torso[@]}" --iso 0 --line-image "$TMP/torso_lines.png" -q
$P render datasets/scenes/torso.json "${torso[@]}" --set 'transfer_function.range=[-0.14,0.22]' --set render.volume=false \
  --set isosurfaces.0.value=0 --set 'isosurfaces.0.color=[0.95,0.85,0.7]' -o "$TMP/torso.png" -q
oiiotool "$TMP/torso.png" "$TMP/torso_lines.png" --mosaic 2x1 -o "$OUT/torso_harmonic_0.png"

# The torso scene as shipped (Laplace field, isosurface 0.5 around the heart cavity).
$P extract --scene datasets/scenes/torso.json --line-image "$TMP/laplace_lines.png" -q
$P render datasets/scenes/torso.json --set render.volume=false -o "$TMP/laplace.png" -q
oiiotool "$TMP/laplace.png" "$TMP/laplace_lines.png" --mosaic 2x1 -o "$OUT/torso_laplace_05.png"

# Blunt Fin, density 1.3 (the shipped scene at 512x512; the renderer draws it translucent, the
# line image hides what the surface itself hides).
$P extract --scene datasets/scenes/bluntfin.json --size 512x512 --line-image "$TMP/fin_lines.png" -q
$P render datasets/scenes/bluntfin.json --size 512x512 --set render.volume=false -o "$TMP/fin.png" -q
oiiotool "$TMP/fin.png" "$TMP/fin_lines.png" --mosaic 2x1 -o "$OUT/bluntfin_13.png"
