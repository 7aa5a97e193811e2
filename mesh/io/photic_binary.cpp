#include "mesh/io/photic_binary.h"

#include <cstring>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "core/byte_reader.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/timer.h"

namespace photic {

namespace {

constexpr char kMagic[8] = {'P', 'H', 'O', 'T', 'I', 'C', 'T', 'M'};
constexpr char kEnd[8] = {'P', 'T', 'M', 'E', 'N', 'D', 0, 0};
constexpr uint32_t kVersion = 1;

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void putArray(const T* p, size_t n) {
    out.append(reinterpret_cast<const char*>(p), n * sizeof(T));
  }
  void putString(const std::string& s) {
    put(static_cast<uint32_t>(s.size()));
    out += s;
  }
  std::string out;
};

std::string getString(ByteReader& in, const char* what) {
  uint32_t len = in.read<uint32_t>(what);
  in.require(len, what);
  std::string s(in.data().substr(in.offset(), len));
  in.skip(len, what);
  return s;
}

uint64_t* reportCounts(ValidationReport& r, int i) {
  uint64_t* c[8] = {&r.inputVertices,  &r.inputTets,          &r.flippedTets,        &r.zeroVolumeTets,
                    &r.repeatedIndexTets, &r.duplicateTets,   &r.unusedVertices,     &r.nearDegenerateTets};
  return c[i];
}

}  // namespace

void writePhoticBinary(const TetMesh& mesh, const std::string& path) {
  static_assert(std::endian::native == std::endian::little, "the .ptm writer assumes a little-endian machine");
  Writer w;
  w.putArray(kMagic, 8);
  w.put(kVersion);
  w.put(uint32_t{0x01020304});
  w.put(uint64_t{mesh.vertexCount()});
  w.put(uint64_t{mesh.tetCount()});
  w.put(uint64_t{mesh.boundaryFaces.size()});
  w.put(uint64_t{mesh.fields.size()});
  w.put(uint64_t{mesh.report.notes.size()});
  w.put(mesh.boundaryComponents);
  const Normalization& nz = mesh.normalization;
  for (double d : {nz.center.x, nz.center.y, nz.center.z, nz.scale, mesh.dataMin.x, mesh.dataMin.y, mesh.dataMin.z,
                   mesh.dataMax.x, mesh.dataMax.y, mesh.dataMax.z})
    w.put(d);
  ValidationReport r = mesh.report;
  for (int i = 0; i < 8; ++i) w.put(*reportCounts(r, i));
  w.put(r.sameSideFacePairs);
  w.putString(mesh.source);
  for (const std::string& s : r.notes) w.putString(s);
  w.putArray(&mesh.positions[0].x, 3 * mesh.vertexCount());
  w.putArray(&mesh.tets[0].x, 4 * mesh.tetCount());
  w.putArray(mesh.neighbors.data(), mesh.neighbors.size());
  w.putArray(mesh.boundaryFaces.data(), mesh.boundaryFaces.size());
  for (const Field& f : mesh.fields) {
    w.putString(f.name);
    w.put(f.minValue);
    w.put(f.maxValue);
    w.putArray(f.values.data(), f.values.size());
  }
  w.putArray(kEnd, 8);
  writeFileAtomic(path, w.out);
}

TetMesh readPhoticBinary(const std::string& path) {
  Timer timer;
  std::string bytes = readFileBytes(path);
  ByteReader in(bytes, path, false);
  in.require(8, "the PHOTICTM magic");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) in.fail("not a photic binary mesh (no PHOTICTM magic)");
  in.skip(8, "magic");
  uint32_t version = in.read<uint32_t>("version");
  if (version != kVersion)
    in.fail("unsupported .ptm version " + std::to_string(version) + " (this photic reads version 1)");
  if (in.read<uint32_t>("byte-order mark") != 0x01020304) in.fail("wrong byte order mark");
  uint64_t n = in.read<uint64_t>("vertex count"), m = in.read<uint64_t>("tet count");
  uint64_t b = in.read<uint64_t>("boundary face count"), nf = in.read<uint64_t>("field count");
  uint64_t notes = in.read<uint64_t>("note count");
  TetMesh mesh;
  mesh.boundaryComponents = in.read<uint32_t>("boundary components");
  double d[10];
  for (double& x : d) x = in.read<double>("normalisation");
  mesh.normalization.center = {d[0], d[1], d[2]};
  mesh.normalization.scale = d[3];
  mesh.dataMin = {d[4], d[5], d[6]};
  mesh.dataMax = {d[7], d[8], d[9]};
  for (int i = 0; i < 8; ++i) *reportCounts(mesh.report, i) = in.read<uint64_t>("report");
  mesh.report.sameSideFacePairs = in.read<uint64_t>("report");
  mesh.source = getString(in, "source name");
  in.checkFits(notes, 4, "notes");
  for (uint64_t i = 0; i < notes; ++i) mesh.report.notes.push_back(getString(in, "note"));
  if (m == 0 || m >= (1ull << 30)) in.fail("bad tet count " + std::to_string(m));
  in.checkFits(n, 12, "vertex positions");
  mesh.positions.resize(n);
  in.readArray<float>(&mesh.positions[0].x, 3 * n, "vertex positions");
  in.checkFits(m, 32, "tets and neighbours");
  mesh.tets.resize(m);
  in.readArray<uint32_t>(&mesh.tets[0].x, 4 * m, "tets");
  mesh.neighbors.resize(4 * m);
  in.readArray<uint32_t>(mesh.neighbors.data(), 4 * m, "neighbours");
  in.checkFits(b, 4, "boundary faces");
  mesh.boundaryFaces.resize(b);
  in.readArray<uint32_t>(mesh.boundaryFaces.data(), b, "boundary faces");
  in.checkFits(nf, 12, "fields");
  for (uint64_t i = 0; i < nf; ++i) {
    Field f;
    f.name = getString(in, "field name");
    f.minValue = in.read<float>("field minimum");
    f.maxValue = in.read<float>("field maximum");
    f.values.resize(n);
    in.readArray<float>(f.values.data(), n, "field values");
    mesh.fields.push_back(std::move(f));
  }
  in.require(8, "the end marker");
  if (std::memcmp(bytes.data() + in.offset(), kEnd, 8) != 0) in.fail("end marker missing: damaged file");
  bytes = {};
  mesh.times.parse = timer.seconds();

  // Everything the renderer will index is checked once here.
  timer.reset();
  bool ok = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, m, 8192), true,
      [&](const tbb::blocked_range<size_t>& r, bool good) {
        for (size_t t = r.begin(); t != r.end() && good; ++t) {
          for (int k = 0; k < 4; ++k) {
            good &= mesh.tets[t][k] < n;
            uint32_t c = mesh.neighbors[4 * t + k];
            if (c == kBoundary) continue;
            good &= codeTet(c) < m && mesh.neighbors[c] == faceCode(static_cast<uint32_t>(t), k);
          }
        }
        return good;
      },
      [](bool a, bool c) { return a && c; });
  if (!ok) throw InputError::inFile(path, "damaged file: a tet index or neighbour code is inconsistent");
  for (uint32_t c : mesh.boundaryFaces)
    if (codeTet(c) >= m || mesh.neighbors[c] != kBoundary)
      throw InputError::inFile(path, "damaged file: a boundary face code is inconsistent");
  mesh.times.validate = timer.seconds();
  timer.reset();
  mesh.computeGeometry();
  mesh.times.geometry = timer.seconds();
  return mesh;
}

}  // namespace photic
