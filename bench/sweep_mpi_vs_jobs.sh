#!/usr/bin/env bash
# The 27-frame torso sweep (alpha x beta x epsilon, 3 values each) in one process with
# --jobs 1 and --jobs 2, and under `mpirun -np 2` (OpenMPI's default binding: one core per
# rank); prints the wall times, RUNS times (default 2), at SIZE (default 512x512). Needs a
# photic built with MPI, mpirun, and the shared data sets.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
photic="${PHOTIC:-$root/build/cli/photic}"
scene="$root/datasets/scenes/torso_pel.json"
size="${SIZE:-512x512}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # as root (containers)
vary=(--vary isosurfaces.0.pel.alpha=1,4,8 --vary isosurfaces.0.pel.beta=1,3,5
      --vary isosurfaces.0.pel.epsilon=0.03,0.05,0.08 --size "$size" -q)
now() { date +%s.%N; }
timed() {  # label, command...
  local label=$1; shift
  rm -rf "$out"/*
  local t0; t0=$(now)
  "$@"
  echo "  $label: $(echo "$(now) - $t0" | bc | cut -c1-5) s"
}
for run in $(seq "${RUNS:-2}"); do
  echo "run $run ($size, load $(cut -d' ' -f1-3 /proc/loadavg)):"
  timed "--jobs 1" "$photic" sweep "$scene" "${vary[@]}" --jobs 1 -o "$out/s"
  timed "--jobs 2" "$photic" sweep "$scene" "${vary[@]}" --jobs 2 -o "$out/s"
  timed "mpirun -np 2" mpirun -q -np 2 "$photic" sweep "$scene" "${vary[@]}" -o "$out/s"
  timed "mpirun -np 2 --jobs 1" mpirun -q -np 2 "$photic" sweep "$scene" "${vary[@]}" --jobs 1 -o "$out/s"
done
