#pragma once
// Small scenes for the renderer tests: a mesh, its gradients, a transfer function.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "core/camera.h"
#include "core/transfer_function.h"
#include "mesh/build/grid.h"
#include "mesh/tet_mesh.h"
#include "render/renderer.h"

namespace photic::test {

struct RenderFixture {
  TetMesh mesh;
  FieldGradients gradients;
  std::unique_ptr<PreIntegrator> pre;
  std::unique_ptr<Renderer> renderer;

  RenderFixture(TetMesh m, const TransferFunction& tf, int field = 0, int tableSize = 512)
      : mesh(std::move(m)) {
    gradients = computeGradients(mesh, field);
    pre = std::make_unique<PreIntegrator>(tf, tableSize);
    renderer = std::make_unique<Renderer>(mesh, gradients, field, *pre);
  }
};

inline TetMesh gridMesh(uint32_t n, GridSplit split, const std::string& name, ScalarFunction f,
                        glm::dvec3 lo = glm::dvec3(-1.0), glm::dvec3 hi = glm::dvec3(1.0)) {
  GridSpec spec;
  spec.points = {n, n, n};
  spec.split = split;
  spec.lo = lo;
  spec.hi = hi;
  return TetMesh::build(buildGrid(spec, {{name, std::move(f)}}));
}

// A camera in unit-cube coordinates looking at the origin from `eye`.
inline Camera lookAt(glm::dvec3 eye, int w, int h, double fov = 30.0, Projection p = Projection::Perspective,
                     double orthoHeight = 1.5) {
  glm::dvec3 up = std::abs(glm::normalize(eye).z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  return Camera(p, eye, glm::dvec3(0.0), up, fov, orthoHeight, w, h);
}

// The counters two renders of one frame share whatever the walk (packets or one ray at a
// time), the tiles and the threads: all but Embree's queries and the packet steps. With
// pastLines, b is a packet walk whose rays went on past the hits where a line would end them
// (their tests waiting for the tile's end, Renderer::PelWait) and a a walk that tested each in
// place: b walked, hit and tested as much as a or more, with fewer rays ended early.
inline void expectSameCounts(const RenderStats& a, const RenderStats& b, const std::string& what,
                             bool pastLines = false) {
  if (pastLines) {
    EXPECT_GE(b.isoHits, a.isoHits) << what;
    EXPECT_GE(b.pel.evaluations, a.pel.evaluations) << what;
    EXPECT_GE(b.pel.lines, a.pel.lines) << what;
    EXPECT_GE(b.cellSteps, a.cellSteps) << what;
    EXPECT_GE(b.reentries, a.reentries) << what;
    EXPECT_GE(b.behindEyeSteps, a.behindEyeSteps) << what;
    EXPECT_LE(b.earlyTerminated, a.earlyTerminated) << what;
    EXPECT_GE(b.stepCapRays, a.stepCapRays) << what;
    EXPECT_GE(b.ambiguousExits, a.ambiguousExits) << what;
  } else {
    EXPECT_EQ(a.isoHits, b.isoHits) << what;
    EXPECT_EQ(a.pel.evaluations, b.pel.evaluations) << what;
    EXPECT_EQ(a.pel.lines, b.pel.lines) << what;
    EXPECT_EQ(a.cellSteps, b.cellSteps) << what;
    EXPECT_EQ(a.reentries, b.reentries) << what;
    EXPECT_EQ(a.behindEyeSteps, b.behindEyeSteps) << what;
    EXPECT_EQ(a.earlyTerminated, b.earlyTerminated) << what;
    EXPECT_EQ(a.stepCapRays, b.stepCapRays) << what;
    EXPECT_EQ(a.firstStepCapX, b.firstStepCapX) << what;
    EXPECT_EQ(a.firstStepCapY, b.firstStepCapY) << what;
    EXPECT_EQ(a.firstStepCapTet, b.firstStepCapTet) << what;
    EXPECT_EQ(a.ambiguousExits, b.ambiguousExits) << what;
  }
  EXPECT_EQ(a.rays, b.rays) << what;
  EXPECT_EQ(a.raysInMesh, b.raysInMesh) << what;
}

}  // namespace photic::test
