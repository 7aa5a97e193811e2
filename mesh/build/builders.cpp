#include "mesh/build/builders.h"

#include <cstdio>

#include "core/error.h"
#include "mesh/build/analytic_fields.h"
#include "mesh/build/cgal_implicit.h"
#include "mesh/build/cgal_points.h"
#include "mesh/build/cgal_surface.h"
#include "mesh/build/closed_surface.h"
#include "mesh/build/grid.h"
#include "mesh/build/tetgen_builder.h"
#include "mesh/io/point_samples.h"
#include "mesh/io/surface_read.h"

namespace photic {

namespace {

constexpr const char* kSignedDistance = "signed_distance";

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string vec(const glm::dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v.x, v.y, v.z);
  return buf;
}

}  // namespace

RawMesh buildFromDesc(const GridBuildDesc& g) {
  GridSpec spec;
  spec.points = {uint32_t(g.points.x), uint32_t(g.points.y), uint32_t(g.points.z)};
  spec.lo = g.lo;
  spec.hi = g.hi;
  spec.split = g.split == "five" ? GridSplit::Five : GridSplit::Six;
  std::vector<std::pair<std::string, ScalarFunction>> fields;
  for (const std::string& name : g.fields) fields.emplace_back(name, analyticField(name, uint64_t(g.seed)));
  RawMesh raw = buildGrid(spec, fields);
  raw.notes.push_back("grid " + raw.source.substr(5) + " over " + vec(g.lo) + " - " + vec(g.hi) + ", " + g.split +
                      " tets per cell");
  return raw;
}

RawMesh buildFromDesc(const TetgenBuildDesc& d) {
  // Unknown field names fail before any meshing.
  std::vector<std::pair<std::string, ScalarFunction>> analytic;
  for (const std::string& name : d.fields)
    if (name != kSignedDistance) analytic.emplace_back(name, analyticField(name, uint64_t(d.seed)));

  TriangleMesh surface = readSurface(d.surface);
  ClosedSurfaceReport check = prepareClosedSurface(surface, d.surface);
  std::vector<std::pair<uint32_t, uint32_t>> crossing = selfIntersections(surface, d.surface);
  if (!crossing.empty())
    throw InputError::inFile(d.surface, "self-intersecting surface: " + std::to_string(crossing.size()) +
                                            " pairs of triangles intersect (first: triangles " +
                                            std::to_string(crossing[0].first) + " and " + std::to_string(crossing[0].second) +
                                            "); TetGen needs a surface that bounds a volume");

  TetgenOptions options;
  options.radiusEdgeRatio = d.quality;
  options.maxVolume = d.maxVolume;
  if (d.refineLo || d.refineCenter) {
    RefineRegion region;
    region.sphere = bool(d.refineCenter);
    if (region.sphere) {
      region.center = *d.refineCenter;
      region.radius = d.refineRadius;
    } else {
      region.lo = *d.refineLo;
      region.hi = *d.refineHi;
    }
    region.maxVolume = d.refineMaxVolume;
    options.refine = region;
  }
  RawMesh raw = tetrahedralizeSurface(surface, d.surface, options);
  std::string what = "surface " + std::to_string(surface.triangleCount()) + " triangles, " +
                     std::to_string(surface.vertexCount()) + " vertices, " + std::to_string(check.components) + " component(s)";
  if (check.flippedTriangles) what += ", " + std::to_string(check.flippedTriangles) + " triangles reoriented";
  if (check.droppedVertices) what += ", " + std::to_string(check.droppedVertices) + " unused vertices dropped";
  raw.notes.insert(raw.notes.begin(), what);
  if (options.refine) {
    const RefineRegion& r = *options.refine;
    raw.notes.push_back("refinement " + (r.sphere ? "sphere " + vec(r.center) + " r " + number(r.radius)
                                                  : "box " + vec(r.lo) + " - " + vec(r.hi)) +
                        ": tets up to " + number(r.maxVolume));
  }
  for (const std::string& name : d.fields)
    if (name == kSignedDistance) raw.fields.push_back({name, signedDistance(surface, raw.positions)});
  for (const auto& [name, f] : analytic) addField(raw, name, f);
  // Fields in the order asked for.
  std::vector<RawField> ordered;
  for (const std::string& name : d.fields) ordered.push_back(std::move(raw.fields[size_t(raw.findField(name))]));
  raw.fields = std::move(ordered);
  return raw;
}

RawMesh buildFromDesc(const ImplicitBuildDesc& d) {
  ScalarFunction f = analyticField(d.function, uint64_t(d.seed));
  ImplicitOptions o;
  o.lo = d.lo;
  o.hi = d.hi;
  o.level = d.level;
  o.facetAngle = d.facetAngle;
  o.facetSize = d.facetSize;
  o.facetDistance = d.facetDistance;
  o.cellRadiusEdge = d.cellRadiusEdge;
  o.cellSize = d.cellSize;
  o.seed = uint32_t(d.seed);
  RawMesh raw = meshImplicit(f, o);
  raw.source = "implicit " + d.function + " < " + number(d.level);
  raw.notes.push_back("CGAL Mesh_3: " + d.function + " < " + number(d.level) + " in " + vec(d.lo) + " - " + vec(d.hi) +
                      "; facet angle " + number(d.facetAngle) + ", size " + number(d.facetSize) + ", distance " +
                      number(d.facetDistance) + "; cell radius-edge " + number(d.cellRadiusEdge) + ", size " +
                      number(d.cellSize) + "; seed " + std::to_string(d.seed));
  addField(raw, d.function, f);
  return raw;
}

RawMesh buildFromDesc(const PointsBuildDesc& d) {
  PointSamples samples = readPointSamples(d.file, d.property);
  DelaunayTets dt = delaunayTets(samples.positions, d.file);
  std::vector<uint32_t> vertexOf(samples.count(), UINT32_MAX);
  RawMesh raw;
  raw.source = d.file;
  RawField field{samples.valueName, {}};
  size_t differing = 0;
  for (size_t i = 0; i < samples.count(); ++i) {
    if (dt.duplicateOf[i] != i) {
      differing += samples.values[i] != samples.values[dt.duplicateOf[i]];
      continue;
    }
    vertexOf[i] = uint32_t(field.values.size());
    raw.positions.insert(raw.positions.end(), samples.positions.begin() + 3 * i, samples.positions.begin() + 3 * i + 3);
    field.values.push_back(samples.values[i]);
  }
  raw.tets.reserve(dt.tets.size());
  for (uint32_t v : dt.tets) raw.tets.push_back(vertexOf[v]);
  raw.fields.push_back(std::move(field));
  raw.notes.push_back("CGAL Delaunay: " + std::to_string(samples.count()) + " samples, the tets of their convex hull");
  if (dt.duplicates)
    raw.notes.push_back("merged " + std::to_string(dt.duplicates) + " duplicate samples (the first kept; " +
                        std::to_string(differing) + " had a different value)");
  return raw;
}

std::optional<RawMesh> buildMesh(const MeshDesc& desc) {
  if (desc.grid) return buildFromDesc(*desc.grid);
  if (desc.tetgen) return buildFromDesc(*desc.tetgen);
  if (desc.implicit) return buildFromDesc(*desc.implicit);
  if (desc.points) return buildFromDesc(*desc.points);
  return std::nullopt;
}

}  // namespace photic
