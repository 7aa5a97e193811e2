#pragma once
// loadMesh: any supported file (by content, then extension) to a validated TetMesh.
#include <string>

#include "core/scene.h"
#include "mesh/io/mesh_io.h"
#include "mesh/tet_mesh.h"

namespace photic {

TetMesh loadMesh(const std::string& path, const ReadOptions& options = {});
// The mesh of a scene: built (mesh.grid, .tetgen, .implicit, .points) or read (mesh.file).
TetMesh loadMesh(const MeshDesc& desc);

}  // namespace photic
