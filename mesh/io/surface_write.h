#pragma once
// Writers of triangle surfaces (PLY binary or ASCII, OBJ) and of polylines (OBJ `l`
// elements). Files are written atomically (core/file_io.h): a failed write leaves nothing.
//
// PLY: `vertex` with float x, y, z, then nx, ny, nz when the mesh has normals, then a float
// `value` when it has values; `face` with `list uchar int vertex_indices`. Binary files are
// binary_little_endian. OBJ: `v x y z`, `vn` when there are normals, `f a//a b//b c//c`
// (1-based); the values are not written. Numbers in text formats are the shortest decimal
// that reads back to the same double.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "mesh/triangle_mesh.h"

namespace photic {

std::string surfaceToPly(const TriangleMesh& surface, bool ascii);
std::string surfaceToObj(const TriangleMesh& surface);
// By the extension of path: .ply (binary unless ascii) or .obj. InputError naming path for
// another extension or when the file cannot be written.
void writeSurface(const std::string& path, const TriangleMesh& surface, bool ascii = false);

// Polylines as OBJ: all points as `v`, then one `l i j k ...` per polyline (1-based).
// comment: written as `# ` lines at the top (may hold several lines).
std::string polylinesToObj(const std::vector<std::vector<glm::dvec3>>& polylines, const std::string& comment = "");

}  // namespace photic
