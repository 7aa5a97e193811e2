#include "core/image_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace photic {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One pass of the 1-D squared distance transform: out[q] = min_p (q - p)^2 + f[p] over the
// finite f[p], +inf when there is none. v, z: scratch of n and n + 1 entries.
void squaredDistance1d(const double* f, size_t n, size_t stride, double* out, std::vector<size_t>& v,
                       std::vector<double>& z) {
  int k = -1;
  for (size_t q = 0; q < n; ++q) {
    const double fq = f[q * stride];
    if (fq == kInf) continue;  // infinite points never lie on the lower envelope
    const double qd = double(q);
    double s = -kInf;
    while (k >= 0) {
      const double p = double(v[size_t(k)]);
      s = ((fq + qd * qd) - (f[v[size_t(k)] * stride] + p * p)) / (2.0 * qd - 2.0 * p);
      if (s > z[size_t(k)]) break;
      --k;
    }
    ++k;
    v[size_t(k)] = q;
    z[size_t(k)] = k == 0 ? -kInf : s;
    z[size_t(k) + 1] = kInf;
  }
  if (k < 0) {
    for (size_t q = 0; q < n; ++q) out[q * stride] = kInf;
    return;
  }
  size_t j = 0;
  for (size_t q = 0; q < n; ++q) {
    while (z[j + 1] < double(q)) ++j;
    const double d = double(q) - double(v[j]);
    out[q * stride] = d * d + f[v[j] * stride];
  }
}

void checkSize(size_t got, size_t expected, const char* what) {
  if (got != expected)
    throw InputError(std::string(what) + ": expected " + std::to_string(expected) + " values, found " +
                     std::to_string(got));
}

// Distances (from dt) at the line pixels of mask, sorted.
std::vector<double> distancesAt(const std::vector<uint8_t>& mask, const std::vector<float>& dt) {
  std::vector<double> d;
  for (size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) d.push_back(dt[i]);
  std::sort(d.begin(), d.end());
  return d;
}

// Fraction of the sorted distances that are <= tol (with a little slack for the float
// square root of an integer).
double fractionWithin(const std::vector<double>& sorted, double tol) {
  if (sorted.empty()) return 0;
  auto end = std::upper_bound(sorted.begin(), sorted.end(), tol + 1e-6);
  return double(end - sorted.begin()) / double(sorted.size());
}

double f1Of(double p, double r) { return p + r > 0 ? 2 * p * r / (p + r) : 0; }

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;  // sorted order: a fixed summation order
  return v.empty() ? 0 : s / double(v.size());
}

double percentile95(const std::vector<double>& sorted) {
  if (sorted.empty()) return 0;
  size_t rank = size_t(std::ceil(0.95 * double(sorted.size())));
  return sorted[std::max<size_t>(rank, 1) - 1];
}

}  // namespace

std::vector<float> distanceTransform(const std::vector<uint8_t>& mask, int width, int height) {
  if (width < 0 || height < 0) throw InputError("distanceTransform: negative image size");
  const size_t W = size_t(width), H = size_t(height);
  checkSize(mask.size(), W * H, "distanceTransform: mask");
  std::vector<double> f(W * H), g(W * H);
  for (size_t i = 0; i < f.size(); ++i) f[i] = mask[i] ? 0.0 : kInf;
  const size_t n = std::max(W, H);
  std::vector<size_t> v(n + 1);
  std::vector<double> z(n + 2);
  for (size_t x = 0; x < W; ++x) squaredDistance1d(&f[x], H, W, &g[x], v, z);  // columns
  for (size_t y = 0; y < H; ++y) squaredDistance1d(&g[y * W], W, 1, &f[y * W], v, z);  // rows
  std::vector<float> out(W * H);
  for (size_t i = 0; i < out.size(); ++i) out[i] = float(std::sqrt(f[i]));
  return out;
}

LineScores compareLineMasks(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int width, int height,
                            double tolerance) {
  checkSize(a.size(), size_t(std::max(width, 0)) * size_t(std::max(height, 0)), "compareLineMasks: mask a");
  checkSize(b.size(), a.size(), "compareLineMasks: mask b");
  LineScores s;
  s.tolerance = tolerance;
  for (uint8_t m : a) s.pixelsA += m != 0;
  for (uint8_t m : b) s.pixelsB += m != 0;
  if (s.pixelsA == 0 || s.pixelsB == 0) {
    const bool both = s.pixelsA == s.pixelsB;
    const double score = both ? 1.0 : 0.0, distance = both ? 0.0 : kInf;
    for (int k = 0; k < 3; ++k) s.precision[k] = s.recall[k] = s.f1[k] = score;
    s.precisionAt = s.recallAt = s.f1At = score;
    s.chamfer = s.hausdorff95 = distance;
    return s;
  }
  const std::vector<double> bToA = distancesAt(b, distanceTransform(a, width, height));
  const std::vector<double> aToB = distancesAt(a, distanceTransform(b, width, height));
  for (int k = 0; k < 3; ++k) {
    s.precision[k] = fractionWithin(bToA, k + 1);
    s.recall[k] = fractionWithin(aToB, k + 1);
    s.f1[k] = f1Of(s.precision[k], s.recall[k]);
  }
  s.precisionAt = fractionWithin(bToA, tolerance);
  s.recallAt = fractionWithin(aToB, tolerance);
  s.f1At = f1Of(s.precisionAt, s.recallAt);
  s.chamfer = 0.5 * (mean(bToA) + mean(aToB));
  s.hausdorff95 = std::max(percentile95(bToA), percentile95(aToB));
  return s;
}

ColorScores compareColors(const std::vector<float>& a, const std::vector<float>& b, int width, int height,
                          int channels, std::vector<float>* diff) {
  const size_t n = size_t(std::max(width, 0)) * size_t(std::max(height, 0)) * size_t(std::max(channels, 0));
  checkSize(a.size(), n, "compareColors: image a");
  checkSize(b.size(), n, "compareColors: image b");
  if (diff) diff->resize(n);
  ColorScores s;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = std::fabs(double(a[i]) - double(b[i]));
    sum += d * d;
    s.maxAbs = std::max(s.maxAbs, d);
    if (diff) (*diff)[i] = float(d);
  }
  s.rmse = n ? std::sqrt(sum / double(n)) : 0.0;
  s.psnr = s.rmse > 0 ? 20.0 * std::log10(1.0 / s.rmse) : kInf;
  return s;
}

std::vector<uint8_t> lineMask(const std::vector<float>& pixels, int width, int height, int channels,
                              int alphaChannel, const MaskRule& rule) {
  const size_t np = size_t(std::max(width, 0)) * size_t(std::max(height, 0));
  if (channels < 1) throw InputError("lineMask: an image needs at least one channel");
  checkSize(pixels.size(), np * size_t(channels), "lineMask: image");
  if (rule.maskChannel >= channels || alphaChannel >= channels)
    throw InputError("lineMask: channel index out of range");
  std::vector<uint8_t> mask(np);
  for (size_t i = 0; i < np; ++i) {
    const float* p = &pixels[i * size_t(channels)];
    if (rule.maskChannel >= 0) {
      mask[i] = p[rule.maskChannel] > rule.maskThreshold;
      continue;
    }
    const bool colour = channels >= 3 && alphaChannel != 0 && alphaChannel != 1 && alphaChannel != 2;
    const float y = colour ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
    const bool opaque = alphaChannel < 0 || p[alphaChannel] >= 0.5f;
    mask[i] = opaque && y < rule.threshold;
  }
  return mask;
}

}  // namespace photic
