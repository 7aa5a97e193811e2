#pragma once
// Regular grids split into tets: the paper's torus case (six tets per cell, all cells
// cut along the same main diagonal) and the five-tet split with alternating parity (the
// split of the derived PLOT3D data sets). Both are conforming.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "mesh/raw_mesh.h"

namespace photic {

enum class GridSplit { Six, Five };

struct GridSpec {
  std::array<uint32_t, 3> points{2, 2, 2};  // vertices along x, y, z (cells = points - 1)
  glm::dvec3 lo{-1.0}, hi{1.0};
  GridSplit split = GridSplit::Six;
};

using ScalarFunction = std::function<double(const glm::dvec3&)>;

// Appends a field named name with f sampled at every vertex of raw (positions in data units).
void addField(RawMesh& raw, const std::string& name, const ScalarFunction& f);

// Vertices are numbered i + nx (j + ny k). Tets are positively oriented. Each named
// function becomes a field sampled at the vertices.
RawMesh buildGrid(const GridSpec& spec, const std::vector<std::pair<std::string, ScalarFunction>>& fields = {});

}  // namespace photic
