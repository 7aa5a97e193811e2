#include "mesh/build/analytic_fields.h"

#include <cmath>
#include <random>

#include "core/error.h"

namespace photic {

std::vector<std::string> analyticFieldNames() {
  return {"torus", "sphere", "bumpy_sphere", "marschner_lobb", "tangle", "gaussians", "ramp"};
}

ScalarFunction analyticField(const std::string& name, uint64_t seed) {
  if (name == "torus")
    return [](const glm::dvec3& p) { return std::hypot(0.6 - std::hypot(p.x, p.y), p.z) - 0.25; };
  if (name == "sphere") return [](const glm::dvec3& p) { return glm::length(p) - 0.6; };
  if (name == "bumpy_sphere")
    return [](const glm::dvec3& p) {
      double len = glm::length(p);
      if (len == 0) return -0.6;
      double theta = std::acos(std::clamp(p.z / len, -1.0, 1.0)), phi = std::atan2(p.y, p.x);
      double s = std::sin(theta);
      return len - 0.6 * (1.0 + 0.12 * s * s * s * s * std::sin(4.0 * theta) * std::cos(5.0 * phi));
    };
  if (name == "marschner_lobb")
    return [](const glm::dvec3& p) {
      const double fM = 6.0, alpha = 0.25, pi = M_PI;
      double rho = std::cos(2.0 * pi * fM * std::cos(pi * std::hypot(p.x, p.y) / 2.0));
      return (1.0 - std::sin(pi * p.z / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha));
    };
  if (name == "tangle")
    return [](const glm::dvec3& p) {
      glm::dvec3 q = 2.5 * p;
      auto t = [](double x) { return x * x * x * x - 5.0 * x * x; };
      return t(q.x) + t(q.y) + t(q.z) + 11.8;
    };
  if (name == "gaussians") {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> c(-0.6, 0.6), w(0.15, 0.35);
    std::vector<glm::dvec4> g(6);
    for (auto& x : g) x = glm::dvec4(c(rng), c(rng), c(rng), w(rng));
    return [g](const glm::dvec3& p) {
      double sum = 0;
      for (const auto& x : g) {
        glm::dvec3 d = p - glm::dvec3(x);
        sum += std::exp(-glm::dot(d, d) / (2.0 * x.w * x.w));
      }
      return sum;
    };
  }
  if (name == "ramp") return [](const glm::dvec3& p) { return p.x; };
  std::string list;
  for (const std::string& n : analyticFieldNames()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown analytic field '" + name + "'; known fields: " + list);
}

}  // namespace photic
