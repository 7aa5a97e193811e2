// PLOT3D reader: small grids written here in every supported variant, the broken-file
// corpus, and the three PLOT3D data sets against their derived .off files.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/io/mesh_io.h"
#include "test_support.h"

namespace photic {
namespace {

namespace fs = std::filesystem;

// Writes PLOT3D bytes in a chosen byte order, precision and record layout.
struct Writer {
  bool big = false;
  bool records = false;
  bool float64 = false;
  std::string out;

  template <class T>
  void put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big == (std::endian::native == std::endian::little)) std::reverse(b, b + sizeof(T));
    out.append(reinterpret_cast<char*>(b), sizeof(T));
  }
  void real(double v) {
    if (float64)
      put<double>(v);
    else
      put<float>(static_cast<float>(v));
  }
  // A record: the marker around it when records are on.
  template <class F>
  void record(size_t bytes, F body) {
    if (records) put<int32_t>(static_cast<int32_t>(bytes));
    size_t before = out.size();
    body();
    EXPECT_EQ(out.size() - before, bytes);
    if (records) put<int32_t>(static_cast<int32_t>(bytes));
  }
};

struct Variant {
  bool big = false, records = false, float64 = false, iblank = false;
  std::string name() const {
    return std::string(big ? "be" : "le") + (records ? "_rec" : "") + (float64 ? "_f64" : "") +
           (iblank ? "_ib" : "");
  }
};

struct Block {
  int ni, nj, nk;
  std::vector<double> x, y, z;
  std::vector<int32_t> iblank;
  std::vector<double> q[5];
  size_t points() const { return static_cast<size_t>(ni) * nj * nk; }
};

// A slightly sheared block: x = i (or -i mirrored), y = j + 0.25 i, z = k; q values that
// are exact in float32.
Block makeBlock(int ni, int nj, int nk, bool mirrored = false) {
  Block b{ni, nj, nk, {}, {}, {}, {}, {}};
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        b.x.push_back(mirrored ? -i : i);
        b.y.push_back(j + 0.25 * i);
        b.z.push_back(k);
      }
  size_t n = b.points();
  for (size_t v = 0; v < n; ++v) {
    b.iblank.push_back(v % 3 == 0 ? 0 : (v % 3 == 1 ? 1 : -1));
    b.q[0].push_back(0.5 + 0.25 * v);  // density
    b.q[1].push_back(0.125 * v);       // momentum
    b.q[2].push_back(-1.5);
    b.q[3].push_back(2.0);
    b.q[4].push_back(20.0 + v);  // energy
  }
  return b;
}

std::string gridBytes(const Block& b, const Variant& v) {
  Writer w{v.big, v.records, v.float64, {}};
  size_t n = b.points(), r = v.float64 ? 8 : 4;
  w.record(12, [&] {
    w.put<int32_t>(b.ni);
    w.put<int32_t>(b.nj);
    w.put<int32_t>(b.nk);
  });
  w.record(3 * n * r + (v.iblank ? 4 * n : 0), [&] {
    for (const auto* a : {&b.x, &b.y, &b.z})
      for (double d : *a) w.real(d);
    if (v.iblank)
      for (int32_t i : b.iblank) w.put<int32_t>(i);
  });
  return w.out;
}

std::string qBytes(const Block& b, const Variant& v, int ni = 0) {
  Writer w{v.big, v.records, v.float64, {}};
  size_t n = b.points(), r = v.float64 ? 8 : 4;
  w.record(12, [&] {
    w.put<int32_t>(ni ? ni : b.ni);
    w.put<int32_t>(b.nj);
    w.put<int32_t>(b.nk);
  });
  w.record(4 * r, [&] {
    for (double h : {0.5, 2.0, 1000.0, 7.0}) w.real(h);
  });
  w.record(5 * n * r, [&] {
    for (const auto& a : b.q)
      for (double d : a) w.real(d);
  });
  return w.out;
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The README's split, written out independently: corners, parity lists, swap if negative.
std::vector<uint32_t> referenceTets(const Block& b) {
  auto id = [&](int i, int j, int k) { return static_cast<uint32_t>(i + b.ni * (j + b.nj * k)); };
  static const int even[5][4] = {{0, 1, 3, 4}, {2, 1, 6, 3}, {5, 1, 4, 6}, {7, 3, 6, 4}, {1, 3, 4, 6}};
  static const int odd[5][4] = {{1, 0, 2, 5}, {3, 0, 7, 2}, {4, 0, 5, 7}, {6, 2, 7, 5}, {0, 2, 5, 7}};
  auto vol = [&](uint32_t a, uint32_t c1, uint32_t c2, uint32_t c3) {
    double u[3] = {b.x[c1] - b.x[a], b.y[c1] - b.y[a], b.z[c1] - b.z[a]};
    double v[3] = {b.x[c2] - b.x[a], b.y[c2] - b.y[a], b.z[c2] - b.z[a]};
    double w[3] = {b.x[c3] - b.x[a], b.y[c3] - b.y[a], b.z[c3] - b.z[a]};
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
  };
  // Hexes k fastest, then j, then i: the order of the tets in the derived .off files.
  std::vector<uint32_t> out;
  for (int i = 0; i + 1 < b.ni; ++i)
    for (int j = 0; j + 1 < b.nj; ++j)
      for (int k = 0; k + 1 < b.nk; ++k) {
        uint32_t p[8] = {id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                         id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        const int(*s)[4] = (i + j + k) % 2 == 0 ? even : odd;
        for (int t = 0; t < 5; ++t) {
          uint32_t q[4] = {p[s[t][0]], p[s[t][1]], p[s[t][2]], p[s[t][3]]};
          if (vol(q[0], q[1], q[2], q[3]) < 0) std::swap(q[2], q[3]);
          out.insert(out.end(), q, q + 4);
        }
      }
  return out;
}

void expectMatchesBlock(const RawMesh& m, const Block& b, const std::string& what) {
  size_t n = b.points();
  ASSERT_EQ(m.vertexCount(), n) << what;
  for (size_t v = 0; v < n; ++v) {
    EXPECT_EQ(m.positions[3 * v], b.x[v]) << what << " vertex " << v;
    EXPECT_EQ(m.positions[3 * v + 1], b.y[v]) << what << " vertex " << v;
    EXPECT_EQ(m.positions[3 * v + 2], b.z[v]) << what << " vertex " << v;
  }
  EXPECT_EQ(m.tets, referenceTets(b)) << what;
  ASSERT_EQ(m.fields.size(), 7u) << what;
  const char* names[7] = {"density", "momentum_x", "momentum_y",        "momentum_z",
                          "energy",  "pressure",   "velocity_magnitude"};
  for (int f = 0; f < 7; ++f) EXPECT_EQ(m.fields[f].name, names[f]) << what;
  for (int f = 0; f < 5; ++f) EXPECT_EQ(m.fields[f].values, b.q[f]) << what << " " << names[f];
  for (size_t v = 0; v < n; ++v) {
    double rho = b.q[0][v], mx = b.q[1][v], my = b.q[2][v], mz = b.q[3][v], e = b.q[4][v];
    double m2 = mx * mx + my * my + mz * mz;
    EXPECT_NEAR(m.fields[5].values[v], 0.4 * (e - 0.5 * m2 / rho), 1e-12) << what;
    EXPECT_NEAR(m.fields[6].values[v], std::sqrt(m2) / rho, 1e-12) << what;
  }
  EXPECT_TRUE(m.vertexLocation.empty());
  EXPECT_TRUE(m.tetLocation.empty());
}

std::string noteWith(const RawMesh& m, const std::string& text) {
  for (const std::string& n : m.notes)
    if (n.find(text) != std::string::npos) return n;
  return "";
}

std::string plot3dError(const std::string& grid, const std::string& q) {
  try {
    readPlot3d(grid, q);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Plot3dRead, EveryVariantOfSmallGrids) {
  std::string dir = test::tempDir("plot3d_variants");
  int checked = 0;
  for (int dims = 0; dims < 2; ++dims) {
    Block b = dims == 0 ? makeBlock(2, 2, 2) : makeBlock(3, 2, 2);
    for (int bits = 0; bits < 16; ++bits) {
      Variant v{(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0, (bits & 8) != 0};
      std::string grid = dir + "/g" + std::to_string(dims) + v.name() + "xyz.bin";
      std::string q = dir + "/g" + std::to_string(dims) + v.name() + "q.bin";
      writeBytes(grid, gridBytes(b, v));
      writeBytes(q, qBytes(b, v));
      RawMesh m = readPlot3d(grid, q);
      expectMatchesBlock(m, b, grid);
      EXPECT_EQ(m.source, grid);
      EXPECT_EQ(m.tetCount(), dims == 0 ? 5u : 10u);
      std::string layout = noteWith(m, "PLOT3D grid");
      EXPECT_NE(layout.find(v.big ? "big-endian" : "little-endian"), std::string::npos) << layout;
      EXPECT_EQ(layout.find("Fortran records") != std::string::npos, v.records) << layout;
      EXPECT_NE(layout.find(v.float64 ? "float64" : "float32"), std::string::npos) << layout;
      EXPECT_NE(layout.find(v.iblank ? "with IBLANK" : "no IBLANK"), std::string::npos) << layout;
      if (v.iblank) {
        size_t n = b.points(), zero = (n + 2) / 3, neg = n / 3;
        EXPECT_NE(noteWith(m, "IBLANK:")
                      .find(std::to_string(zero) + " blanked points (0), " + std::to_string(neg) + " fringe"),
                  std::string::npos)
            << noteWith(m, "IBLANK:");
      }
      // readMesh pairs the files by name.
      EXPECT_EQ(readMesh(grid).tets, m.tets);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 32);
}

TEST(Plot3dRead, UnitCubeTetsByHand) {
  // v(i,j,k) = i + 2j + 4k; hex (0,0,0) is even: (p0,p1,p3,p4) (p2,p1,p6,p3) (p5,p1,p4,p6)
  // (p7,p3,p6,p4) (p1,p3,p4,p6) with p = 0 1 3 2 4 5 7 6; all positive on a unit cube...
  std::string dir = test::tempDir("plot3d_cube");
  Block b = makeBlock(2, 2, 2);
  for (double& y : b.y) y = std::floor(y);  // undo the shear: a unit cube
  Variant v;
  writeBytes(dir + "/cxyz.bin", gridBytes(b, v));
  RawMesh m = readPlot3d(dir + "/cxyz.bin", "");
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{0, 1, 2, 4, 3, 1, 7, 2, 5, 1, 4, 7, 6, 2, 7, 4, 1, 2, 4, 7}));
  EXPECT_TRUE(m.fields.empty());  // no solution file: geometry only
  // ...and all negative when mirrored, so each gets its last two indices swapped.
  Block mirrored = makeBlock(2, 2, 2, true);
  for (double& y : mirrored.y) y = std::floor(y);
  writeBytes(dir + "/mxyz.bin", gridBytes(mirrored, v));
  m = readPlot3d(dir + "/mxyz.bin", "");
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{0, 1, 4, 2, 3, 1, 2, 7, 5, 1, 7, 4, 6, 2, 4, 7, 1, 2, 7, 4}));
  EXPECT_NE(noteWith(m, "swapped").find("of 5 negative"), std::string::npos) << noteWith(m, "swapped");
}

TEST(Plot3dRead, TwoHexesShareTheirFaceDiagonal) {
  // Parity alternation: the x = 1 face of hex 0 and of hex 1 is cut the same way, so each
  // of its two triangles belongs to exactly one tet on each side.
  std::string dir = test::tempDir("plot3d_conform");
  Block b = makeBlock(3, 2, 2);
  writeBytes(dir + "/gxyz.bin", gridBytes(b, Variant{}));
  RawMesh m = readPlot3d(dir + "/gxyz.bin", "");
  std::map<std::vector<uint32_t>, int> faces;
  for (size_t t = 0; t < m.tetCount(); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      std::vector<uint32_t> f;
      for (int c = 0; c < 4; ++c)
        if (c != skip) f.push_back(m.tets[4 * t + static_cast<size_t>(c)]);
      std::sort(f.begin(), f.end());
      bool onPlane = std::all_of(f.begin(), f.end(), [&](uint32_t v) { return b.x[v] == 1.0; });
      if (onPlane) ++faces[f];
    }
  ASSERT_EQ(faces.size(), 2u);
  for (const auto& [f, count] : faces) EXPECT_EQ(count, 2);
}

TEST(Plot3dRead, TrailingBytesOfTheSolutionAreIgnored) {
  std::string dir = test::tempDir("plot3d_trailing");
  Block b = makeBlock(3, 2, 2);
  Variant v{true, false, false, false};
  writeBytes(dir + "/gxyz.bin", gridBytes(b, v));
  writeBytes(dir + "/gq.bin", qBytes(b, v) + std::string(484, '\0'));
  RawMesh m = readPlot3d(dir + "/gxyz.bin", dir + "/gq.bin");
  expectMatchesBlock(m, b, "trailing");
  EXPECT_NE(noteWith(m, "ignored 484 trailing bytes"), "");
}

TEST(Plot3dRead, MultiGridHeaderWithOneGrid) {
  // Some writers start with ngrids (= 1 here), with or without records.
  std::string dir = test::tempDir("plot3d_multigrid");
  Block b = makeBlock(3, 2, 2);
  for (bool records : {false, true}) {
    Variant v{true, records, false, false};
    Writer w{true, records, false, {}};
    w.record(4, [&] { w.put<int32_t>(1); });
    writeBytes(dir + "/mxyz.bin", w.out + gridBytes(b, v));
    writeBytes(dir + "/mq.bin", w.out + qBytes(b, v));
    RawMesh m = readMesh(dir + "/mxyz.bin");
    expectMatchesBlock(m, b, records ? "multigrid records" : "multigrid");
    EXPECT_NE(noteWith(m, "ngrids=1 header"), "");
  }
}

TEST(Plot3dRead, ShippedLittleEndianIblankRecordPair) {
  // tests/data/plot3d: a 2x2x2 pair written by a script (not by this test's writer).
  std::string dir = test::testDataDir() + "/plot3d/";
  RawMesh m = readMesh(dir + "cube_le_iblank_recordsxyz.bin");
  EXPECT_EQ(m.vertexCount(), 8u);
  EXPECT_EQ(m.tetCount(), 5u);
  EXPECT_EQ(m.positions[3 * 7 + 1], 1.25);  // y = j + 0.25 i at (1,1,1)
  EXPECT_EQ(m.fields[0].values[7], 4.5);    // density 1 + 0.5 v
  EXPECT_NE(
      noteWith(m, "IBLANK:").find("1 blanked points (0), 1 fringe/interpolation points (<0), 1 points on"),
      std::string::npos)
      << noteWith(m, "IBLANK:");
}

TEST(Plot3dErrors, DimensionsOfTheSolutionMustMatch) {
  std::string dir = test::tempDir("plot3d_dims");
  Block b = makeBlock(3, 2, 2);
  writeBytes(dir + "/gxyz.bin", gridBytes(b, Variant{}));
  writeBytes(dir + "/gq.bin", qBytes(b, Variant{}, 4));
  std::string msg = plot3dError(dir + "/gxyz.bin", dir + "/gq.bin");
  EXPECT_NE(msg.find(dir + "/gq.bin: byte 0: solution dimensions 4x2x2 do not match the grid's 3x2x2"),
            std::string::npos)
      << msg;
}

TEST(Plot3dErrors, EveryCutOfAGridOrSolution) {
  // Truncated at every byte: an InputError naming the file, never a crash or a mesh.
  std::string dir = test::tempDir("plot3d_cuts");
  Block b = makeBlock(3, 2, 2);
  for (bool records : {false, true}) {
    Variant v{true, records, false, true};
    std::string grid = gridBytes(b, v), q = qBytes(b, v);
    writeBytes(dir + "/fullxyz.bin", grid);
    writeBytes(dir + "/fullq.bin", q);
    // Every byte through the headers, then every 5th (the arrays are alike).
    auto nextCut = [](size_t cut) { return cut < 64 ? cut + 1 : cut + 5; };
    for (size_t cut = 0; cut < grid.size(); cut = nextCut(cut)) {
      // Without records, a grid cut right after z is a valid grid without IBLANK.
      if (!records && cut == 12 + 12 * b.points()) continue;
      writeBytes(dir + "/cutxyz.bin", grid.substr(0, cut));
      std::string msg = plot3dError(dir + "/cutxyz.bin", dir + "/fullq.bin");
      EXPECT_NE(msg.find(dir + "/cutxyz.bin"), std::string::npos) << cut << ": " << msg;
    }
    for (size_t cut = 0; cut < q.size(); cut = nextCut(cut)) {
      writeBytes(dir + "/cutq.bin", q.substr(0, cut));
      std::string msg = plot3dError(dir + "/fullxyz.bin", dir + "/cutq.bin");
      EXPECT_NE(msg.find(dir + "/cutq.bin"), std::string::npos) << cut << ": " << msg;
      EXPECT_NE(msg.find(dir + "/fullxyz.bin"), std::string::npos) << cut << ": " << msg;
    }
  }
}

TEST(Plot3dErrors, RandomBytesNeverCrash) {
  std::string dir = test::tempDir("plot3d_random");
  Block b = makeBlock(3, 2, 2);
  std::string grid = gridBytes(b, Variant{}), q = qBytes(b, Variant{});
  uint32_t state = 99;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  for (int i = 0; i < 300; ++i) {
    std::string g = grid, s = q;
    for (int k = 0; k < 4; ++k) {
      g[next() % g.size()] = static_cast<char>(next());
      s[next() % s.size()] = static_cast<char>(next());
    }
    writeBytes(dir + "/rxyz.bin", g);
    writeBytes(dir + "/rq.bin", s);
    try {
      RawMesh m = readPlot3d(dir + "/rxyz.bin", dir + "/rq.bin");
      for (uint32_t v : m.tets) ASSERT_LT(v, m.vertexCount());
      for (const RawField& f : m.fields)
        for (double x : f.values) ASSERT_TRUE(std::isfinite(x));
    } catch (const InputError&) {
    }
  }
}

// Every tests/data/bad/plot3d_*xyz.bin: readMesh (which pairs the q file) fails with an
// InputError naming the grid file and holding the .expect text.
TEST(Plot3dErrors, BrokenCorpus) {
  EXPECT_GE(test::expectCorpusErrors("plot3d_", [](const std::string& f) { readMesh(f); }), 9);
}

TEST(Plot3dErrors, MissingSolutionNamesWhereItLooked) {
  std::string dir = test::tempDir("plot3d_missing_q");
  writeBytes(dir + "/meshxyz.bin", gridBytes(makeBlock(2, 2, 2), Variant{}));
  try {
    readMesh(dir + "/meshxyz.bin");
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("looked for '" + dir + "/meshq.bin'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--solution"), std::string::npos) << msg;
  }
  // With the solution named explicitly, any name works.
  writeBytes(dir + "/solution.dat", qBytes(makeBlock(2, 2, 2), Variant{}));
  ReadOptions options;
  options.plot3dSolution = dir + "/solution.dat";
  EXPECT_EQ(readMesh(dir + "/meshxyz.bin", options).fields.size(), 7u);
  // grid.x pairs with grid.q.
  writeBytes(dir + "/grid.x", gridBytes(makeBlock(2, 2, 2), Variant{}));
  writeBytes(dir + "/grid.q", qBytes(makeBlock(2, 2, 2), Variant{}));
  EXPECT_EQ(readMesh(dir + "/grid.x").fields.size(), 7u);
}

// --- the data sets

struct Pair {
  const char* grid;
  const char* q;
  const char* off;
  size_t verts, tets;
  const char* offField;  // which PLOT3D field the .off holds
};

void expectSameAsOff(const std::string& dir, const Pair& p) {
  RawMesh m = readPlot3d(dir + "/" + p.grid, dir + "/" + p.q);
  ASSERT_EQ(m.vertexCount(), p.verts) << p.grid;
  ASSERT_EQ(m.tetCount(), p.tets) << p.grid;
  RawMesh off = readOff(dir + "/" + p.off);
  ASSERT_EQ(off.vertexCount(), p.verts);
  EXPECT_TRUE(m.tets == off.tets) << p.grid << ": tets differ from " << p.off;
  size_t firstDiff = 0;
  while (firstDiff < off.tets.size() && m.tets[firstDiff] == off.tets[firstDiff]) ++firstDiff;
  EXPECT_EQ(firstDiff, off.tets.size()) << "first different tet " << firstDiff / 4;
  int field = m.findField(p.offField);
  ASSERT_GE(field, 0);
  size_t posDiff = 0, valueDiff = 0;
  for (size_t i = 0; i < m.positions.size(); ++i)
    posDiff += static_cast<float>(m.positions[i]) != static_cast<float>(off.positions[i]);
  for (size_t v = 0; v < p.verts; ++v)
    valueDiff += static_cast<float>(m.fields[static_cast<size_t>(field)].values[v]) !=
                 static_cast<float>(off.fields[0].values[v]);
  EXPECT_EQ(posDiff, 0u) << p.grid;
  EXPECT_EQ(valueDiff, 0u) << p.grid;
}

TEST(Plot3dDatasets, BluntFinIsExactlyBluntfinOff) {
  PHOTIC_REQUIRE_DATASETS(dir);
  expectSameAsOff(dir, {"bluntfin/bluntfinxyz.bin", "bluntfin/bluntfinq.bin", "bluntfin/bluntfin.off", 40960,
                        187395, "density"});
  // Written back as OFF (density, %.9g) it is byte for byte the derived file.
  RawMesh m = readMesh(dir + "/bluntfin/bluntfinxyz.bin");
  EXPECT_EQ(m.fields[0].name, "density");
  EXPECT_NE(noteWith(m, "ignored 484 trailing bytes"), "");
  std::string out = test::tempDir("plot3d_bluntfin") + "/b.off";
  writeOff(m, out);
  EXPECT_TRUE(readFileBytes(out) == readFileBytes(dir + "/bluntfin/bluntfin.off"));
  // README: pressure 0.260-10.01, velocity magnitude 0-3.123.
  auto range = [&](const char* name) {
    const std::vector<double>& v = m.fields[static_cast<size_t>(m.findField(name))].values;
    return std::make_pair(*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
  };
  EXPECT_NEAR(range("pressure").first, 0.260, 1e-3);
  EXPECT_NEAR(range("pressure").second, 10.01, 1e-2);
  EXPECT_NEAR(range("velocity_magnitude").first, 0, 1e-9);
  EXPECT_NEAR(range("velocity_magnitude").second, 3.123, 1e-3);
  EXPECT_NEAR(range("density").first, 0.1926, 1e-4);
  EXPECT_NEAR(range("energy").second, 25.16, 1e-2);
}

TEST(Plot3dDatasets, OxygenPostIsExactlyPostOff) {
  PHOTIC_REQUIRE_DATASETS(dir);
  expectSameAsOff(dir, {"oxygen_post/postxyz.bin", "oxygen_post/postq.bin", "oxygen_post/post.off", 109744,
                        513375, "energy"});
}

TEST(Plot3dDatasets, OxygenPostIblankAndPressure) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readMesh(dir + "/oxygen_post/postxyz.bin");
  EXPECT_EQ(m.vertexCount(), 109744u);
  EXPECT_EQ(m.tetCount(), 513375u);
  // README: IBLANK is 1 for 105,412 points and -1 for 4,332; all points are used.
  EXPECT_NE(noteWith(m, "IBLANK:").find("0 blanked points (0), 4332 fringe"), std::string::npos)
      << noteWith(m, "IBLANK:");
  const auto& rho = m.fields[0].values;
  const auto& q5 = m.fields[static_cast<size_t>(m.findField("energy"))].values;
  const auto& p = m.fields[static_cast<size_t>(m.findField("pressure"))].values;
  const auto& speed = m.fields[static_cast<size_t>(m.findField("velocity_magnitude"))].values;
  const auto& mx = m.fields[1].values;
  const auto& my = m.fields[2].values;
  const auto& mz = m.fields[3].values;
  double pmin = 1e300, pmax = -1e300, smax = 0;
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    ASSERT_EQ(rho[v], 1.0);  // incompressible: Q1 = 1, Q2..Q4 = velocity
    double v2 = mx[v] * mx[v] + my[v] * my[v] + mz[v] * mz[v];
    ASSERT_NEAR(p[v], 0.4 * (q5[v] - 0.5 * v2), 1e-12);
    pmin = std::min(pmin, p[v]);
    pmax = std::max(pmax, p[v]);
    smax = std::max(smax, speed[v]);
  }
  // README: VTK's PLOT3D pressure 0.4 (Q5 - |v|^2/2) goes from -0.2166 to 1.7583;
  // velocity magnitude 0-1.391.
  EXPECT_NEAR(pmin, -0.2166, 1e-4);
  EXPECT_NEAR(pmax, 1.7583, 1e-4);
  EXPECT_NEAR(smax, 1.391, 1e-3);
}

TEST(Plot3dDatasets, OxygenPostPressureEqualsVtkPostAtCommonPoints) {
  // README: vtk_post/post.vtk's Pressure equals this pressure at their common points
  // (every point of post.vtk is a grid point of postxyz.bin). Points are matched by their
  // float32 position; the seam duplicates are matched to either copy (same value).
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh grid = readMesh(dir + "/oxygen_post/postxyz.bin");
  RawMesh small;
  try {
    small = readVtkLegacy(dir + "/vtk_post/post.vtk");
  } catch (const std::exception& e) {
    GTEST_SKIP() << "VTK legacy reader failed on post.vtk: " << e.what();
  }
  int pressure = small.findField("Pressure");
  if (small.vertexCount() == 0 || pressure < 0)
    GTEST_SKIP() << "VTK legacy reader not ready (no Pressure field)";
  const std::vector<double>& gp = grid.fields[static_cast<size_t>(grid.findField("pressure"))].values;
  std::map<std::array<float, 3>, double> byPosition;
  for (size_t v = 0; v < grid.vertexCount(); ++v)
    byPosition[{static_cast<float>(grid.positions[3 * v]), static_cast<float>(grid.positions[3 * v + 1]),
                static_cast<float>(grid.positions[3 * v + 2])}] = gp[v];
  size_t found = 0;
  double worst = 0;
  for (size_t v = 0; v < small.vertexCount(); ++v) {
    auto it = byPosition.find({static_cast<float>(small.positions[3 * v]),
                               static_cast<float>(small.positions[3 * v + 1]),
                               static_cast<float>(small.positions[3 * v + 2])});
    if (it == byPosition.end()) continue;
    ++found;
    worst = std::max(worst, std::abs(it->second - small.fields[static_cast<size_t>(pressure)].values[v]));
  }
  EXPECT_EQ(found, small.vertexCount());
  EXPECT_LT(worst, 1e-6);
}

TEST(Plot3dDatasets, CombustorIsExactlyCombOff) {
  PHOTIC_REQUIRE_DATASETS(dir);
  expectSameAsOff(
      dir, {"combustor/combxyz.bin", "combustor/combq.bin", "combustor/comb.off", 47025, 215040, "density"});
  RawMesh m = readMesh(dir + "/combustor/combxyz.bin");
  EXPECT_EQ(m.vertexCount(), 47025u);
  EXPECT_EQ(m.tetCount(), 215040u);
}

}  // namespace
}  // namespace photic
