#pragma once
// The headerless point/tet pair of the SCIRun ECG toolkit (torso.pts + torso.tet):
//   .pts: one vertex per line, "x y z", no header;
//   .tet: one tet per line, 4 vertex indices, no header.
// The index base is decided by the smallest index in the .tet file: 0 present -> 0-based,
// else 1-based; a note says which. readTetGen() calls this for a .pts or .tet path.
#include <string>

#include "mesh/raw_mesh.h"

namespace photic {

// path: the .pts or the .tet file, or their common stem. RawMesh::source is the .tet file
// (tetLocation holds its line numbers); vertexLocation is left empty because the vertices
// live in another file.
RawMesh readPtsTet(const std::string& path);

}  // namespace photic
