#pragma once
// The builders from their descriptions (core/scene.h): the one path that `photic build`
// and scenes (mesh.grid, mesh.tetgen, mesh.implicit, mesh.points) both take. Each returns
// an unvalidated RawMesh with positively oriented tets and its fields; raw.notes say what
// was built and how (shown by `photic build` and `photic info`). Deterministic: the same
// description and input files give the same mesh, bit for bit.
#include <optional>

#include "core/scene.h"
#include "mesh/raw_mesh.h"

namespace photic {

RawMesh buildFromDesc(const GridBuildDesc& desc);
// Reads the surface, refuses open, non-manifold, non-orientable or self-intersecting ones
// (InputError naming the file and the edge or triangles), meshes it with TetGen, then adds
// the fields: "signed_distance" (negative inside) and analytic ones.
RawMesh buildFromDesc(const TetgenBuildDesc& desc);
RawMesh buildFromDesc(const ImplicitBuildDesc& desc);
// Duplicate samples (equal coordinates) are merged, the first kept; the vertices are the
// distinct samples in file order.
RawMesh buildFromDesc(const PointsBuildDesc& desc);

// The mesh that desc builds, or nullopt when it names a file.
std::optional<RawMesh> buildMesh(const MeshDesc& desc);

}  // namespace photic
