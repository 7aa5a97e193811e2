#pragma once
// loadMesh: any supported file (by content, then extension) to a validated TetMesh.
#include <string>

#include "mesh/io/mesh_io.h"
#include "mesh/tet_mesh.h"

namespace photic {

TetMesh loadMesh(const std::string& path, const ReadOptions& options = {});

}  // namespace photic
