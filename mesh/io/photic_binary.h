#pragma once
// The .ptm format: a validated TetMesh (unit-cube positions, tets, adjacency, boundary,
// fields, normalisation, validation report) as little-endian arrays, so that a sweep or a
// benchmark skips parsing, validation and the adjacency sort. Per-tet geometry and the
// gradients are recomputed on load (parallel, cheap).
//
// Layout (version 1): "PHOTICTM", u32 version, u32 0x01020304 (byte-order check),
// u64 counts (vertices, tets, boundary faces, fields, notes), u32 boundary components,
// f64 center[3], scale, dataMin[3], dataMax[3], u64 report counts[8], strings (u32 length +
// bytes: source, notes), f32 positions[3n], u32 tets[4m], u32 neighbors[4m],
// u32 boundaryFaces[b], per field: string name, f32 min, max, values[n]; "PTMEND\0\0".
#include <string>

#include "mesh/tet_mesh.h"

namespace photic {

void writePhoticBinary(const TetMesh& mesh, const std::string& path);
// Checks sizes against the file, every index and neighbour code, and adjacency symmetry:
// a damaged file is an InputError, never a crash.
TetMesh readPhoticBinary(const std::string& path);

}  // namespace photic
