#include "mesh/build/grid.h"

#include "core/error.h"

namespace photic {

RawMesh buildGrid(const GridSpec& spec, const std::vector<std::pair<std::string, ScalarFunction>>& fields) {
  // Not a structured binding: Clang 14 cannot capture one in the lambdas below.
  const uint32_t nx = spec.points[0], ny = spec.points[1], nz = spec.points[2];
  if (nx < 2 || ny < 2 || nz < 2) throw InputError("grid: at least 2 points per axis are needed");
  uint64_t points = uint64_t(nx) * ny * nz;
  uint64_t cells = uint64_t(nx - 1) * (ny - 1) * (nz - 1);
  if (points >= (1ull << 32) || cells * 6 >= (1ull << 30)) throw InputError("grid: too many points or tets");
  RawMesh raw;
  raw.source = "grid " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz);
  raw.positions.resize(3 * points);
  auto id = [&](uint32_t i, uint32_t j, uint32_t k) { return i + nx * (j + ny * k); };
  glm::dvec3 step = (spec.hi - spec.lo) / glm::dvec3(nx - 1, ny - 1, nz - 1);
  for (uint32_t k = 0; k < nz; ++k)
    for (uint32_t j = 0; j < ny; ++j)
      for (uint32_t i = 0; i < nx; ++i) {
        // The last point lands exactly on hi.
        glm::dvec3 p(i == nx - 1 ? spec.hi.x : spec.lo.x + i * step.x, j == ny - 1 ? spec.hi.y : spec.lo.y + j * step.y,
                     k == nz - 1 ? spec.hi.z : spec.lo.z + k * step.z);
        uint32_t v = id(i, j, k);
        raw.positions[3 * v] = p.x;
        raw.positions[3 * v + 1] = p.y;
        raw.positions[3 * v + 2] = p.z;
      }
  raw.tets.reserve((spec.split == GridSplit::Six ? 6 : 5) * 4 * cells);
  for (uint32_t k = 0; k + 1 < nz; ++k)
    for (uint32_t j = 0; j + 1 < ny; ++j)
      for (uint32_t i = 0; i + 1 < nx; ++i) {
        // Corners as in the datasets README: p0..p3 the bottom face counter-clockwise, p4..p7 on top.
        uint32_t p[8] = {id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                         id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        if (spec.split == GridSplit::Six) {
          // Freudenthal split along the diagonal p0-p6: one tet per axis order, each positive.
          static const int kSix[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                         {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
          for (const auto& t : kSix) raw.tets.insert(raw.tets.end(), {p[t[0]], p[t[1]], p[t[2]], p[t[3]]});
        } else {
          static const int kEven[5][4] = {{0, 1, 3, 4}, {2, 1, 6, 3}, {5, 1, 4, 6}, {7, 3, 6, 4}, {1, 3, 4, 6}};
          static const int kOdd[5][4] = {{1, 0, 2, 5}, {3, 0, 7, 2}, {4, 0, 5, 7}, {6, 2, 7, 5}, {0, 2, 5, 7}};
          const auto& table = (i + j + k) % 2 == 0 ? kEven : kOdd;
          for (const auto& t : table) {
            // The README's lists mix orientations: swap the last two where the volume is negative.
            glm::dvec3 q[4];
            for (int c = 0; c < 4; ++c) {
              const double* x = &raw.positions[3 * p[t[c]]];
              q[c] = glm::dvec3(x[0], x[1], x[2]);
            }
            bool negative = glm::dot(q[1] - q[0], glm::cross(q[2] - q[0], q[3] - q[0])) < 0;
            raw.tets.insert(raw.tets.end(), {p[t[0]], p[t[1]], p[t[negative ? 3 : 2]], p[t[negative ? 2 : 3]]});
          }
        }
      }
  for (const auto& [name, f] : fields) addField(raw, name, f);
  return raw;
}

void addField(RawMesh& raw, const std::string& name, const ScalarFunction& f) {
  RawField field{name, std::vector<double>(raw.vertexCount())};
  for (size_t v = 0; v < field.values.size(); ++v)
    field.values[v] = f(glm::dvec3(raw.positions[3 * v], raw.positions[3 * v + 1], raw.positions[3 * v + 2]));
  raw.fields.push_back(std::move(field));
}

}  // namespace photic
