#pragma once
// RawMesh: what a reader hands over, before validation. Plain arrays in the data's own
// coordinates (double), 0-based tet indices, any number of named per-vertex fields.
// TetMesh::build() validates it, fixes orientation and builds adjacency.
#include <cstdint>
#include <string>
#include <vector>

namespace photic {

struct RawField {
  std::string name;
  std::vector<double> values;  // one per vertex
};

struct RawMesh {
  std::string source;              // file name, used in every error message
  std::vector<double> positions;   // 3 per vertex: x0 y0 z0 x1 ...
  std::vector<uint32_t> tets;      // 4 per tet, 0-based vertex indices
  std::vector<RawField> fields;    // per-vertex scalars, in file order

  // Where each element came from, for error messages: a line number for text formats,
  // a byte offset for binary ones (see locationIsByte), 0 when unknown. Either empty or
  // one entry per vertex / per tet.
  std::vector<uint64_t> vertexLocation, tetLocation;
  bool locationIsByte = false;

  // What the reader did on its own: "split 12 hexahedra into 72 tets", "ignored 300
  // triangles (surface elements)". Shown by `photic info`.
  std::vector<std::string> notes;

  size_t vertexCount() const { return positions.size() / 3; }
  size_t tetCount() const { return tets.size() / 4; }
  // Index of the field with that name, or -1.
  int findField(const std::string& name) const;
  // "file:line" / "file: byte N" / "file" for a vertex or tet, and the element's name.
  std::string describeVertex(size_t v) const;
  std::string describeTet(size_t t) const;
};

}  // namespace photic
