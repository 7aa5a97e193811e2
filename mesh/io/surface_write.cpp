#include "mesh/io/surface_write.h"

#include <bit>
#include <charconv>
#include <cstring>

#include "core/error.h"
#include "core/file_io.h"

namespace photic {

namespace {

static_assert(std::endian::native == std::endian::little, "the binary PLY writer assumes a little-endian host");

void appendNumber(std::string& out, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void appendLine(std::string& out, const char* tag, const glm::dvec3& p) {
  out += tag;
  for (int c = 0; c < 3; ++c) {
    out += ' ';
    appendNumber(out, p[c]);
  }
  out += '\n';
}

template <class T>
void appendBinary(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void appendComment(std::string& out, const std::string& comment, const char* prefix) {
  size_t start = 0;
  while (start < comment.size()) {
    size_t end = comment.find('\n', start);
    if (end == std::string::npos) end = comment.size();
    out += prefix;
    out.append(comment, start, end - start);
    out += '\n';
    start = end + 1;
  }
}

}  // namespace

std::string surfaceToPly(const TriangleMesh& s, bool ascii) {
  const bool normals = !s.normals.empty(), values = !s.values.empty();
  std::string out = "ply\nformat ";
  out += ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n";
  out += "comment photic isosurface (data coordinates)\n";
  out += "element vertex " + std::to_string(s.vertexCount()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (values) out += "property float value\n";
  out += "element face " + std::to_string(s.triangleCount()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (size_t i = 0; i < s.vertexCount(); ++i) {
    float row[7];
    int n = 0;
    for (int c = 0; c < 3; ++c) row[n++] = float(s.positions[i][c]);
    if (normals)
      for (int c = 0; c < 3; ++c) row[n++] = s.normals[i][c];
    if (values) row[n++] = s.values[i];
    for (int k = 0; k < n; ++k) {
      if (ascii) {
        if (k) out += ' ';
        appendNumber(out, double(row[k]));  // the float's own shortest form via double is exact
      } else {
        appendBinary(out, row[k]);
      }
    }
    if (ascii) out += '\n';
  }
  for (const glm::uvec3& t : s.triangles) {
    if (ascii) {
      out += "3 " + std::to_string(t.x) + " " + std::to_string(t.y) + " " + std::to_string(t.z) + "\n";
    } else {
      appendBinary(out, uint8_t(3));
      for (int c = 0; c < 3; ++c) appendBinary(out, int32_t(t[c]));
    }
  }
  return out;
}

std::string surfaceToObj(const TriangleMesh& s) {
  const bool normals = !s.normals.empty();
  std::string out = "# photic isosurface (data coordinates)\n";
  for (const glm::dvec3& p : s.positions) appendLine(out, "v", p);
  if (normals)
    for (const glm::vec3& n : s.normals) appendLine(out, "vn", glm::dvec3(n));
  for (const glm::uvec3& t : s.triangles) {
    out += 'f';
    for (int c = 0; c < 3; ++c) {
      const std::string i = std::to_string(t[c] + 1);
      out += ' ' + i;
      if (normals) out += "//" + i;
    }
    out += '\n';
  }
  return out;
}

void writeSurface(const std::string& path, const TriangleMesh& surface, bool ascii) {
  const std::string ext = lowerExtension(path);
  if (ext == ".ply") writeFileAtomic(path, surfaceToPly(surface, ascii));
  else if (ext == ".obj") writeFileAtomic(path, surfaceToObj(surface));
  else throw InputError::inFile(path, "unknown surface format '" + ext + "' (expected .ply or .obj)");
}

std::string polylinesToObj(const std::vector<std::vector<glm::dvec3>>& polylines, const std::string& comment) {
  std::string out;
  appendComment(out, comment, "# ");
  for (const auto& line : polylines)
    for (const glm::dvec3& p : line) appendLine(out, "v", p);
  size_t next = 1;
  for (const auto& line : polylines) {
    if (line.size() < 2) {
      next += line.size();
      continue;
    }
    out += 'l';
    for (size_t k = 0; k < line.size(); ++k) out += ' ' + std::to_string(next + k);
    out += '\n';
    next += line.size();
  }
  return out;
}

}  // namespace photic
