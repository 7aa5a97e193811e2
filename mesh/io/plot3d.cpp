// PLOT3D binary (unformatted) grid + solution (q) files: single grid, 3-D, whole
// structured block, split into tets with the conforming 5-tet split of the datasets
// README (so bluntfinxyz.bin + bluntfinq.bin give exactly bluntfin.off).
//
// Accepted variants, detected per file:
//   byte order    big- or little-endian (the dims must be plausible in exactly that order);
//   records       plain, or Fortran sequential records (int32 length before and after);
//   grid count    none, or a leading ngrids = 1 (multi-grid header with one grid);
//   precision     float32 or float64 (from the file size or the record lengths);
//   IBLANK        absent or one int32 per point after x, y, z (grid file).
// Grid:  ni nj nk, x[N], y[N], z[N], [iblank[N]]          (N = ni*nj*nk, i fastest)
// Q:     ni nj nk, fsmach alpha re time, q1..q5 [N each]  (density, momentum xyz, energy)
// Bytes after the last array of a q file are ignored (bluntfinq.bin has 484 of them, and
// VTK ignores them too); a grid file must match its layout exactly.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "core/byte_reader.h"
#include "core/error.h"
#include "core/file_io.h"
#include "mesh/io/mesh_io.h"

namespace photic {

namespace {

struct Header {
  bool big = false;
  bool records = false;
  bool multiGrid = false;
  uint64_t dims[3] = {0, 0, 0};
  uint64_t points = 0;
  size_t dimsOffset = 0;  // where ni is
  size_t dataOffset = 0;  // first byte after the dims (and their closing record marker)
};

uint32_t loadU32(std::string_view d, size_t at, bool big) {
  const unsigned char* p = reinterpret_cast<const unsigned char*>(d.data()) + at;
  return big ? (uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]))
             : (uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | uint32_t(p[0]));
}
int32_t loadI32(std::string_view d, size_t at, bool big) { return static_cast<int32_t>(loadU32(d, at, big)); }

// Reads the dims in one byte order / record / grid-count variant without throwing:
// nullopt when the bytes do not fit that variant. Plausible means: positive dims whose
// product fits 32-bit vertex indices (the wrong byte order gives products far beyond).
// Whether the file is large enough is decided later, so that a truncated file is called
// truncated.
std::optional<Header> tryHeader(std::string_view d, bool big, bool records, bool multiGrid) {
  Header h;
  h.big = big;
  h.records = records;
  h.multiGrid = multiGrid;
  size_t pos = 0;
  auto need = [&](size_t n) { return pos + n <= d.size(); };
  if (multiGrid) {
    if (records) {
      if (!need(12) || loadI32(d, 0, big) != 4 || loadI32(d, 8, big) != 4) return std::nullopt;
      if (loadI32(d, 4, big) != 1) return std::nullopt;
      pos = 12;
    } else {
      if (!need(4) || loadI32(d, 0, big) != 1) return std::nullopt;
      pos = 4;
    }
  }
  if (records) {
    if (!need(4) || loadI32(d, pos, big) != 12) return std::nullopt;
    pos += 4;
  }
  if (!need(12)) return std::nullopt;
  h.dimsOffset = pos;
  const uint64_t limit = UINT32_MAX;
  uint64_t n = 1;
  for (int c = 0; c < 3; ++c) {
    int32_t v = loadI32(d, pos + 4 * static_cast<size_t>(c), big);
    if (v <= 0) return std::nullopt;
    h.dims[c] = static_cast<uint64_t>(v);
    if (h.dims[c] > limit / n) return std::nullopt;
    n *= h.dims[c];
  }
  h.points = n;
  pos += 12;
  if (records) {
    if (!need(4) || loadI32(d, pos, big) != 12) return std::nullopt;
    pos += 4;
  }
  h.dataOffset = pos;
  return h;
}

// All plausible headers, the most likely first: record markers (12 before and after the
// dims) and an ngrids header are strong evidence; then the byte order with fewer points.
std::vector<Header> plausibleHeaders(std::string_view d) {
  std::vector<Header> out;
  for (bool records : {true, false})
    for (bool multiGrid : {true, false})
      for (bool big : {true, false})
        if (auto h = tryHeader(d, big, records, multiGrid)) out.push_back(*h);
  std::stable_sort(out.begin(), out.end(), [](const Header& a, const Header& b) {
    int ea = 2 * a.records + a.multiGrid, eb = 2 * b.records + b.multiGrid;
    return ea != eb ? ea > eb : a.points < b.points;
  });
  return out;
}

std::string dimsText(const uint64_t* dims) {
  return std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
}

std::string describeVariant(const Header& h) {
  std::string s = h.big ? "big-endian" : "little-endian";
  if (h.records) s += ", Fortran records";
  if (h.multiGrid) s += ", ngrids=1 header";
  return s;
}

// Does the file start like text ("40 32 32")? Then it is a formatted PLOT3D file.
bool looksFormatted(std::string_view d) {
  if (d.size() < 6) return false;
  size_t n = std::min<size_t>(d.size(), 64);
  bool digit = false;
  for (size_t i = 0; i < n; ++i) {
    char c = d[i];
    if (c >= '0' && c <= '9')
      digit = true;
    else if (!(c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '-' || c == '+' || c == '.' ||
               c == 'e' || c == 'E'))
      return false;
  }
  return digit;
}

[[noreturn]] void failNoHeader(const std::string& path, std::string_view d, const char* kind) {
  if (looksFormatted(d))
    throw InputError::inFile(path, std::string("looks like a formatted (ASCII) PLOT3D ") + kind +
                                       " file; photic reads binary (unformatted) PLOT3D only");
  std::string found;
  if (d.size() >= 12) {
    found = ", found " + std::to_string(loadI32(d, 0, true)) + " " + std::to_string(loadI32(d, 4, true)) +
            " " + std::to_string(loadI32(d, 8, true)) + " (big-endian) / " +
            std::to_string(loadI32(d, 0, false)) + " " + std::to_string(loadI32(d, 4, false)) + " " +
            std::to_string(loadI32(d, 8, false)) + " (little-endian)";
  } else {
    found = ", but the file has only " + std::to_string(d.size()) + " bytes";
  }
  throw InputError::atByte(
      path, 0,
      std::string("expected the dimensions ni nj nk of a single-grid 3-D PLOT3D ") + kind +
          " file (three positive int32 with a product below 2^32, big- or little-endian, "
          "optionally in Fortran records)" +
          found);
}

// Reads n values of precision `bytes` (4 or 8) at r's position into out, refusing NaN/Inf.
void readReals(ByteReader& r, int bytes, uint64_t n, std::vector<double>& out, const char* what,
               const std::string& pointName) {
  size_t start = r.offset();
  out.resize(n);
  if (bytes == 4)
    r.readArray<float>(out.data(), n, what);
  else
    r.readArray<double>(out.data(), n, what);
  for (uint64_t i = 0; i < n; ++i)
    if (!std::isfinite(out[i]))
      r.failAt(start + i * static_cast<uint64_t>(bytes),
               std::string(what) + " of " + pointName + " " + std::to_string(i) + " is " +
                   (std::isnan(out[i]) ? "NaN" : "infinite") + ", expected a finite number");
}

// Skips a record marker that must hold `length`.
void expectMarker(ByteReader& r, uint64_t length, const char* what) {
  size_t at = r.offset();
  int32_t m = r.read<int32_t>(what);
  if (m < 0 || static_cast<uint64_t>(m) != length)
    r.failAt(at, std::string("expected the Fortran record marker ") + std::to_string(length) + " (" + what +
                     "), found " + std::to_string(m));
}

struct Grid {
  Header h;
  int real = 4;  // bytes per value
  bool iblank = false;
  std::vector<double> x, y, z;
  std::vector<int32_t> blank;
};

Grid readGrid(const std::string& path, std::string_view d) {
  std::vector<Header> headers = plausibleHeaders(d);
  if (headers.empty()) failNoHeader(path, d, "grid");
  // Pick the variant whose layout matches the file exactly.
  struct Match {
    Header h;
    int real;
    bool iblank;
  };
  std::vector<Match> matches;
  for (const Header& h : headers) {
    uint64_t n = h.points;
    for (int real : {4, 8})
      for (bool iblank : {false, true}) {
        uint64_t body = 3 * n * static_cast<uint64_t>(real) + (iblank ? 4 * n : 0);
        uint64_t expected = h.dataOffset + body + (h.records ? 8 : 0);
        if (expected != d.size()) continue;
        if (h.records && loadU32(d, h.dataOffset, h.big) != body) continue;
        matches.push_back({h, real, iblank});
      }
  }
  if (matches.empty()) {
    // Name the sizes the first plausible header would need.
    const Header& h = headers.front();
    uint64_t n = h.points, base = h.dataOffset + (h.records ? 8 : 0);
    auto sz = [&](int real, bool ib) { return std::to_string(base + 3 * n * real + (ib ? 4 * n : 0)); };
    std::string msg = "a " + dimsText(h.dims) + " grid (" + describeVariant(h) + ") needs " + sz(4, false) +
                      " bytes (float32), " + sz(4, true) + " (float32 + IBLANK), " + sz(8, false) +
                      " (float64) or " + sz(8, true) + " (float64 + IBLANK), but the file has " +
                      std::to_string(d.size()) + " bytes";
    uint64_t smallest = base + 12 * n;
    if (d.size() < smallest)
      throw InputError::atByte(path, d.size(), "file ends early: " + msg + " (truncated file?)");
    throw InputError::inFile(path,
                             msg +
                                 ", which matches none of these layouts (not a single-grid 3-D PLOT3D grid, "
                                 "truncated, or with extra bytes)");
  }
  const Match& m = matches.front();
  Grid g;
  g.h = m.h;
  g.real = m.real;
  g.iblank = m.iblank;
  uint64_t n = m.h.points;
  ByteReader r(d, path, m.h.big);
  r.seek(m.h.dataOffset);
  uint64_t body = 3 * n * static_cast<uint64_t>(m.real) + (m.iblank ? 4 * n : 0);
  if (m.h.records) expectMarker(r, body, "start of the coordinate record");
  readReals(r, m.real, n, g.x, "x coordinate", "point");
  readReals(r, m.real, n, g.y, "y coordinate", "point");
  readReals(r, m.real, n, g.z, "z coordinate", "point");
  if (m.iblank) {
    g.blank.resize(n);
    r.readArray<int32_t>(g.blank.data(), n, "IBLANK values");
  }
  if (m.h.records) expectMarker(r, body, "end of the coordinate record");
  return g;
}

struct Solution {
  int real = 4;
  double header[4] = {0, 0, 0, 0};  // fsmach, alpha, re, time
  std::vector<double> q[5];
  uint64_t trailing = 0;
};

Solution readSolution(const std::string& path, std::string_view d, const Grid& grid,
                      const std::string& gridPath) {
  std::vector<Header> headers = plausibleHeaders(d);
  if (headers.empty()) failNoHeader(path, d, "solution (q)");
  const uint64_t* gd = grid.h.dims;
  auto sameDims = [&](const Header& h) {
    return h.dims[0] == gd[0] && h.dims[1] == gd[1] && h.dims[2] == gd[2];
  };
  std::vector<Header> same;
  for (const Header& h : headers)
    if (sameDims(h)) same.push_back(h);
  if (same.empty()) {
    const Header& h = headers.front();
    throw InputError::atByte(path, h.dimsOffset,
                             "solution dimensions " + dimsText(h.dims) + " do not match the grid's " +
                                 dimsText(gd) + " (" + gridPath +
                                 "): the q file must belong to the same grid");
  }
  uint64_t n = grid.h.points;
  // The precision: exact file size first (the grid's precision, then the other), then the
  // grid's precision with ignored trailing bytes.
  struct Match {
    Header h;
    int real;
  };
  std::optional<Match> match;
  for (int pass = 0; pass < 2 && !match; ++pass)
    for (const Header& h : same) {
      for (int real : {grid.real, grid.real == 4 ? 8 : 4}) {
        if (pass == 1 && real != grid.real) continue;
        uint64_t r = static_cast<uint64_t>(real);
        uint64_t expected = h.dataOffset + 4 * r + 5 * n * r + (h.records ? 16 : 0);
        if (h.records) {
          if (h.dataOffset + 4 > d.size() || loadU32(d, h.dataOffset, h.big) != 4 * r) continue;
          uint64_t second = h.dataOffset + 8 + 4 * r;
          if (second + 4 > d.size() || loadU32(d, second, h.big) != 5 * n * r) continue;
        }
        if (pass == 0 ? expected == d.size() : expected <= d.size()) {
          match = Match{h, real};
          break;
        }
      }
      if (match) break;
    }
  if (!match) {
    const Header& h = same.front();
    uint64_t r = static_cast<uint64_t>(grid.real);
    uint64_t expected = h.dataOffset + 4 * r + 5 * n * r + (h.records ? 16 : 0);
    std::string layout = "a " + dimsText(gd) + " solution (" + describeVariant(h) + ", " +
                         (grid.real == 4 ? "float32" : "float64") + " like the grid) needs " +
                         std::to_string(expected) + " bytes (dims, 4 header values, 5 arrays)";
    if (d.size() < expected)
      throw InputError::atByte(path, d.size(),
                               "file ends early: " + layout + ", but the file has " +
                                   std::to_string(d.size()) + " (truncated file?)");
    throw InputError::atByte(path, h.dataOffset,
                             "the Fortran record markers do not match " + layout + " (records of " +
                                 std::to_string(4 * r) + " and " + std::to_string(5 * n * r) + " bytes)");
  }
  Solution s;
  s.real = match->real;
  ByteReader r(d, path, match->h.big);
  r.seek(match->h.dataOffset);
  uint64_t rb = static_cast<uint64_t>(s.real);
  if (match->h.records) expectMarker(r, 4 * rb, "start of the header record");
  static const char* headerNames[4] = {"fsmach", "alpha", "re", "time"};
  for (int i = 0; i < 4; ++i)
    s.header[i] = s.real == 4 ? r.read<float>(headerNames[i]) : r.read<double>(headerNames[i]);
  if (match->h.records) {
    expectMarker(r, 4 * rb, "end of the header record");
    expectMarker(r, 5 * n * rb, "start of the q record");
  }
  static const char* qNames[5] = {"density (q1)", "x-momentum (q2)", "y-momentum (q3)", "z-momentum (q4)",
                                  "stagnation energy (q5)"};
  for (int i = 0; i < 5; ++i) readReals(r, s.real, n, s.q[i], qNames[i], "point");
  if (match->h.records) expectMarker(r, 5 * n * rb, "end of the q record");
  s.trailing = r.remaining();
  return s;
}

// det[b-a, c-a, d-a] in double, as the derived .off files were made: a tet with a repeated
// position at its first vertex (Blunt Fin's plate) gives exactly 0 and is left as it is.
double orient(const double* p, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  const double* A = p + 3 * size_t(a);
  const double* B = p + 3 * size_t(b);
  const double* C = p + 3 * size_t(c);
  const double* D = p + 3 * size_t(d);
  double ux = B[0] - A[0], uy = B[1] - A[1], uz = B[2] - A[2];
  double vx = C[0] - A[0], vy = C[1] - A[1], vz = C[2] - A[2];
  double wx = D[0] - A[0], wy = D[1] - A[1], wz = D[2] - A[2];
  return ux * (vy * wz - vz * wy) + uy * (vz * wx - vx * wz) + uz * (vx * wy - vy * wx);
}

}  // namespace

RawMesh readPlot3d(const std::string& gridPath, const std::string& solutionPath) {
  std::string gridBytes = readFileBytes(gridPath);
  Grid g = readGrid(gridPath, gridBytes);
  gridBytes.clear();
  gridBytes.shrink_to_fit();

  const uint64_t ni = g.h.dims[0], nj = g.h.dims[1], nk = g.h.dims[2], n = g.h.points;
  if (n > UINT32_MAX)
    throw InputError::atByte(gridPath, g.h.dimsOffset,
                             dimsText(g.h.dims) + " points do not fit 32-bit vertex indices");
  RawMesh mesh;
  mesh.source = gridPath;
  mesh.positions.resize(3 * n);
  for (uint64_t v = 0; v < n; ++v) {
    mesh.positions[3 * v] = g.x[v];
    mesh.positions[3 * v + 1] = g.y[v];
    mesh.positions[3 * v + 2] = g.z[v];
  }
  g.x = {};
  g.y = {};
  g.z = {};
  mesh.notes.push_back("PLOT3D grid " + dimsText(g.h.dims) + ", " + describeVariant(g.h) + ", " +
                       (g.real == 4 ? "float32" : "float64") + (g.iblank ? ", with IBLANK" : ", no IBLANK"));
  if (g.iblank) {
    uint64_t blanked = 0, fringe = 0, other = 0;
    for (int32_t b : g.blank) {
      if (b == 0)
        ++blanked;
      else if (b < 0)
        ++fringe;
      else if (b != 1)
        ++other;
    }
    mesh.notes.push_back("IBLANK: " + std::to_string(blanked) + " blanked points (0), " +
                         std::to_string(fringe) + " fringe/interpolation points (<0), " +
                         std::to_string(other) +
                         " points on other-grid boundaries (>1); all points are kept");
  }

  // The 5-tet split of the datasets README. The hexes are visited k fastest, then j, then
  // i: that is the order of the tets in bluntfin.off, post.off and comb.off (the README
  // says "i fastest, then j, then k", which the files contradict).
  if (ni >= 2 && nj >= 2 && nk >= 2) {
    uint64_t hexes = (ni - 1) * (nj - 1) * (nk - 1);
    mesh.tets.reserve(20 * hexes);
    static const int even[5][4] = {{0, 1, 3, 4}, {2, 1, 6, 3}, {5, 1, 4, 6}, {7, 3, 6, 4}, {1, 3, 4, 6}};
    static const int odd[5][4] = {{1, 0, 2, 5}, {3, 0, 7, 2}, {4, 0, 5, 7}, {6, 2, 7, 5}, {0, 2, 5, 7}};
    uint64_t swapped = 0;
    const double* pos = mesh.positions.data();
    for (uint64_t i = 0; i + 1 < ni; ++i)
      for (uint64_t j = 0; j + 1 < nj; ++j)
        for (uint64_t k = 0; k + 1 < nk; ++k) {
          auto id = [&](uint64_t a, uint64_t b, uint64_t c) {
            return static_cast<uint32_t>(a + ni * (b + nj * c));
          };
          const uint32_t p[8] = {
              id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
              id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
          const int(*split)[4] = (i + j + k) % 2 == 0 ? even : odd;
          for (int t = 0; t < 5; ++t) {
            uint32_t a = p[split[t][0]], b = p[split[t][1]], c = p[split[t][2]], d = p[split[t][3]];
            if (orient(pos, a, b, c, d) < 0) {
              std::swap(c, d);
              ++swapped;
            }
            mesh.tets.insert(mesh.tets.end(), {a, b, c, d});
          }
        }
    mesh.notes.push_back("split " + std::to_string(hexes) + " hexahedra into " + std::to_string(5 * hexes) +
                         " tets (5 each, alternating parity); swapped the last two vertices of " +
                         std::to_string(swapped) + " negative tets");
  } else {
    mesh.notes.push_back("grid " + dimsText(g.h.dims) + " has no hexahedra (a dimension is 1): no tets");
  }

  if (solutionPath.empty()) {
    mesh.notes.push_back("no solution (q) file: geometry only");
    return mesh;
  }
  Solution s;
  try {
    std::string qBytes = readFileBytes(solutionPath);
    s = readSolution(solutionPath, qBytes, g, gridPath);
  } catch (const InputError& e) {
    // Name the grid too: the user gave (or the harness ran on) the grid file.
    std::string what = e.what();
    if (what.find(gridPath) == std::string::npos)
      throw InputError(what + " (solution file of the grid " + gridPath + ")");
    throw;
  }

  char buf[200];
  std::snprintf(buf, sizeof buf, "PLOT3D solution %s: fsmach %.6g, alpha %.6g, re %.6g, time %.6g",
                solutionPath.c_str(), s.header[0], s.header[1], s.header[2], s.header[3]);
  mesh.notes.push_back(buf);
  if (s.trailing > 0)
    mesh.notes.push_back("ignored " + std::to_string(s.trailing) + " trailing bytes after the q arrays of " +
                         solutionPath);

  static const char* names[5] = {"density", "momentum_x", "momentum_y", "momentum_z", "energy"};
  // Derived like VTK's PLOT3D reader: ideal gas, gamma 1.4; a zero density counts as 1
  // (VTK's guard) so that the derived fields stay finite.
  constexpr double gamma = 1.4;
  std::vector<double> pressure(n), speed(n);
  uint64_t zeroDensity = 0;
  for (uint64_t v = 0; v < n; ++v) {
    double rho = s.q[0][v];
    if (rho == 0) {
      rho = 1;
      ++zeroDensity;
    }
    double mx = s.q[1][v], my = s.q[2][v], mz = s.q[3][v], e = s.q[4][v];
    double m2 = mx * mx + my * my + mz * mz;
    pressure[v] = (gamma - 1) * (e - 0.5 * m2 / rho);
    speed[v] = std::sqrt(m2) / std::abs(rho);
  }
  if (zeroDensity > 0)
    mesh.notes.push_back(std::to_string(zeroDensity) +
                         " points have density 0: pressure and velocity_magnitude use density 1 there");
  for (int i = 0; i < 5; ++i) mesh.fields.push_back({names[i], std::move(s.q[i])});
  mesh.fields.push_back({"pressure", std::move(pressure)});
  mesh.fields.push_back({"velocity_magnitude", std::move(speed)});
  return mesh;
}

}  // namespace photic
