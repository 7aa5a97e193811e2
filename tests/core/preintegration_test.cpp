// Partial pre-integration (Moreland and Angel 2004) against exact and brute-force integrals.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/transfer_function.h"

namespace photic {
namespace {

// Psi(a, b) = int_0^1 exp(-(a u + (b - a) u^2 / 2)) du by composite Simpson on n intervals.
double psiSimpson(double a, double b, int n) {
  const double k = b - a, h = 1.0 / n;
  auto f = [&](double u) { return std::exp(-u * (a + 0.5 * k * u)); };
  double sum = f(0.0) + f(1.0);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return sum * h / 3.0;
}

float maxAbs(const glm::vec4& v) {
  return std::max(std::max(std::fabs(v.r), std::fabs(v.g)), std::max(std::fabs(v.b), std::fabs(v.a)));
}

glm::vec4 over(const glm::vec4& front, const glm::vec4& back) { return front + (1.0f - front.a) * back; }

// Seven control points with sharp and gentle slopes, colours and attenuations up to 50.
TransferFunction sevenPoints() {
  return TransferFunction({
      {0.00f, {0.10f, 0.20f, 0.90f}, 0.0f},
      {0.15f, {0.90f, 0.10f, 0.30f}, 8.0f},
      {0.30f, {0.20f, 0.80f, 0.10f}, 50.0f},
      {0.32f, {1.00f, 1.00f, 0.00f}, 2.0f},
      {0.55f, {0.00f, 0.50f, 1.00f}, 0.0f},
      {0.80f, {0.70f, 0.00f, 0.60f}, 30.0f},
      {1.00f, {1.00f, 1.00f, 1.00f}, 12.0f},
  });
}

TEST(PreIntegrationPsi, ExactMatchesQuadrature) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto draw = [&]() {
    switch (rng() % 5) {
      case 0: return 0.0;
      case 1: return std::pow(10.0, -9.0 + 6.0 * uni(rng));  // tiny
      case 2: return 10.0 * uni(rng);
      default: return std::pow(10.0, -3.0 + 6.0 * uni(rng));  // up to 1e3
    }
  };
  double worst = 0.0;
  for (int t = 0; t < 60; ++t) {
    const double a = draw();
    const double b = t % 6 == 0 ? a : (t % 6 == 1 ? a * (1.0 + 1e-7) : draw());
    const double ref = psiSimpson(a, b, 100000);
    const double got = PreIntegrator::psiExact(a, b);
    worst = std::max(worst, std::fabs(got - ref));
    EXPECT_NEAR(got, ref, 1e-9) << "a=" << a << " b=" << b;
  }
  for (double a : {0.0, 1e-12, 0.5, 7.0, 12.0, 300.0, 1000.0})
    for (double b : {0.0, 1e-12, 0.5, 7.0, 12.0, 300.0, 1000.0}) {
      const double ref = psiSimpson(a, b, 100000);
      worst = std::max(worst, std::fabs(PreIntegrator::psiExact(a, b) - ref));
      EXPECT_NEAR(PreIntegrator::psiExact(a, b), ref, 1e-9) << "a=" << a << " b=" << b;
    }
  std::cout << "[ psiExact ] max |exact - Simpson(1e5)| = " << worst << "\n";
}

// The table of the default size comes from the build (core/psi_table), embedded in this
// executable as in photic: it must be the one computePsiTable makes, bit for bit, and what
// psiTableOfSize gives; other sizes are computed.
TEST(PreIntegrationPsi, TheBuiltTableIsTheComputedOne) {
  const int n = PreIntegrator::kBuiltPsiSize;
  const float* built = PreIntegrator::builtPsiTable(n);
  ASSERT_NE(built, nullptr) << "photic_tests links photic_psi_table";
  const std::vector<float> computed = PreIntegrator::computePsiTable(n);
  ASSERT_EQ(computed.size(), size_t(n) * size_t(n));
  EXPECT_EQ(std::memcmp(built, computed.data(), computed.size() * sizeof(float)), 0);
  EXPECT_EQ(*PreIntegrator::psiTableOfSize(n), computed);
  EXPECT_EQ(PreIntegrator::builtPsiTable(256), nullptr);
  EXPECT_EQ(*PreIntegrator::psiTableOfSize(64), PreIntegrator::computePsiTable(64));
}

TEST(PreIntegrationPsi, ClosedForms) {
  // Constant tau: (1 - e^-x) / x. Tau from 0 to b: sqrt(pi / 2b) erf(sqrt(b / 2)).
  for (double x : {1e-10, 1e-4, 0.3, 2.0, 40.0, 1e4, 1e8}) {
    EXPECT_NEAR(PreIntegrator::psiExact(x, x), -std::expm1(-x) / x, 1e-15 + 1e-13 / x) << x;
    const double gauss = std::sqrt(3.14159265358979323846 / (2.0 * x)) * std::erf(std::sqrt(x / 2.0));
    EXPECT_NEAR(PreIntegrator::psiExact(0.0, x), gauss, 1e-14) << x;
  }
  EXPECT_EQ(PreIntegrator::psiExact(0.0, 0.0), 1.0);
  EXPECT_EQ(PreIntegrator::psiExact(std::numeric_limits<double>::infinity(), 1.0), 0.0);
  EXPECT_EQ(PreIntegrator::psiExact(1.0, std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_TRUE(std::isnan(PreIntegrator::psiExact(std::nan(""), 1.0)));
  // Huge values: Psi ~ 1/a when the front dominates.
  EXPECT_NEAR(PreIntegrator::psiExact(1e12, 1e12 + 5.0), 1e-12, 1e-17);
}

TEST(PreIntegrationTable, MatchesExactOverTheWholeDomain) {
  const PreIntegrator pre(sevenPoints());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double worst = 0.0;
  for (int t = 0; t < 200000; ++t) {
    double a, b;
    if (t % 2) {  // uniform in the table coordinate: every cell, up to tauD ~ 1e16
      auto x = [&]() { const double q = (1.0 - uni(rng) * 0.9999) ; return 1.0 / (q * q * q * q) - 1.0; };
      a = x();
      b = x();
    } else {      // log-uniform from 1e-6 to 1e6, and zeros
      a = t % 6 == 0 ? 0.0 : std::pow(10.0, -6.0 + 12.0 * uni(rng));
      b = t % 10 == 0 ? 0.0 : std::pow(10.0, -6.0 + 12.0 * uni(rng));
    }
    const double err = std::fabs(pre.psiTable(float(a), float(b)) - PreIntegrator::psiExact(float(a), float(b)));
    worst = std::max(worst, err);
  }
  std::cout << "[ psiTable ] max |table - exact| = " << worst << " (size 512)\n";
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(pre.psiTable(0.0f, 0.0f), 1.0f);
  EXPECT_EQ(pre.psiTable(std::numeric_limits<float>::infinity(), 3.0f), 0.0f);
  EXPECT_NEAR(pre.psiTable(1e30f, 1e30f), 0.0f, 1e-6f);
}

TEST(PreIntegrationTable, OneTablePerSizeWhateverTheTransferFunction) {
  // Psi depends on the table size alone, so tables of one size that exist together share
  // it: another TF looks up the same values, another size has its own nodes (and still
  // matches the exact Psi), and a table built after all of a size are gone is the same.
  const PreIntegrator a(sevenPoints(), 64);
  const PreIntegrator b(TransferFunction({{0.0f, glm::vec3(1.0f), 3.0f}, {1.0f, glm::vec3(0.5f), 0.0f}}), 64);
  const PreIntegrator c(sevenPoints(), 96);
  for (float x : {0.0f, 0.01f, 0.3f, 1.0f, 7.5f, 40.0f, 1e4f})
    for (float y : {0.0f, 0.02f, 0.5f, 2.0f, 11.0f, 300.0f}) {
      EXPECT_EQ(a.psiTable(x, y), b.psiTable(x, y)) << x << ", " << y;
      EXPECT_NEAR(c.psiTable(x, y), PreIntegrator::psiExact(x, y), 2e-3) << x << ", " << y;
    }
  EXPECT_NE(a.psiTable(0.3f, 2.0f), c.psiTable(0.3f, 2.0f));  // other nodes, other rounding
  float before;
  {
    const PreIntegrator d(sevenPoints(), 80);
    before = d.psiTable(0.3f, 2.0f);
  }
  const PreIntegrator e(sevenPoints(), 80);  // size 80's table was freed with d: built again
  EXPECT_EQ(before, e.psiTable(0.3f, 2.0f));
}

TEST(PreIntegrationSegment, BeerLambertForConstantScalar) {
  const TransferFunction tf = sevenPoints();
  const PreIntegrator pre(tf);
  for (float s : {-0.5f, 0.0f, 0.2f, 0.31f, 0.9f, 3.0f})
    for (float d : {1e-4f, 0.01f, 0.3f, 2.0f}) {
      const TfPoint p = tf.eval(s);
      const float alpha = 1.0f - std::exp(-p.attenuation * d);
      for (const glm::vec4& got : {pre.segment(s, s, d), pre.segmentExact(s, s, d)}) {
        EXPECT_NEAR(got.a, alpha, 1e-6f) << s << " " << d;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], p.color[c] * alpha, 1e-6f) << s << " " << d;
      }
    }
}

TEST(PreIntegrationSegment, LinearTauConstantColour) {
  // One colour everywhere: rgb = C alpha, alpha = 1 - exp(-D (tf + tb) / 2).
  const PreIntegrator pre(TransferFunction({{0.0f, {0.3f, 0.6f, 0.9f}, 1.0f}, {1.0f, {0.3f, 0.6f, 0.9f}, 21.0f}}));
  for (auto [sf, sb, d] : {std::tuple{0.1f, 0.7f, 0.5f}, {0.9f, 0.0f, 1.7f}, {0.5f, 0.5001f, 1e-3f}}) {
    const float tauF = 1.0f + 20.0f * sf, tauB = 1.0f + 20.0f * sb;
    const float alpha = 1.0f - std::exp(-d * 0.5f * (tauF + tauB));
    for (const glm::vec4& got : {pre.segment(sf, sb, d), pre.segmentExact(sf, sb, d)}) {
      EXPECT_NEAR(got.a, alpha, 1e-6f);
      EXPECT_NEAR(got.r, 0.3f * alpha, 1e-5f);
      EXPECT_NEAR(got.b, 0.9f * alpha, 1e-5f);
    }
  }
}

TEST(PreIntegrationSegment, ZeroLengthAndEmptyTransferFunction) {
  const PreIntegrator pre(sevenPoints());
  EXPECT_EQ(pre.segment(0.1f, 0.9f, 0.0f), glm::vec4(0.0f));
  EXPECT_EQ(pre.segmentExact(0.1f, 0.9f, 0.0f), glm::vec4(0.0f));
  EXPECT_EQ(pre.segment(0.1f, 0.9f, -1.0f), glm::vec4(0.0f));
  const PreIntegrator empty{TransferFunction()};
  EXPECT_EQ(empty.segment(0.1f, 0.9f, 1.0f), glm::vec4(0.0f));
  EXPECT_THROW(PreIntegrator(sevenPoints(), 1), InputError);
}

TEST(PreIntegrationSegment, TableVsExactVsBruteForce) {
  const TransferFunction tf = sevenPoints();
  const PreIntegrator pre(tf);
  std::mt19937_64 rng(2004);
  std::uniform_real_distribution<float> scalar(-0.3f, 1.3f);
  std::uniform_real_distribution<float> logLen(-4.0f, std::log10(2.0f));
  float worstTable = 0.0f, worstBrute = 0.0f, worstBruteVsTable = 0.0f;
  const int segments = 10000;
  for (int i = 0; i < segments; ++i) {
    const float sf = scalar(rng);
    float sb = scalar(rng);
    if (i % 10 == 0) sb = sf + 1e-3f * (scalar(rng) - 0.5f);  // short scalar ranges too
    const float d = std::pow(10.0f, logLen(rng));
    const glm::vec4 table = pre.segment(sf, sb, d);
    const glm::vec4 exact = pre.segmentExact(sf, sb, d);
    const glm::vec4 brute = integrateSegmentBruteForce(tf, sf, sb, d, 10000);
    worstTable = std::max(worstTable, maxAbs(table - exact));
    worstBrute = std::max(worstBrute, maxAbs(exact - brute));
    worstBruteVsTable = std::max(worstBruteVsTable, maxAbs(table - brute));
    ASSERT_LT(maxAbs(table - exact), 1.0f / 255.0f) << sf << " -> " << sb << " over " << d;
    ASSERT_LT(maxAbs(exact - brute), 1e-3f) << sf << " -> " << sb << " over " << d;
    for (int c = 0; c < 3; ++c) ASSERT_LE(table[c], table.a + 1e-6f);
    ASSERT_GE(table.a, 0.0f);
    ASSERT_LE(table.a, 1.0f);
  }
  std::cout << "[ segments ] " << segments << " segments: max |table - exact| = " << worstTable
            << ", max |exact - brute(1e4)| = " << worstBrute << ", max |table - brute(1e4)| = " << worstBruteVsTable
            << "\n";
}

TEST(PreIntegrationSegment, SplitsAtASharpPeakOfTau) {
  // tau is 0 at both ends of the segment and 50 at a narrow peak between: without the split
  // the segment would look transparent. Optical depth = D * (area under tau(s)) / (sb - sf).
  const TransferFunction tf({
      {0.00f, {0.2f, 0.2f, 0.2f}, 0.0f},
      {0.49f, {0.2f, 0.2f, 0.2f}, 0.0f},
      {0.50f, {1.0f, 0.5f, 0.0f}, 50.0f},
      {0.51f, {0.2f, 0.2f, 0.2f}, 0.0f},
      {1.00f, {0.2f, 0.2f, 0.2f}, 0.0f},
  });
  const PreIntegrator pre(tf);
  const float alpha = 1.0f - std::exp(-0.5f);  // D = 1, area 0.02 * 50 / 2
  const glm::vec4 brute = integrateSegmentBruteForce(tf, 0.0f, 1.0f, 1.0f, 100000);
  for (const glm::vec4& got : {pre.segment(0.0f, 1.0f, 1.0f), pre.segmentExact(0.0f, 1.0f, 1.0f),
                               pre.segment(1.0f, 0.0f, 1.0f)}) {
    EXPECT_NEAR(got.a, alpha, 1e-5f);
    EXPECT_NEAR(got.r, brute.r, 1e-4f);
    EXPECT_NEAR(got.g, brute.g, 1e-4f);
    EXPECT_NEAR(got.b, brute.b, 1e-4f);
  }
  EXPECT_GT(pre.segment(0.0f, 1.0f, 1.0f).r, 0.2f);
}

TEST(PreIntegrationSegment, RunsDownTheScalar) {
  // sb < sf: integrated from sf towards sb; front-to-back order matters for the colour.
  const TransferFunction tf = sevenPoints();
  const PreIntegrator pre(tf);
  const glm::vec4 down = pre.segmentExact(0.9f, 0.1f, 0.4f);
  const glm::vec4 up = pre.segmentExact(0.1f, 0.9f, 0.4f);
  EXPECT_LT(maxAbs(down - integrateSegmentBruteForce(tf, 0.9f, 0.1f, 0.4f, 100000)), 1e-4f);
  EXPECT_LT(maxAbs(up - integrateSegmentBruteForce(tf, 0.1f, 0.9f, 0.4f, 100000)), 1e-4f);
  EXPECT_NEAR(down.a, up.a, 1e-6f);  // same optical depth
  EXPECT_GT(maxAbs(down - up), 0.01f);
}

TEST(PreIntegrationSegment, HalvesCompositeToTheWhole) {
  const PreIntegrator pre(sevenPoints());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> scalar(-0.3f, 1.3f);
  std::uniform_real_distribution<float> logLen(-4.0f, std::log10(2.0f));
  float worstTable = 0.0f, worstExact = 0.0f;
  for (int i = 0; i < 2000; ++i) {
    const float sf = scalar(rng), sb = scalar(rng), d = std::pow(10.0f, logLen(rng));
    const float sm = 0.5f * (sf + sb);
    worstExact = std::max(worstExact, maxAbs(over(pre.segmentExact(sf, sm, 0.5f * d), pre.segmentExact(sm, sb, 0.5f * d)) -
                                             pre.segmentExact(sf, sb, d)));
    worstTable = std::max(worstTable, maxAbs(over(pre.segment(sf, sm, 0.5f * d), pre.segment(sm, sb, 0.5f * d)) -
                                             pre.segment(sf, sb, d)));
  }
  std::cout << "[ halves   ] max |front over back - whole|: exact " << worstExact << ", table " << worstTable << "\n";
  EXPECT_LT(worstExact, 1e-5f);
  EXPECT_LT(worstTable, 1e-5f);
}

TEST(PreIntegrationSegment, EndsOrStartsAtAControlPoint) {
  // An isosurface hit where the isovalue is a control point splits its cell's segment there:
  // one part ends at the point (going up) or starts at it (going down). Such a part lies in
  // one piece; the fast path takes it (its empty part beyond the point integrates to 0), and
  // it agrees with the exact integral as a segment inside one piece does.
  const TransferFunction tf = sevenPoints();
  const PreIntegrator pre(tf);
  const float points[] = {0.15f, 0.30f, 0.32f, 0.55f, 0.80f};
  float worst = 0.0f, inside = 0.0f;
  for (const float cp : points)
    for (const float offset : {0.001f, 0.004f, 0.01f})
      for (const float length : {1e-4f, 1e-3f, 3e-3f}) {
        for (const auto& [sf, sb] : {std::pair{cp - offset, cp}, std::pair{cp, cp - offset},
                                     std::pair{cp + offset, cp}, std::pair{cp, cp + offset}}) {
          int piece = -1;
          const glm::vec4 fast = pre.segment(sf, sb, length, piece);
          EXPECT_EQ(piece, pre.pieceOf(sb)) << sf << " -> " << sb;
          // The same with the piece carried from the segment before (pieceOf(sf)).
          int carried = pre.pieceOf(sf);
          const glm::vec4 again = pre.segment(sf, sb, length, carried);
          EXPECT_EQ(std::memcmp(&fast, &again, sizeof fast), 0) << sf << " -> " << sb;
          EXPECT_EQ(carried, piece);
          worst = std::max(worst, maxAbs(fast - pre.segmentExact(sf, sb, length)));
          // The same segment moved off the point by a quarter of its span, inside the piece.
          const float shift = 0.25f * (sf < cp || sb < cp ? -offset : offset);
          inside = std::max(inside, maxAbs(pre.segment(sf + shift, sb + shift, length) -
                                           pre.segmentExact(sf + shift, sb + shift, length)));
        }
      }
  std::cout << "[ at point ] max |fast - exact|: " << worst << " (inside a piece: " << inside << ")\n";
  EXPECT_LT(worst, 2e-6f);
  EXPECT_LT(inside, 2e-6f);
}

TEST(PreIntegrationSegment, AcrossSeveralControlPoints) {
  // Thin segments over two to five control points, up and down the scalar: piece by piece by
  // the series (segmentAcross), or by the general integrator past four points or where a part
  // is thick; within float rounding of the exact integral either way.
  const TransferFunction tf = sevenPoints();
  const PreIntegrator pre(tf);
  const std::pair<float, float> spans[] = {
      {0.25f, 0.40f}, {0.10f, 0.60f}, {0.31f, 0.90f}, {0.05f, 0.99f}, {-0.1f, 0.35f}};
  float worst = 0.0f;
  for (const auto& [lo, hi] : spans)
    for (const float length : {1e-5f, 1e-4f, 1e-3f, 5e-3f})
      for (const bool up : {true, false}) {
        const float sf = up ? lo : hi, sb = up ? hi : lo;
        int piece = -1;
        const glm::vec4 fast = pre.segment(sf, sb, length, piece);
        EXPECT_EQ(piece, pre.pieceOf(sb)) << sf << " -> " << sb;
        worst = std::max(worst, maxAbs(fast - pre.segmentExact(sf, sb, length)));
      }
  std::cout << "[ across   ] max |fast - exact|: " << worst << "\n";
  EXPECT_LT(worst, 2e-6f);
}

}  // namespace
}  // namespace photic
