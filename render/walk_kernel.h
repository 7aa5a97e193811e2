// The geometry of one step of the cell walk, apart from the renderer: the ray's frame, a
// vertex projected into it, the edge tie rule, the exit face of a tet and the crossing point
// on it. Renderer::walkStep is built from these, and so is photic_micro's ExitFace benchmark,
// which times the exit-face test alone (docs/performance.md). Everything is forced inline so
// that each caller gets the code its own compile flags make (the walk's file is built without
// FMA contraction, for the packet walk's bit-for-bit equality).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "core/camera.h"

namespace photic::walk {

// The ray's frame: u, v span the plane the vertices are projected to, d = u x v.
struct RayFrame {
  glm::vec3 o, u, v, d;
  RayFrame() = default;
  explicit RayFrame(const Ray& r) { set(r); }
  // In place (Renderer::beginWalk): built in a temporary and copied, the frame's last 16
  // bytes went through the stack from four scalar stores into one vector load, a load that
  // waits for the stores to retire (docs/performance.md item 48).
  void set(const Ray& r) {
    o = r.origin;
    d = r.direction;
    glm::vec3 a = std::abs(d.x) < 0.57f ? glm::vec3(1, 0, 0) : (std::abs(d.y) < 0.57f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1));
    u = glm::normalize(glm::cross(a, d));
    v = glm::cross(d, u);
  }
  glm::vec3 project(const glm::vec3& p) const {
    glm::vec3 a = p - o;
    return {glm::dot(a, u), glm::dot(a, v), glm::dot(a, d)};
  }
};

struct Edge {
  float value;    // signed for the edge's direction
  bool positive;  // the side, with ties broken by the global index order
};

// The side of edge (a -> b) the ray passes, computed identically by every tet that has the
// edge: always from the lower global index to the higher, ties counted positive for that
// order. Written with selects rather than branches: the order is random along a ray.
[[gnu::always_inline]] inline Edge edgeSide(uint32_t ga, const glm::vec3& pa, uint32_t gb, const glm::vec3& pb) {
  const bool ordered = ga < gb;
  const glm::vec3& lo = ordered ? pa : pb;
  const glm::vec3& hi = ordered ? pb : pa;
  const float e = lo.x * hi.y - lo.y * hi.x;
  const bool canonicalPositive = e >= 0.0f;
  return {ordered ? e : -e, ordered == canonicalPositive};
}

// A vertex in the ray frame: global id, projection (x, y, depth z) and scalar.
struct RayVertex {
  uint32_t id;
  glm::vec3 p;
  float s;
};

// vertices: the walk's records, (position, scalar) per vertex.
[[gnu::always_inline]] inline RayVertex loadVertex(const glm::vec4* vertices, const RayFrame& frame, uint32_t id) {
  const glm::vec4 p = vertices[id];
  return RayVertex{id, frame.project(glm::vec3(p)), p.w};
}

[[gnu::always_inline]] inline Edge side(const RayVertex& a, const RayVertex& b) { return edgeSide(a.id, a.p, b.id, b.p); }

// Where the ray crosses triangle (a, b, c), from the edge values of its three edges
// (oriented so that the crossing has them positive): barycentric weights, depth, scalar.
[[gnu::always_inline]] inline void crossing(const RayVertex& a, const RayVertex& b, const RayVertex& c, float eab,
                                            float ebc, float eca, float w[3], float& t, float& sv) {
  w[0] = std::max(ebc, 0.0f);
  w[1] = std::max(eca, 0.0f);
  w[2] = std::max(eab, 0.0f);
  float sum = w[0] + w[1] + w[2];
  if (!(sum > 0.0f)) {
    w[0] = w[1] = w[2] = 1.0f / 3.0f;
  } else {
    float inv = 1.0f / sum;
    w[0] *= inv;
    w[1] *= inv;
    w[2] *= inv;
  }
  t = w[0] * a.p.z + w[1] * b.p.z + w[2] * c.p.z;
  sv = w[0] * a.s + w[1] * b.s + w[2] * c.s;
}

// The local index of vertex id in a tet's vertex ids q (3 where it is none of the first three).
[[gnu::always_inline]] inline int localIndex(const glm::uvec4& q, uint32_t id) {
  return q[0] == id ? 0 : q[1] == id ? 1 : q[2] == id ? 2 : 3;
}

// The ring of an entry face (Renderer::Walk): the face's vertices r[0..2] of the tet with
// vertex ids q, in the order whose normal points out of the tet (kFaceVertices), and the edge
// values e[k] = D(r[k] -> r[k+1]).
[[gnu::always_inline]] inline void enterRing(const glm::vec4* vertices, const RayFrame& frame, const glm::uvec4& q,
                                             const int fv[3], RayVertex r[3], float e[3]) {
  for (int k = 0; k < 3; ++k) r[k] = loadVertex(vertices, frame, q[fv[k]]);
  for (int k = 0; k < 3; ++k) e[k] = side(r[k], r[(k + 1) % 3]).value;
}

// The exit-face test. v: the tet's vertex opposite the entry face r; d[k] = D(v -> r[k]) on
// return. The exit face is (v, r[which+1], r[which]) (outward), and r[which+2] (indices mod 3)
// the ring vertex it lacks. Returns false where all three edges lie on one side (a ray
// exactly through a vertex or along an edge, where the tie rule cannot decide); which is then
// the face the ray passes most inside of.
[[gnu::always_inline]] inline bool exitCase(const RayVertex& v, const RayVertex r[3], float d[3], int& which) {
  // The side of v -> r[k] is positive when the canonical edge (lower global index first) has
  // a value >= 0: for v first, d >= 0; for r[k] first, not -d >= 0.
  int signs = 0;
  for (int k = 0; k < 3; ++k) {
    d[k] = v.p.x * r[k].p.y - v.p.y * r[k].p.x;
    const bool positive = v.id < r[k].id ? d[k] >= 0.0f : !(d[k] <= 0.0f);
    signs |= int(positive) << k;
  }
  // Chosen by the three signs with a branch (a jump table), not a table lookup: neighbouring
  // rays of a tile cross the same cells in the same order, so the branch predictor learns
  // the path, and a predicted exit face lets the next cell's loads start before this cell's
  // products are done (the lookup made them wait: 16 % slower, docs/performance.md).
  //   case 0: (v, r1, r0) when v->r1 positive and v->r0 not;
  //   case 1: (v, r2, r1) when v->r2 positive and v->r1 not;
  //   case 2: (v, r0, r2) when v->r0 positive and v->r2 not.
  switch (signs) {
    case 2: case 6: which = 0; return true;
    case 4: case 5: which = 1; return true;
    case 1: case 3: which = 2; return true;
    default: break;
  }
  const float sb = std::min(d[1], -d[0]), sc = std::min(d[2], -d[1]), sa = std::min(d[0], -d[2]);
  which = (sb >= sc && sb >= sa) ? 0 : (sc >= sa ? 1 : 2);
  return false;
}

// The exit face's vertices in the ring: x = r[ix], y = r[iy], and the one it lacks r[io].
struct ExitIndices {
  int ix, iy, io;
};
[[gnu::always_inline]] inline ExitIndices exitIndices(int which) {
  static constexpr int8_t kNext[3] = {1, 2, 0}, kPrev[3] = {2, 0, 1};
  return {kNext[which], which, kPrev[which]};
}

// Into the neighbour across the exit face: the same face seen from there points the other
// way, (v, y, x), which is the ring with r[io] replaced by v. Its edges: v->y is d[iy], y->x
// is e[iy] (kept), x->v is -d[ix].
[[gnu::always_inline]] inline void passFace(RayVertex r[3], float e[3], const float d[3], const RayVertex& v,
                                            const ExitIndices& x) {
  e[x.io] = d[x.iy];
  e[x.ix] = -d[x.ix];
  r[x.io] = v;
}

}  // namespace photic::walk
