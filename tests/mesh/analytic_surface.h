#pragma once
// Isosurfaces of the analytic fields on generated grids, shared by the extraction tests.
#include <string>

#include "mesh/build/analytic_fields.h"
#include "mesh/build/grid.h"
#include "mesh/marching_tets.h"
#include "mesh/surface_pel.h"

namespace photic::test {

// An n^3 grid over [-h, h]^3 with one field.
inline TetMesh gridMesh(uint32_t n, const std::string& name, const ScalarFunction& f, double h = 1.0,
                        GridSplit split = GridSplit::Six) {
  GridSpec spec;
  spec.points = {n, n, n};
  spec.lo = glm::dvec3(-h);
  spec.hi = glm::dvec3(h);
  spec.split = split;
  return TetMesh::build(buildGrid(spec, {{name, f}}));
}

// The isovalue-0 surface of a named analytic field, in unit-cube coordinates.
inline TriangleMesh unitIsosurface(const TetMesh& mesh) {
  return toUnitCube(marchingTets(mesh, 0, computeGradients(mesh, 0), 0.0f), mesh.normalization);
}

}  // namespace photic::test
