// TetGen translation unit (TETLIBRARY: terminatetetgen throws its exit code as an int).
#include "mesh/build/tetgen_builder.h"

#include <tetgen.h>

#include <cstdio>

#include "core/error.h"

namespace photic {

namespace {

// TetGen's refinement callback takes no user data: the region of the call in progress.
thread_local const RefineRegion* activeRegion = nullptr;

double tetVolume(const double* a, const double* b, const double* c, const double* d) {
  glm::dvec3 pa(a[0], a[1], a[2]);
  return glm::dot(glm::dvec3(b[0], b[1], b[2]) - pa,
                  glm::cross(glm::dvec3(c[0], c[1], c[2]) - pa, glm::dvec3(d[0], d[1], d[2]) - pa)) / 6.0;
}

bool tooLargeInRegion(REAL* a, REAL* b, REAL* c, REAL* d, REAL*, REAL) {
  glm::dvec3 centroid = (glm::dvec3(a[0], a[1], a[2]) + glm::dvec3(b[0], b[1], b[2]) + glm::dvec3(c[0], c[1], c[2]) +
                         glm::dvec3(d[0], d[1], d[2])) / 4.0;
  return activeRegion->contains(centroid) && std::abs(tetVolume(a, b, c, d)) > activeRegion->maxVolume;
}

std::string diagnosis(int code) {
  switch (code) {
    case 1: return "out of memory";
    case 2: return "internal error (a TetGen bug)";
    case 3: return "the input surface intersects itself";
    case 4: return "a very small input feature was detected (nearly coincident vertices or edges)";
    case 5: return "two very close input facets were detected";
    case 10: return "an input error was detected";
  }
  return "failed with code " + std::to_string(code);
}

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

bool RefineRegion::contains(const glm::dvec3& p) const {
  if (sphere) return glm::dot(p - center, p - center) <= radius * radius;
  return glm::all(glm::greaterThanEqual(p, lo)) && glm::all(glm::lessThanEqual(p, hi));
}

RawMesh tetrahedralizeSurface(const TriangleMesh& surface, const std::string& name, const TetgenOptions& options) {
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = int(surface.positions.size());
  in.pointlist = new REAL[3 * surface.positions.size()];
  for (size_t v = 0; v < surface.positions.size(); ++v)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * v + k] = surface.positions[v][k];
  in.numberoffacets = int(surface.triangles.size());
  in.facetlist = new tetgenio::facet[surface.triangles.size()];
  in.facetmarkerlist = nullptr;
  for (size_t t = 0; t < surface.triangles.size(); ++t) {
    tetgenio::facet& f = in.facetlist[t];
    tetgenio::init(&f);
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&f.polygonlist[0]);
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) f.polygonlist[0].vertexlist[k] = int(surface.triangles[t][k]);
  }

  // p: a piecewise linear complex; z: 0-based; Q: quiet. A refinement region needs TetGen's
  // refinement loop, which only runs with -q: an effectively unbounded ratio then.
  double ratio = options.radiusEdgeRatio > 0 ? options.radiusEdgeRatio : (options.refine ? 1000.0 : 0.0);
  std::string switches = "pzQ";
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "q" + std::string.
  if (ratio > 0) switches.append("q").append(formatNumber(ratio));
  if (options.maxVolume > 0) switches.append("a").append(formatNumber(options.maxVolume));
  tetgenbehavior behavior;
  std::vector<char> buffer(switches.begin(), switches.end());
  buffer.push_back('\0');
  if (!behavior.parse_commandline(buffer.data())) throw Error("TetGen refused the switches " + switches);
  // The exact values, not their printed form.
  if (ratio > 0) behavior.minratio = ratio;
  if (options.maxVolume > 0) behavior.maxvolume = options.maxVolume;
  if (options.refine) {
    in.tetunsuitable = tooLargeInRegion;
    activeRegion = &*options.refine;
  }
  try {
    tetrahedralize(&behavior, &in, &out);
  } catch (int code) {
    activeRegion = nullptr;
    if (code == 1 || code == 2) throw Error("TetGen on " + name + ": " + diagnosis(code));
    throw InputError::inFile(name, "TetGen: " + diagnosis(code));
  }
  activeRegion = nullptr;
  in.tetunsuitable = nullptr;

  RawMesh raw;
  raw.source = name;
  raw.positions.assign(out.pointlist, out.pointlist + 3 * size_t(out.numberofpoints));
  // TetGen's corner order is photic's (det[v1-v0, v2-v0, v3-v0] > 0); corners 5-10 (-o2) are not asked for.
  raw.tets.resize(4 * size_t(out.numberoftetrahedra));
  for (size_t t = 0; t < size_t(out.numberoftetrahedra); ++t)
    for (int k = 0; k < 4; ++k) raw.tets[4 * t + k] = uint32_t(out.tetrahedronlist[t * out.numberofcorners + k]);
  raw.notes.push_back("TetGen -" + switches + (options.refine ? " with a refinement region" : ""));
  return raw;
}

}  // namespace photic
