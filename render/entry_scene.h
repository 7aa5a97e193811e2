#pragma once
// The Embree scene of a mesh's boundary triangles: where a ray enters the mesh, and where
// it enters again after leaving (non-convex meshes, cavities, seams). Only faces the ray
// crosses from outside to inside count as entries (their outward normal opposes the ray).
// Embree's test is not perfectly watertight at shared edges: the walk that follows is,
// and the renderer counts entries that land near an edge.
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "mesh/tet_mesh.h"

namespace photic {

struct EntryHit {
  float t = 0;             // ray parameter of the entry point
  uint32_t faceCode = kBoundary;  // (tet << 2) | local face of the boundary face entered
  float u = 0, v = 0;      // Embree's barycentrics on the triangle
};

class EntryScene {
 public:
  explicit EntryScene(const TetMesh& mesh);
  // The same for a set of faces (sorted codes, each oriented out of its tet): the boundary of
  // a part of the mesh, e.g. the tets a frame must walk (Renderer's empty-space skipping).
  EntryScene(const TetMesh& mesh, std::vector<uint32_t> faces);
  // The same from the tets' vertex ids at tetVertices[stride * t] (the Renderer's walk records,
  // once the mesh has released its own, TetMesh::releaseTopology) and the vertex positions.
  EntryScene(const std::vector<glm::vec3>& positions, const glm::uvec4* tetVertices, size_t stride,
             std::vector<uint32_t> faces);
  ~EntryScene();
  EntryScene(const EntryScene&) = delete;
  EntryScene& operator=(const EntryScene&) = delete;

  // The first entry face crossed at t >= tNear, skipping skipFace (the face just left).
  // False when the ray never enters the mesh again.
  bool next(const glm::vec3& origin, const glm::vec3& direction, float tNear, uint32_t skipFace, EntryHit& hit) const;
  // The same for exits (faces whose outward normal goes along the ray): with next(), this
  // gives the chords of a ray inside the boundary, for the invariant tests.
  bool nextExit(const glm::vec3& origin, const glm::vec3& direction, float tNear, uint32_t skipFace,
                EntryHit& hit) const;

  // Where the camera's rays can enter the scene, per block of 2^shift x 2^shift pixels: the
  // largest depth along the camera's forward axis of the faces that rays from the eye enter
  // by (outward normal towards the eye) and whose image (its bounding box, grown by a pixel)
  // holds a pixel centre of the block; -inf where there are none. A ray through a pixel
  // centre of a block enters by no face at depths beyond the block's, so a ray of a -inf
  // block need not query, nor one that has gone past that depth. Empty (every ray queries)
  // when a face reaches to or behind a perspective eye's plane.
  //
  // With entries (coverage(camera, shift, true)) also per pixel the face its ray enters by
  // first, found by rasterising those faces: a pixel centre belongs to the faces whose image
  // holds it (edge functions in double from the projected vertices, each edge evaluated from
  // its lower vertex id, and a point on an edge given to one side only, so that neighbouring
  // faces neither both claim nor both miss it), and of those to the nearest at the centre
  // (perspective-correct depth; the first face in the scene's order on a tie). kBoundary
  // where none holds the centre (the ray then asks Embree, as without the raster).
  //
  // With later as well (coverage(camera, shift, true, true)) also the other faces whose image
  // holds the centre, by the same rule, nearest first (ties in the scene's order): the faces
  // the pixel's ray enters by again after it has left the mesh, in the order it meets them.
  // In exact arithmetic a ray from the eye that is inside the mesh crosses no face that faces
  // the eye, so a pixel's faces alternate with its exits: the walk takes each re-entry from
  // this list instead of asking Embree (Renderer, render.raster_reentry).
  struct Coverage {
    int shift = 0, columns = 0;  // blocks of 2^shift pixels (a shift, not a division, per pixel)
    std::vector<float> depth;
    int width = 0;                  // of the image, when entries are kept
    std::vector<uint32_t> entries;  // per pixel: the face code entered first, or kBoundary
    // Pixel p's later faces are later[laterStart[p] .. laterStart[p + 1]); both empty when no
    // pixel has any (or they were not kept). laterKept: they were asked for and kept, so a
    // pixel without any has none.
    std::vector<uint32_t> laterStart, later;
    bool laterKept = false;
    struct Faces {
      const uint32_t* first = nullptr;
      uint32_t count = 0;
    };
    bool empty() const { return depth.empty(); }
    Faces laterFaces(int x, int y) const {
      if (laterStart.empty()) return Faces{};
      const size_t p = size_t(y) * size_t(width) + size_t(x);
      return Faces{later.data() + laterStart[p], laterStart[p + 1] - laterStart[p]};
    }
    uint32_t entry(int x, int y) const {
      return entries.empty() ? kBoundary : entries[size_t(y) * size_t(width) + size_t(x)];
    }
    float farthest(int x, int y) const {
      return depth.empty() ? INFINITY : depth[size_t(y >> shift) * size_t(columns) + size_t(x >> shift)];
    }
    // Whether no pixel of [x0, x1) x [y0, y1) (a non-empty rectangle) can be entered.
    bool noneIn(int x0, int y0, int x1, int y1) const {
      if (depth.empty()) return false;
      for (int by = y0 >> shift; by <= (y1 - 1) >> shift; ++by)
        for (int bx = x0 >> shift; bx <= (x1 - 1) >> shift; ++bx)
          if (depth[size_t(by) * size_t(columns) + size_t(bx)] != -INFINITY) return false;
      return true;
    }
  };
  // vectorRows: the raster's rows 8 pixels at a time in AVX-512 lanes where the CPU has them
  // (the same operations, so the same coverage); false: one pixel at a time (for the tests).
  Coverage coverage(const Camera& camera, int shift, bool entries = false, bool later = false,
                    bool vectorRows = true) const;

  double buildSeconds() const { return buildSeconds_; }
  uint64_t bytes() const { return bytes_; }

 private:
  bool query(const glm::vec3& origin, const glm::vec3& direction, float tNear, uint32_t skipFace, bool entries,
             EntryHit& hit) const;
  struct Impl;
  Impl* impl_;
  double buildSeconds_ = 0;
  uint64_t bytes_ = 0;
};

}  // namespace photic
