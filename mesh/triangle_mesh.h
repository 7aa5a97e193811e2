#pragma once
// TriangleMesh: a triangle surface, as photic reads it (closed surfaces for the TetGen
// builder) and writes it (isosurfaces extracted by marching tetrahedra).
//
// Conventions:
// - positions in data coordinates (double), one per vertex;
// - triangles[k] = (a, b, c): counter-clockwise seen from outside, i.e. the right-hand normal
//   (b - a) x (c - a) points out of the enclosed volume (for an isosurface: towards larger
//   field values);
// - normals, values: per vertex, either empty or exactly one per position.
#include <vector>

#include <glm/glm.hpp>

namespace photic {

struct TriangleMesh {
  std::vector<glm::dvec3> positions;
  std::vector<glm::uvec3> triangles;
  std::vector<glm::vec3> normals;  // optional, unit
  std::vector<float> values;       // optional scalar per vertex

  size_t vertexCount() const { return positions.size(); }
  size_t triangleCount() const { return triangles.size(); }
};

}  // namespace photic
