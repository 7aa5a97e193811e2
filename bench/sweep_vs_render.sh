#!/usr/bin/env bash
# A 27-frame sweep (alpha x beta x epsilon, 3 values each) of the torso at 512x512 against
# the same 27 frames as separate `photic render` calls; prints both wall times and their
# ratio, RUNS times (default 3). Needs a built photic and the shared data sets.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
photic="${PHOTIC:-$root/build/cli/photic}"
scene="$root/datasets/scenes/torso_pel.json"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
now() { date +%s.%N; }
for run in $(seq "${RUNS:-3}"); do
  rm -rf "$out"/*
  t0=$(now)
  "$photic" sweep "$scene" --vary isosurfaces.0.pel.alpha=1,4,8 --vary isosurfaces.0.pel.beta=1,3,5 \
    --vary isosurfaces.0.pel.epsilon=0.03,0.05,0.08 --size 512x512 -o "$out/sweep" -q
  t1=$(now)
  i=0
  for a in 1 4 8; do for b in 1 3 5; do for e in 0.03 0.05 0.08; do
    "$photic" render "$scene" --set isosurfaces.0.pel.alpha=$a --set isosurfaces.0.pel.beta=$b \
      --set isosurfaces.0.pel.epsilon=$e --size 512x512 -q -o "$out/render_$i.png"
    i=$((i + 1))
  done; done; done
  t2=$(now)
  echo "run $run: sweep $(echo "$t1 - $t0" | bc) s, 27 renders $(echo "$t2 - $t1" | bc) s," \
    "factor $(echo "($t2 - $t1) / ($t1 - $t0)" | bc -l | cut -c1-4); load $(cut -d' ' -f1-3 /proc/loadavg)"
done
