#pragma once
// Photic extremum lines (PELs) at isosurface hits, evaluated while the ray walks: the
// algorithm of the paper's sections V-VI (docs/pel.md has the formulas and the choices).
//
// At a hit x in tet T on an isosurface, with one point light at the eye (plus optional
// auxiliary point lights):
//   I(p)   = |n(p) . l(p)|, n the normalised barycentric blend of the Green-Gauss vertex
//            gradients of the tet containing p, l the unit vector from p to the light;
//   grad I = tangential central differences at p +- delta u, p +- delta v, (u, v) a tangent
//            basis of n(p), delta = alpha * insphere radius of the tet containing p; one-sided
//            where a sample point lies outside the mesh;
//   w = grad I(x) / |grad I(x)|, v0 = |grad I(x - gamma w)|, v1 = |grad I(x)|,
//   v2 = |grad I(x + gamma w)|, gamma = beta * d_p, d_p the pixel size at x;
//   strength = v1 - max(v0, v2); scaled = strength / (gamma / kPelReferenceSpacing)^2.
// A line where the chosen measure exceeds epsilon. All lengths in unit-cube coordinates.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/scene.h"
#include "mesh/tet_mesh.h"

namespace photic {

// The spacing at which `scaled` equals the paper's strength: 1 % of the data's size.
constexpr float kPelReferenceSpacing = 0.01f;
// Point-location walks stop after this many cells (the sample is then treated as outside).
constexpr int kPelMaxLocateSteps = 64;

// The parameters of one isosurface's lines, in unit-cube coordinates.
struct PelSpec {
  bool enabled = false;
  float alpha = 4.0f, beta = 3.0f, epsilon = kPelDefaultEpsilonScaled;
  PelTest test = PelTest::Scaled;
  glm::vec3 color{0.0f};
  float opacity = 1.0f;
  std::vector<glm::vec3> lights;  // auxiliary point lights; the eye light is always used
};

// Per-thread counters of the PEL work (summed in a fixed order by the renderer).
struct PelStats {
  uint64_t evaluations = 0;    // hits where the test ran
  uint64_t lines = 0;          // hits that are on a line
  uint64_t locates = 0;        // point locations
  uint64_t locateSteps = 0;    // cells visited by them
  uint64_t outside = 0;        // samples outside the mesh (one-sided differences)
  void add(const PelStats& o) {
    evaluations += o.evaluations;
    lines += o.lines;
    locates += o.locates;
    locateSteps += o.locateSteps;
    outside += o.outside;
  }
};

struct PelResult {
  bool valid = false;     // false: no gradient of I, or no neighbour sample inside the mesh
  bool line = false;
  float strength = 0.0f;  // v1 - max(v0, v2) (the eye light's, or the largest over the lights)
  float scaled = 0.0f;    // strength / (gamma / kPelReferenceSpacing)^2
};

class PelDetector {
 public:
  // Keeps references; needs mesh.barycentric and mesh.insphere (TetMesh::computeGeometry).
  PelDetector(const TetMesh& mesh, const FieldGradients& gradients);

  // x: the hit (unit cube), in tet; eye: the PEL light at the viewer; pixelSize: d_p at x.
  PelResult evaluate(const glm::vec3& x, uint32_t tet, const glm::vec3& eye, float pixelSize, const PelSpec& spec,
                     PelStats& stats) const;

  // The tet containing p, walking the adjacency from `start` towards the most negative
  // barycentric coordinate; kBoundary when the walk leaves the mesh or runs out of steps.
  // On success grad is the blended vertex gradient at p.
  uint32_t locate(const glm::vec3& p, uint32_t start, glm::vec3& grad, PelStats& stats) const;

 private:
  struct Sample {
    uint32_t tet = kBoundary;
    glm::vec3 p{0.0f}, grad{0.0f};
  };
  struct Stencil;
  void buildStencil(const Sample& center, float alpha, Stencil& st, PelStats& stats) const;
  glm::vec3 illuminationGradient(const Sample& center, const Stencil& st, const glm::vec3& light, bool& ok) const;

  const TetMesh& mesh_;
  const FieldGradients& gradients_;
};

}  // namespace photic
