#pragma once
// Analytic scalar fields for generated meshes and for the tests that compare against the
// exact field. All are defined on [-1,1]^3 (the default grid box).
//   torus          sqrt((R - sqrt(x^2+y^2))^2 + z^2) - r, R 0.6, r 0.25 (signed distance; iso 0)
//   sphere         |p| - 0.6 (iso 0)
//   bumpy_sphere   |p| - 0.6 (1 + 0.12 sin^4(theta) sin(4 theta) cos(5 phi)), theta from +z (iso 0)
//   marschner_lobb Marschner and Lobb's test signal, f_M 6, alpha 0.25 (iso 0.5)
//   tangle         Kindlmann's tangle cube q^4 - 5 q^2 summed over axes + 11.8, q = 2.5 p (iso 0)
//   gaussians      sum of 6 Gaussians with random centres and widths (seeded; iso e.g. 0.5)
//   ramp           x (a linear field: gradients exact)
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/build/grid.h"

namespace photic {

std::vector<std::string> analyticFieldNames();
// InputError listing the names for an unknown one. seed only matters for "gaussians".
ScalarFunction analyticField(const std::string& name, uint64_t seed = 1);

}  // namespace photic
