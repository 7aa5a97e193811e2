#include "core/image_compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "test_support.h"

namespace photic {
namespace {

constexpr int W = 40, H = 30;

// A vertical line at column x, rows 5..24.
std::vector<uint8_t> verticalLine(int x) {
  std::vector<uint8_t> m(size_t(W) * H, 0);
  for (int y = 5; y < 25; ++y) m[size_t(y) * W + size_t(x)] = 1;
  return m;
}

TEST(DistanceTransform, MatchesBruteForceOnRandomMasks) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<uint8_t> m(size_t(W) * H, 0);
    for (auto& v : m) v = (rng() % 97) < (trial == 0 ? 1u : 4u);
    m[size_t(trial) * 31] = 1;  // never empty
    std::vector<float> dt = distanceTransform(m, W, H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        double best = INFINITY;
        for (int v = 0; v < H; ++v)
          for (int u = 0; u < W; ++u)
            if (m[size_t(v) * W + size_t(u)]) best = std::min(best, std::hypot(double(x - u), double(y - v)));
        ASSERT_NEAR(dt[size_t(y) * W + size_t(x)], best, 1e-4) << "pixel " << x << "," << y;
      }
  }
}

TEST(DistanceTransform, EmptyMaskIsInfiniteAndOneRowWorks) {
  std::vector<float> dt = distanceTransform(std::vector<uint8_t>(12, 0), 4, 3);
  for (float d : dt) EXPECT_TRUE(std::isinf(d));
  dt = distanceTransform({0, 0, 1, 0, 0, 0}, 6, 1);
  EXPECT_EQ(dt, (std::vector<float>{2, 1, 0, 1, 2, 3}));
}

TEST(LineScores, IdenticalMasksArePerfect) {
  LineScores s = compareLineMasks(verticalLine(10), verticalLine(10), W, H);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(s.precision[k], 1.0);
    EXPECT_EQ(s.recall[k], 1.0);
    EXPECT_EQ(s.f1[k], 1.0);
  }
  EXPECT_EQ(s.chamfer, 0.0);
  EXPECT_EQ(s.hausdorff95, 0.0);
  EXPECT_EQ(s.pixelsA, 20u);
  EXPECT_EQ(s.pixelsB, 20u);
}

TEST(LineScores, ShiftedLinesScoreByTheirDistance) {
  LineScores one = compareLineMasks(verticalLine(10), verticalLine(11), W, H);
  EXPECT_EQ(one.f1[0], 1.0);
  EXPECT_DOUBLE_EQ(one.chamfer, 1.0);
  EXPECT_DOUBLE_EQ(one.hausdorff95, 1.0);
  LineScores three = compareLineMasks(verticalLine(10), verticalLine(13), W, H);
  EXPECT_EQ(three.f1[0], 0.0);
  EXPECT_EQ(three.f1[1], 0.0);
  EXPECT_EQ(three.f1[2], 1.0);
  EXPECT_DOUBLE_EQ(three.chamfer, 3.0);
  EXPECT_EQ(three.f1At, 0.0);  // default tolerance 2
  EXPECT_EQ(compareLineMasks(verticalLine(10), verticalLine(13), W, H, 3.0).f1At, 1.0);
  // A diagonal offset of one pixel is sqrt 2: not within 1, within 2.
  std::vector<uint8_t> a(size_t(W) * H, 0), b = a;
  a[size_t(10) * W + 10] = 1;
  b[size_t(11) * W + 11] = 1;
  LineScores d = compareLineMasks(a, b, W, H);
  EXPECT_EQ(d.f1[0], 0.0);
  EXPECT_EQ(d.f1[1], 1.0);
  EXPECT_NEAR(d.hausdorff95, std::sqrt(2.0), 1e-6);
}

TEST(LineScores, PrecisionAndRecallAreAsymmetric) {
  // b has the reference line plus an extra line far away: recall 1, precision 1/2.
  std::vector<uint8_t> a = verticalLine(5), b = verticalLine(5), extra = verticalLine(30);
  for (size_t i = 0; i < b.size(); ++i) b[i] |= extra[i];
  LineScores s = compareLineMasks(a, b, W, H);
  EXPECT_DOUBLE_EQ(s.recall[1], 1.0);
  EXPECT_DOUBLE_EQ(s.precision[1], 0.5);
  EXPECT_NEAR(s.f1[1], 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.chamfer, 0.5 * (25.0 / 2 + 0.0));
  EXPECT_DOUBLE_EQ(s.hausdorff95, 25.0);
  LineScores t = compareLineMasks(b, a, W, H);
  EXPECT_DOUBLE_EQ(t.precision[1], 1.0);
  EXPECT_DOUBLE_EQ(t.recall[1], 0.5);
}

TEST(LineScores, EmptyMaskConventions) {
  std::vector<uint8_t> empty(size_t(W) * H, 0);
  LineScores both = compareLineMasks(empty, empty, W, H);
  EXPECT_EQ(both.f1[1], 1.0);
  EXPECT_EQ(both.f1At, 1.0);
  EXPECT_EQ(both.chamfer, 0.0);
  LineScores one = compareLineMasks(verticalLine(3), empty, W, H);
  EXPECT_EQ(one.precision[0], 0.0);
  EXPECT_EQ(one.recall[2], 0.0);
  EXPECT_EQ(one.f1At, 0.0);
  EXPECT_TRUE(std::isinf(one.chamfer));
  EXPECT_TRUE(std::isinf(compareLineMasks(empty, verticalLine(3), W, H).hausdorff95));
}

TEST(LineScores, SizeMismatchIsInputError) {
  EXPECT_NE(test::errorOf([] { compareLineMasks(std::vector<uint8_t>(10), std::vector<uint8_t>(12), 2, 5); }), "");
}

TEST(ColorScores, RmsePsnrMaxAndDifference) {
  std::vector<float> a(size_t(4) * 3 * 2, 0.5f), b = a;
  EXPECT_TRUE(std::isinf(compareColors(a, b, 4, 3, 2).psnr));
  b[5] = 0.7f;  // one value off by 0.2 among 24
  std::vector<float> diff;
  ColorScores s = compareColors(a, b, 4, 3, 2, &diff);
  EXPECT_NEAR(s.rmse, 0.2 / std::sqrt(24.0), 1e-7);
  EXPECT_NEAR(s.maxAbs, 0.2, 1e-7);
  EXPECT_NEAR(s.psnr, 20 * std::log10(1 / s.rmse), 1e-9);
  ASSERT_EQ(diff.size(), a.size());
  EXPECT_NEAR(diff[5], 0.2f, 1e-7);
  EXPECT_EQ(diff[4], 0.0f);
  EXPECT_NE(test::errorOf([&] { compareColors(a, std::vector<float>(3), 4, 3, 2); }), "");
}

TEST(LineMask, DarkOnLightWithAlphaOrAMaskChannel) {
  // RGBA: black opaque (line), white opaque, black transparent (background), grey 0.4 (line).
  std::vector<float> px = {0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0.4f, 0.4f, 0.4f, 1};
  EXPECT_EQ(lineMask(px, 4, 1, 4, 3), (std::vector<uint8_t>{1, 0, 0, 1}));
  MaskRule strict;
  strict.threshold = 0.3f;
  EXPECT_EQ(lineMask(px, 4, 1, 4, 3, strict), (std::vector<uint8_t>{1, 0, 0, 0}));
  MaskRule channel;
  channel.maskChannel = 3;  // alpha as a mask channel
  EXPECT_EQ(lineMask(px, 4, 1, 4, -1, channel), (std::vector<uint8_t>{1, 1, 0, 1}));
  // Grey images use their only channel.
  EXPECT_EQ(lineMask({0.1f, 0.9f}, 2, 1, 1, -1), (std::vector<uint8_t>{1, 0}));
}

}  // namespace
}  // namespace photic
