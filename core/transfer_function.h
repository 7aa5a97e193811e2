#pragma once
// Piecewise-linear transfer function over the scalar, and its partial pre-integration
// (Moreland and Angel 2004).
//
// Model: emission-absorption with colour C(s) (rgb in [0,1]) and attenuation tau(s)
// (per unit length in unit-cube coordinates: a segment of length D at constant tau has
// opacity 1 - exp(-tau D), whatever the mesh resolution). The light of a segment is
// I = int_0^D C(t) tau(t) T(t) dt with T(t) = exp(-int_0^t tau); alpha = 1 - T(D).
// Results are premultiplied RGBA, composited front to back.
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace photic {

struct TfPoint {
  float value;       // scalar
  glm::vec3 color;   // rgb in [0,1]
  float attenuation; // tau >= 0, per unit-cube length
};

class TransferFunction {
 public:
  TransferFunction() = default;  // no points: eval gives black with tau 0
  // points: at least one, values strictly increasing after sorting (InputError otherwise).
  explicit TransferFunction(std::vector<TfPoint> points);

  // C and tau at s; constant beyond the first and last control points.
  TfPoint eval(float s) const;
  const std::vector<TfPoint>& points() const { return points_; }
  float maxAttenuation() const;
  // True when tau is zero everywhere in [lo, hi] (empty-space skipping).
  bool transparentOver(float lo, float hi) const;

 private:
  std::vector<TfPoint> points_;
};

// Named colour maps (viridis, magma, inferno, plasma, cividis, cool-warm, gray). The scene
// places the samples as control points over [lo, hi], attenuation from opacity points.
std::vector<std::string> colormapNames();
// count colours at t = i / (count - 1) over the map (t = 0.5 for count 1), interpolated
// linearly between its anchors. InputError for an unknown name (listing the known ones) or
// count < 1.
std::vector<glm::vec3> colormapSamples(const std::string& name, int count);

enum class Integrator { Table, Exact };

class PreIntegrator {
 public:
  // tableSize: resolution of the Psi table along each axis (>= 2, InputError otherwise).
  explicit PreIntegrator(TransferFunction tf, int tableSize = 512);

  // Premultiplied RGBA of a straight segment of length D (unit-cube) along which the
  // scalar goes linearly from sf to sb. The segment is split at the TF's control points so
  // that C and tau are linear on each piece; pieces composite front to back, from sf towards
  // sb (sb < sf is a ray going down the scalar). length <= 0 gives 0. No allocation, no
  // exceptions: the per-cell call.
  glm::vec4 segment(float sf, float sb, float length) const;
  // The same with Psi computed exactly for each piece (reference mode, slower).
  glm::vec4 segmentExact(float sf, float sb, float length) const;

  // Psi(tau_f D, tau_b D) = (1/D) int_0^D T(t) dt by table lookup (bilinear, within 6e-6 of
  // exact at size 512 over the whole domain) / exactly
  // (composite Gauss-Legendre, absolute error < 2e-14).
  float psiTable(float tauFD, float tauBD) const;
  static double psiExact(double tauFD, double tauBD);

  const TransferFunction& transferFunction() const { return tf_; }
  int tableSize() const { return size_; }

 private:
  template <bool kExact>
  glm::vec4 integrate(float sf, float sb, float length) const;

  TransferFunction tf_;
  int size_;
  std::vector<float> invSpan_;  // invSpan_[i] = 1 / (v[i] - v[i-1]) (i >= 1): no division per cell
  // psi_[j * size_ + i], i from the front tauD, j from the back; node i at
  // w = i / (size_ - 1) with w = 1 - (1 - gamma)^(1/4) = 1 - (1 + tauD)^(-1/4),
  // gamma = tauD / (1 + tauD): gamma warped so that Psi ~ sqrt(1 - gamma) near gamma = 1 is
  // smooth in w; the last node (tauD = infinity) holds Psi = 0.
  std::vector<float> psi_;
  // Control-point search in O(1): bucket k of kBuckets uniform buckets over [v0, v_last]
  // holds the index of the first point above the bucket's start.
  int upperBound(float s) const;
  std::vector<uint16_t> bucket_;
  float bucketLo_ = 0, bucketScale_ = 0;
};

// Brute-force quadrature of the same integral with n samples (midpoint rule on T and I),
// for tests.
glm::vec4 integrateSegmentBruteForce(const TransferFunction& tf, float sf, float sb, float length, int n);

}  // namespace photic
