#pragma once
// The ray caster: Embree finds where each ray enters the mesh, a watertight walk through
// the face adjacency visits every cell it crosses, each cell segment is integrated with the
// (partially pre-integrated) transfer function, and isosurface crossings are shaded and
// composited in depth order. Front to back, premultiplied alpha.
//
// The walk works in the ray's own frame (u, v, d): every vertex is projected to (x, y, z)
// with z the depth along the ray; the ray is the origin of the (x, y) plane. The side of an
// edge (a, b) the ray passes is the sign of x_a y_b - y_a x_b, always computed with a < b by
// global vertex index and with ties counted as positive, so the two tets sharing a face
// agree bit for bit on which face the ray leaves through: no cracks, no double visits.
// render/CMakeLists.txt builds this file without floating-point contraction.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/scene.h"
#include "core/transfer_function.h"
#include "mesh/tet_mesh.h"
#include "render/entry_scene.h"
#include "render/pel.h"

namespace photic {

struct IsoSpec {
  float value = 0;
  glm::vec3 color{1.0f};
  float opacity = 1.0f;
  PelSpec pel;
};

struct LightSpec {
  LightKind kind = LightKind::Headlight;
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // directional: travel direction, unit
  glm::vec3 position{0.0f};                // point: unit-cube coordinates
  glm::vec3 color{1.0f};                   // colour times intensity
};

// Everything a frame needs besides the camera, in unit-cube coordinates.
struct RenderSettings {
  bool volume = true;
  RenderStyle style = RenderStyle::Shaded;
  Integrator integrator = Integrator::Table;
  std::vector<IsoSpec> isosurfaces;  // at most kMaxIsosurfaces
  std::vector<LightSpec> lights;
  ShadingDesc shading;
  glm::vec4 background{1.0f};
  float earlyTermination = 0.99f;
  int tileSize = 8;
  int maxSteps = 1 << 20;
  bool skipEmpty = true;  // empty-space skipping (Renderer::WalkRegion)
  int skipMargin = 0;     // layers of skippable tets walked anyway around the walked ones
  // The walk several rays at a time in vector lanes where the CPU has them
  // (render/packet_walk.inc); the same image bit for bit as the one-ray walk (but for rare
  // line pixels: PelHint).
  bool packets = true;
  // Its lanes: 0 the widest the CPU has (16 with AVX-512, 8 with AVX2), 8 or 16 to choose
  // (16 where the CPU has no AVX-512: 8).
  int packetWidth = 0;
  // Rays through pixels where no entry face's image reaches (EntryScene::coverage) skip
  // Embree's query: the same frame, fewer queries. Off only for the tests that compare.
  bool coverageCull = true;
  // With the cull, the faces rays enter by first are rasterised too (EntryScene::Coverage's
  // entries), and a ray whose pixel centre one holds enters there without asking Embree; the
  // entry point is where the ray meets that face's plane, in double. Off: Embree finds every
  // entry (the same faces but where a pixel centre lies on an edge, and entry points within
  // float rounding of these).
  bool rasterEntry = true;
  // With the raster, also every other face a pixel centre lies in, nearest first
  // (EntryScene::Coverage::later): a ray that entered by the raster's face and leaves the mesh
  // (or the walked part) enters again by the first of its pixel's that lies beyond, without
  // asking Embree. Off: Embree finds every re-entry.
  bool rasterReentry = true;
  // In the packet walk, line tests run 16 at a time in vector lanes on a CPU with AVX-512
  // (PelDetector::evaluateAll): a test at a hit that ends its ray (the surface, with or
  // without the line, reaches early termination) waits for the end of its tile, its pixel
  // written without the line and patched where the test finds one; at a surface the ray goes
  // on past, the ray pauses (it is parked, its lane takes another pixel) until the tile's
  // pixels run out, and goes on from the hit once its test is done. The same frames but where
  // the hint's starts (PelHint) meet other tets. Off: each test where its ray meets the surface.
  bool pelBatch = true;
  // The Frame's layers besides the colour: depth, normal and isoId of the first isosurface
  // hit, and the line layers. Off, they stay empty: for outputs that do not store them (all
  // but EXR), 20 of a frame's 36 bytes per pixel (29 of 45 with lines) that a first frame in
  // a process would otherwise fault in (docs/performance.md).
  bool hitLayers = true;
  // Whether the volume is integrated: the lines style draws only lines on the paper.
  bool drawsVolume() const { return volume && style != RenderStyle::Lines; }
};
constexpr int kMaxIsosurfaces = 32;

// Counters of one frame. Summed over threads in a fixed order: the same for every thread count.
struct RenderStats {
  uint64_t rays = 0;             // primary rays
  uint64_t raysInMesh = 0;       // rays that entered the mesh at least once
  uint64_t cellSteps = 0;        // cells crossed (segments integrated)
  uint64_t entryQueries = 0;     // Embree queries (first entries and re-entries)
  uint64_t reentries = 0;        // entries after leaving the mesh (non-convex boundary) or a skipped gap
  uint64_t isoHits = 0;
  uint64_t behindEyeSteps = 0;   // steps walked to reach an eye inside the mesh's bounds
  uint64_t ambiguousExits = 0;   // degenerate exit choices (ray exactly through an edge/vertex)
  uint64_t earlyTerminated = 0;
  uint64_t stepCapRays = 0;      // rays stopped by the step cap (a bug: see firstStepCapPixel)
  uint64_t packetSteps = 0;      // of cellSteps, those the vector walk took (the rest: one ray at a time)
  int packetWidth = 0;           // its lanes (8 or 16; 0: no packet walk)
  PelStats pel;                  // photic extremum line work
  // The step-capped ray first in row order (smallest y, then x): the same whatever the
  // threads and tiles.
  int firstStepCapX = -1, firstStepCapY = -1;
  uint32_t firstStepCapTet = kBoundary;
  double seconds = 0;
  void add(const RenderStats& o);
  // More step-capped rays (one, or another count's), the first of them at (x, y) in tet:
  // counted, and kept as the first if it comes before it in row order.
  void noteStepCap(int x, int y, uint32_t tet, uint64_t rays = 1);
};

// Per pixel: colour over the background, and the first isosurface hit.
struct Frame {
  int width = 0, height = 0;
  std::vector<glm::vec4> color;   // composited over the background (rgb not premultiplied by the background)
  std::vector<float> depth;       // distance from the eye to the first isosurface hit, data units; +inf if none
  std::vector<glm::vec3> normal;  // unit normal at that hit (facing the viewer); 0 if none
  std::vector<int32_t> isoId;     // index of that isosurface; -1 if none
  // Photic extremum lines, at the first hit of an isosurface with lines on that the test ran
  // at; empty when no isosurface has lines. Mask 1 on a line, 0 elsewhere; strength and scaled
  // (docs/pel.md) NaN where the test did not run, and an upper bound where one side point
  // already ruled the line out unless the isosurface's PelSpec::exactStrength is set.
  std::vector<uint8_t> lineMask;
  std::vector<float> lineStrength, lineScaled;
};

// One step of a traced ray, for `photic render --pixel`.
struct TraceStep {
  uint32_t tet;
  int entryFace, exitFace;  // local faces; -1 entry: the ray started inside
  float tIn, tOut;          // ray parameter (unit-cube lengths)
  float sIn, sOut;          // scalar at entry and exit
  bool reentry;             // the ray entered the mesh here after a gap (the raster's faces or Embree)
};

class Renderer {
 public:
  // Keeps references: mesh and the pre-integrator must outlive the renderer. The gradients are
  // copied (the line test's vertex records) and may be freed once it is built, and so may the
  // mesh's tets and neighbours (its walk records hold them); mesh.barycentric and mesh.insphere
  // are read while rendering (the line test's point location and stencil spacing).
  Renderer(const TetMesh& mesh, const FieldGradients& gradients, int field, const PreIntegrator& preintegrator);

  // progress, when given, is called now and then with (tiles done, tiles in all), from one
  // worker thread at a time.
  using Progress = std::function<void(int done, int total)>;
  Frame render(const Camera& camera, const RenderSettings& settings, RenderStats& stats,
               const Progress& progress = nullptr) const;
  // The colour of one pixel, and every cell its ray crosses. The ray enters where the frame's
  // would: by the face the frame's raster of entry faces gives the pixel (entryRaster), which
  // is computed for this one call unless raster (that of the same camera and settings) is
  // given; a caller that traces many pixels of a frame passes it.
  glm::vec4 tracePixel(const Camera& camera, const RenderSettings& settings, int x, int y,
                       std::vector<TraceStep>& steps, const EntryScene::Coverage* raster = nullptr) const;
  // The raster of the entry faces a frame of this camera and settings uses (empty where
  // render.coverage_cull or render.raster_entry is off).
  EntryScene::Coverage entryRaster(const Camera& camera, const RenderSettings& settings) const;

  // For the chord-length invariant: the ray's total in-mesh length by the walk, and the
  // total length of its chords between the entry and exit faces Embree finds, each chord's
  // ends computed in double on the faces' planes (unit-cube units).
  struct ChordCheck {
    double walkLength = 0, embreeLength = 0;
    int walkSegments = 0, embreeChords = 0;
    bool stepCap = false;
  };
  ChordCheck checkChords(const Ray& ray) const;

  const EntryScene& entryScene() const { return entry_; }
  // The line test as the frames run it (reading the walk's records).
  const PelDetector& pelDetector() const { return pel_; }
  // Whether this CPU runs the packet walk (AVX2), and whether a frame with these
  // settings uses it: settings.packets, and the table integrator when the volume is drawn.
  static bool packetsAvailable();
  bool usesPackets(const RenderSettings& settings) const;
  // The packet walk's lanes on this CPU: 16 (AVX-512), 8 (AVX2) or 0 (none); and those a
  // frame with these settings walks with (0: one ray at a time).
  static int widestPackets();
  int packetWidth(const RenderSettings& settings) const;

  // Empty-space skipping. The tets a frame must walk: those whose scalar range meets the
  // transfer function's non-zero attenuation (when the volume is drawn) or holds an isovalue.
  // The others add exactly nothing to a ray, so the walk leaves the mesh where it would enter
  // one, and an Embree scene of the walked part's boundary (faces of walked tets whose
  // neighbour is skipped or outside) finds where it enters again. Built per transfer
  // function and isovalues, kept for the next frames (a few at once).
  struct WalkRegion {
    std::vector<uint32_t> walkBits;  // bit t: tet t is walked
    // Per tet 4 bits, 8 tets per word: bit 4 (t mod 8) + f of word t / 8 says that the
    // neighbour across face f of tet t is walked (none: 0). The packet walk reads the word of
    // the cell it is in, with the cell's record, not the bit of the next cell once known.
    std::vector<uint32_t> exitMasks;
    std::unique_ptr<EntryScene> entry;
    uint64_t walkedTets = 0;
    double buildSeconds = 0;
    bool walked(uint32_t t) const { return (walkBits[t >> 5] >> (t & 31)) & 1u; }
  };
  // The region a frame with these settings walks; null when there is nothing worth skipping
  // (skipEmpty off, or fewer than 10 % of the tets could be skipped).
  std::shared_ptr<const WalkRegion> walkRegion(const RenderSettings& settings) const;
  // Bytes of the renderer's own arrays: the walk's per-tet records and per-vertex copy, and
  // the walk regions kept (their bits and Embree scenes).
  uint64_t ownBytes() const;
  const TetMesh& mesh() const { return mesh_; }
  // The walk's records, for the readers outside the walk (the line test's point location, the
  // walk region's Embree scene, photic_micro): per tet two uvec4 words, its vertex ids and the
  // neighbour codes across its faces (mesh.tets[t] and mesh.neighbors[4t..4t+3]); per vertex
  // (position, scalar).
  static constexpr size_t kCellWords = 2;
  const glm::uvec4* cellWords() const { return reinterpret_cast<const glm::uvec4*>(cells_.data()); }
  const glm::vec4* vertexRecords() const { return vertices_.data(); }

 private:
  struct PixelOut;
  // A packet tile's line tests that wait for its end (RenderSettings::pelBatch).
  struct PelWait;
  // What the PEL test needs of the camera: the light at the eye and the pixel size at a point.
  struct View {
    glm::vec3 eye{0.0f}, forward{0.0f, 0.0f, -1.0f};
    bool orthographic = false;
    float pixelSize = 0.0f;  // perspective: per unit distance from the eye; orthographic: constant
    float pixelSizeAt(const glm::vec3& x) const { return orthographic ? pixelSize : pixelSize * glm::length(x - eye); }
  };
  static View makeView(const Camera& camera);
  // What the walk knows at an isosurface crossing; isoHit() shades and composites it (the one
  // place for what else an isosurface hit draws).
  struct IsoHit {
    uint32_t tet;         // the cell of the crossing
    int iso;              // index into RenderSettings::isosurfaces
    float t;              // ray parameter of the crossing (unit-cube length from origin)
    glm::vec3 gradient;   // interpolated vertex gradient there (not normalised)
    glm::vec3 origin, u, v, direction;  // the ray's frame: origin, image-plane axes, direction
    float tStart;         // ray parameter of the eye (depths are measured from there)
  };
  // An isosurface crossing: the line test, the surface and its first-hit layers.
  // Returns true where the ray pauses for its line test (PixelOut::paused): acc is then as it
  // was before the hit.
  bool isoHit(const RenderSettings& s, const View& view, const IsoHit& hit, glm::vec4& acc, PixelOut& out,
              RenderStats& stats) const;
  // kChords: sum the in-mesh length (for checkChords only).
  // region: the tets to walk (null: all of them).
  template <bool kVolume, bool kIso, bool kLog, bool kChords = false>
  void traceRay(const Ray& ray, float tStart, const RenderSettings& s, const View& view, const WalkRegion* region,
                PixelOut& out, RenderStats& stats, std::vector<TraceStep>* log) const;
  // One ray's walk between two of its steps: traceRay() is beginWalk() and then walkStep()
  // until it returns false; the packet walk (tracePackets8, tracePackets16) keeps 8 or 16 of
  // them side by side and hands a lane to walkStep() for the steps its vector code does not take.
  struct Walk;
  // firstFace: the face the raster found the ray enters by first (kBoundary: ask Embree);
  // plane: its facePlane when already computed (else computed here).
  struct FacePlane;
  template <bool kIso>
  bool beginWalk(const Ray& ray, float tStart, const EntryScene& entry, uint32_t firstFace, Walk& w,
                 RenderStats& stats, const FacePlane* plane = nullptr) const;
  // The ring of w's entry face and the entry point; planeT: facePlaneT of the walk's ray and
  // that face when already computed (NaN: computed here).
  template <bool kIso>
  void enterFace(Walk& w, double planeT = NAN) const;
  // A cell's segment (renderer.cpp), its isosurface crossings and its integral: walkStep's,
  // and the packet walk's for the lanes whose next cell its vector step took.
  struct Segment;
  template <bool kVolume, bool kIso>
  int integrateSegment(const RenderSettings& s, const View& view, const Segment& g, int firstIso, float& ta,
                       float& sa, int& piece, glm::vec4& acc, PixelOut& out, RenderStats& stats) const;
  // Where a ray that left the mesh (or the walked part) by the face code at tOut enters again
  // (renderer.cpp); false when it is done.
  template <bool kIso>
  bool leaveWalk(Walk& w, float tOut, uint32_t code, const View& view, const EntryScene& entry, PixelOut& out,
                 RenderStats& stats) const;
  template <bool kVolume, bool kIso, bool kLog, bool kChords>
  bool walkStep(Walk& w, const RenderSettings& s, const View& view, const WalkRegion* region, const EntryScene& entry,
                PixelOut& out, RenderStats& stats, std::vector<TraceStep>* log) const;
  // The TF's pieces as the packet walk loads them (renderer.cpp), built once per frame: the
  // PreIntegrator a renderer holds can be replaced between frames (a sweep's new TF).
  struct PacketPieces;
  std::shared_ptr<const PacketPieces> packetPieces() const;
  // The pixels [x0, x1) x [y0, y1) of a frame that usesPackets(), 8 rays at a time (AVX2)
  // or 16 (AVX-512): render/packet_walk.inc.
  template <bool kVolume, bool kIso>
  void tracePackets8(const Camera& camera, const RenderSettings& s, const View& view, const WalkRegion* region,
                     const EntryScene::Coverage& coverage, const PacketPieces& pieces, int x0, int y0, int x1,
                     int y1, Frame& frame, RenderStats& stats) const;
  template <bool kVolume, bool kIso>
  void tracePackets16(const Camera& camera, const RenderSettings& s, const View& view, const WalkRegion* region,
                      const EntryScene::Coverage& coverage, const PacketPieces& pieces, int x0, int y0, int x1,
                      int y1, Frame& frame, RenderStats& stats) const;
  void dispatch(const Ray& ray, float tStart, const RenderSettings& s, const View& view, const WalkRegion* region,
                PixelOut& out, RenderStats& stats, std::vector<TraceStep>* log) const;
  float startDistance(const Ray& ray) const;
  // The Embree scene a frame's rays enter by: the walked part's (empty-space skipping) or the mesh's.
  const EntryScene& entryOf(const WalkRegion* region) const { return region ? *region->entry : entry_; }
  // Whether the ray (from its origin on) passes through the mesh's bounding box.
  bool hitsBounds(const Ray& ray) const;
  // Pixel i of the frame from a ray's result, over the background bg.
  void writePixel(Frame& frame, size_t i, const PixelOut& out, const glm::vec4& bg) const;
  // A ray's colour acc (premultiplied) over the background bg (straight alpha).
  static glm::vec4 overBackground(const glm::vec4& acc, const glm::vec4& bg);
  double facePlaneT(const Ray& ray, uint32_t faceCode) const { return facePlane(faceCode).t(ray); }
  // A face's plane in double from the walk's positions: facePlaneT's, for more than one ray.
  struct FacePlane {
    glm::dvec3 n, a;  // the normal (b - a) x (c - a) and the face's first vertex
    double t(const Ray& ray) const {
      return glm::dot(n, a - glm::dvec3(ray.origin)) / glm::dot(n, glm::dvec3(ray.direction));
    }
  };
  FacePlane facePlane(uint32_t faceCode) const;
  // The ray's entry by the face the raster found (Coverage::entries): where it meets the
  // face's plane; false (ask Embree) where that is not a finite t >= 0.
  bool rasterHit(const Ray& ray, uint32_t faceCode, const FacePlane& plane, EntryHit& hit) const;
  float boundaryT(const glm::vec3& origin, const glm::vec3& direction, uint32_t faceCode, float fallback) const;

  // What one step of the walk reads of a tet, in one 32-byte line: its vertex ids and the
  // neighbour codes across its faces (mesh.tets[t] and mesh.neighbors[4t..4t+3]).
  struct alignas(32) WalkCell {
    glm::uvec4 vertex;
    glm::uvec4 neighbor;
  };
  static std::vector<glm::vec4> walkVertices(const TetMesh& mesh, const std::vector<float>& scalar);
  // Throws where the mesh has released its topology.
  static std::vector<WalkCell> walkCells(const TetMesh& mesh);

  const TetMesh& mesh_;
  const std::vector<float>& scalar_;
  std::vector<glm::vec4> vertices_;  // (position, scalar) per vertex, 16 bytes
  std::vector<WalkCell> cells_;
  const PreIntegrator& pre_;
  EntryScene entry_;
  PelDetector pel_;
  glm::vec3 boundsLo_, boundsHi_;
  // The last few walk regions, by what they depend on (walkRegion()).
  mutable std::mutex regionMutex_;
  mutable std::vector<std::pair<std::string, std::shared_ptr<const WalkRegion>>> regions_;
};

// RenderSettings from a scene (lights mapped into unit-cube coordinates).
RenderSettings makeRenderSettings(const SceneDesc& scene, const Normalization& normalization);
// The transfer function a scene describes, for a field's range.
TransferFunction makeTransferFunction(const TransferFunctionDesc& desc, float fieldMin, float fieldMax);

}  // namespace photic
