#include "mesh/raw_mesh.h"

namespace photic {

int RawMesh::findField(const std::string& name) const {
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {
std::string where(const std::string& source, const std::vector<uint64_t>& loc, bool isByte, size_t i) {
  if (i < loc.size() && loc[i] != 0)
    return isByte ? source + ": byte " + std::to_string(loc[i]) : source + ":" + std::to_string(loc[i]);
  return source;
}
}  // namespace

std::string RawMesh::describeVertex(size_t v) const {
  return where(source, vertexLocation, locationIsByte, v) + ": vertex " + std::to_string(v);
}

std::string RawMesh::describeTet(size_t t) const {
  return where(source, tetLocation, locationIsByte, t) + ": tet " + std::to_string(t);
}

}  // namespace photic
