#include "core/transfer_function.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"

namespace photic {
namespace {

TransferFunction threePoints() {
  // Given out of order on purpose: the constructor sorts.
  return TransferFunction({
      {1.0f, {0.0f, 0.0f, 1.0f}, 4.0f},
      {0.0f, {1.0f, 0.0f, 0.0f}, 0.0f},
      {0.5f, {0.0f, 1.0f, 0.0f}, 2.0f},
  });
}

std::string messageOf(const std::vector<TfPoint>& points) {
  try {
    TransferFunction tf(points);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TransferFunctionTest, SortsByValue) {
  const TransferFunction tf = threePoints();
  ASSERT_EQ(tf.points().size(), 3u);
  EXPECT_EQ(tf.points()[0].value, 0.0f);
  EXPECT_EQ(tf.points()[1].value, 0.5f);
  EXPECT_EQ(tf.points()[2].value, 1.0f);
}

TEST(TransferFunctionTest, EvalAtControlPoints) {
  const TransferFunction tf = threePoints();
  for (const TfPoint& p : tf.points()) {
    const TfPoint q = tf.eval(p.value);
    EXPECT_EQ(q.color, p.color);
    EXPECT_EQ(q.attenuation, p.attenuation);
  }
}

TEST(TransferFunctionTest, EvalBetweenControlPointsIsLinear) {
  const TransferFunction tf = threePoints();
  const TfPoint a = tf.eval(0.25f);
  EXPECT_NEAR(a.color.r, 0.5f, 1e-6f);
  EXPECT_NEAR(a.color.g, 0.5f, 1e-6f);
  EXPECT_NEAR(a.color.b, 0.0f, 1e-6f);
  EXPECT_NEAR(a.attenuation, 1.0f, 1e-6f);
  const TfPoint b = tf.eval(0.875f);
  EXPECT_NEAR(b.color.g, 0.25f, 1e-6f);
  EXPECT_NEAR(b.color.b, 0.75f, 1e-6f);
  EXPECT_NEAR(b.attenuation, 3.5f, 1e-6f);
  EXPECT_EQ(b.value, 0.875f);
}

TEST(TransferFunctionTest, ClampsBeyondTheEnds) {
  const TransferFunction tf = threePoints();
  EXPECT_EQ(tf.eval(-10.0f).color, glm::vec3(1, 0, 0));
  EXPECT_EQ(tf.eval(-10.0f).attenuation, 0.0f);
  EXPECT_EQ(tf.eval(7.0f).color, glm::vec3(0, 0, 1));
  EXPECT_EQ(tf.eval(7.0f).attenuation, 4.0f);
}

TEST(TransferFunctionTest, SinglePointIsConstant) {
  const TransferFunction tf({{3.0f, {0.2f, 0.3f, 0.4f}, 1.5f}});
  for (float s : {-1.0f, 3.0f, 10.0f}) {
    EXPECT_EQ(tf.eval(s).color, glm::vec3(0.2f, 0.3f, 0.4f));
    EXPECT_EQ(tf.eval(s).attenuation, 1.5f);
  }
}

TEST(TransferFunctionTest, MaxAttenuation) {
  EXPECT_EQ(threePoints().maxAttenuation(), 4.0f);
}

TEST(TransferFunctionTest, TransparentOver) {
  const TransferFunction tf({
      {0.0f, {1, 1, 1}, 0.0f},
      {0.2f, {1, 1, 1}, 0.0f},
      {0.3f, {1, 1, 1}, 5.0f},
      {0.6f, {1, 1, 1}, 0.0f},
      {0.8f, {1, 1, 1}, 0.0f},
  });
  EXPECT_TRUE(tf.transparentOver(-5.0f, 0.2f));
  EXPECT_TRUE(tf.transparentOver(0.05f, 0.15f));
  EXPECT_FALSE(tf.transparentOver(0.1f, 0.21f));
  EXPECT_FALSE(tf.transparentOver(0.1f, 0.7f));    // crosses the bump
  EXPECT_FALSE(tf.transparentOver(0.7f, 0.1f));    // either order
  EXPECT_TRUE(tf.transparentOver(0.6f, 100.0f));
  EXPECT_TRUE(tf.transparentOver(0.7f, 0.7f));
  EXPECT_FALSE(tf.transparentOver(0.3f, 0.3f));
}

TEST(TransferFunctionTest, RejectsDuplicateValuesNamingThem) {
  const std::string msg = messageOf({{0.0f, {0, 0, 0}, 1.0f}, {0.5f, {0, 0, 0}, 1.0f}, {0.5f, {1, 1, 1}, 1.0f}});
  EXPECT_NE(msg.find("0.5"), std::string::npos) << msg;
}

TEST(TransferFunctionTest, RejectsBadPoints) {
  EXPECT_THROW(TransferFunction(std::vector<TfPoint>{}), InputError);
  const std::string att = messageOf({{0.25f, {0, 0, 0}, -1.0f}});
  EXPECT_NE(att.find("attenuation"), std::string::npos) << att;
  EXPECT_NE(att.find("0.25"), std::string::npos) << att;
  const std::string col = messageOf({{0.0f, {0, 1.5f, 0}, 1.0f}});
  EXPECT_NE(col.find("colour"), std::string::npos) << col;
  EXPECT_NE(messageOf({{0.0f, {-0.1f, 0, 0}, 1.0f}}), "");
  EXPECT_NE(messageOf({{std::numeric_limits<float>::quiet_NaN(), {0, 0, 0}, 1.0f}}), "");
  EXPECT_NE(messageOf({{0.0f, {0, 0, 0}, std::numeric_limits<float>::infinity()}}), "");
  EXPECT_NE(messageOf({{0.0f, {0, 0, 0}, std::numeric_limits<float>::quiet_NaN()}}), "");
}

// ---------------------------------------------------------------------------------------------

glm::vec3 hex(uint32_t rgb) {
  return glm::vec3(float((rgb >> 16) & 0xFF), float((rgb >> 8) & 0xFF), float(rgb & 0xFF)) / 255.0f;
}

void expectColor(const glm::vec3& got, const glm::vec3& want, float tol = 1.01f / 255.0f) {
  EXPECT_NEAR(got.r, want.r, tol);
  EXPECT_NEAR(got.g, want.g, tol);
  EXPECT_NEAR(got.b, want.b, tol);
}

TEST(TransferFunctionColormap, NamesAndRange) {
  const std::vector<std::string> names = colormapNames();
  for (const char* want : {"viridis", "magma", "inferno", "plasma", "cividis", "cool-warm", "gray"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  for (const std::string& name : names) {
    const std::vector<glm::vec3> c = colormapSamples(name, 101);
    ASSERT_EQ(c.size(), 101u);
    for (const glm::vec3& v : c)
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(v[k], 0.0f) << name;
        EXPECT_LE(v[k], 1.0f) << name;
      }
  }
}

TEST(TransferFunctionColormap, StandardAnchors) {
  // Published values (matplotlib's 256-entry tables at t = 0, 0.5, 1; Moreland 2009 for
  // cool-warm).
  auto at = [](const char* name, int i, int n) { return colormapSamples(name, n)[static_cast<size_t>(i)]; };
  expectColor(at("viridis", 0, 3), glm::vec3(0.267004f, 0.004874f, 0.329415f));
  expectColor(at("viridis", 1, 3), hex(0x21908C));
  expectColor(at("viridis", 2, 3), glm::vec3(0.993248f, 0.906157f, 0.143936f));
  expectColor(at("viridis", 1, 5), hex(0x3B528B));
  expectColor(at("magma", 0, 3), glm::vec3(0.001462f, 0.000466f, 0.013866f));
  expectColor(at("magma", 2, 3), glm::vec3(0.987053f, 0.991438f, 0.749504f));
  expectColor(at("magma", 1, 3), hex(0xB63679));
  expectColor(at("inferno", 2, 3), glm::vec3(0.988362f, 0.998364f, 0.644924f));
  expectColor(at("inferno", 1, 3), hex(0xBB3755));
  expectColor(at("plasma", 0, 3), glm::vec3(0.050383f, 0.029803f, 0.527975f));
  expectColor(at("plasma", 2, 3), glm::vec3(0.940015f, 0.975158f, 0.131326f));
  expectColor(at("cividis", 0, 3), glm::vec3(0.0f, 0.135112f, 0.304751f));
  expectColor(at("cividis", 2, 3), glm::vec3(0.995737f, 0.909344f, 0.217772f));
  expectColor(at("cool-warm", 0, 3), hex(0x3B4CC0));
  expectColor(at("cool-warm", 1, 3), hex(0xDDDDDD));
  expectColor(at("cool-warm", 2, 3), hex(0xB40426));
  expectColor(at("gray", 1, 5), glm::vec3(0.25f));
}

TEST(TransferFunctionColormap, ResamplesLinearly) {
  const std::vector<glm::vec3> two = colormapSamples("gray", 2);
  EXPECT_EQ(two[0], glm::vec3(0.0f));
  EXPECT_EQ(two[1], glm::vec3(1.0f));
  expectColor(colormapSamples("gray", 1)[0], glm::vec3(0.5f), 1e-6f);
  // Between two cool-warm anchors (t = 0 and 1/32), halfway.
  const glm::vec3 mid = colormapSamples("cool-warm", 65)[1];
  expectColor(mid, 0.5f * (hex(0x3B4CC0) + hex(0x445ACC)), 1e-6f);
  EXPECT_THROW(colormapSamples("viridis", 0), InputError);
}

TEST(TransferFunctionColormap, UnknownNameListsKnownOnes) {
  try {
    colormapSamples("virdis", 8);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("virdis"), std::string::npos) << msg;
    for (const std::string& name : colormapNames()) EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace photic
