#pragma once
// Checks that a triangle surface bounds a volume, before a mesher is given it: every edge
// shared by exactly two triangles (no boundary edge, no non-manifold edge) and the triangles
// orientable. Plain C++, no CGAL (self-intersections are found in cgal_surface.h).
#include <string>

#include "mesh/triangle_mesh.h"

namespace photic {

struct ClosedSurfaceReport {
  size_t droppedVertices = 0;   // not used by any triangle
  size_t flippedTriangles = 0;  // reoriented to agree with their neighbours (and to face out)
  size_t components = 0;
};

// Makes surface closed-manifold-ready in place: drops unused vertices (renumbering in order),
// orients every component consistently and the whole outward (positive enclosed volume), so
// that it follows TriangleMesh's convention. InputError "name: ..." naming the edge and its
// triangles (0-based, in file order) for an open, non-manifold or non-orientable surface.
ClosedSurfaceReport prepareClosedSurface(TriangleMesh& surface, const std::string& name);

// Volume enclosed by a closed, outward-oriented surface (divergence theorem).
double enclosedVolume(const TriangleMesh& surface);

}  // namespace photic
