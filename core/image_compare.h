#pragma once
// Comparing images as plain data: line images (masks) by distance-transform scores, colour
// images by per-value errors. `photic compare` and the tests that gate on line agreement
// use it; reading files is not its business (render/image_output.h readImage does that).
//
// Conventions:
// - images are row-major, row 0 at the top, pixel (x, y) at index y * width + x;
// - a mask holds one byte per pixel, nonzero = line pixel;
// - distances are Euclidean, in pixels, between pixel centres; "within k px" means a
//   distance <= k, so a line shifted by one pixel along an axis is within 1 px, one shifted
//   diagonally by one pixel (sqrt 2) is within 2 px.
// - a is the reference, b the candidate: precision is the fraction of b's line pixels within
//   the tolerance of a line pixel of a, recall the fraction of a's line pixels within the
//   tolerance of one of b; F1 = 2 P R / (P + R) (0 when P + R = 0).
// - empty masks: both empty is perfect agreement (precision = recall = F1 = 1, Chamfer and
//   Hausdorff 0); exactly one empty is no agreement (precision = recall = F1 = 0, Chamfer and
//   Hausdorff +infinity).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace photic {

// The Euclidean distance (pixels) from every pixel to the nearest nonzero pixel of mask,
// exact (Felzenszwalb and Huttenlocher 2012, linear time: one lower envelope of parabolas per
// column, then per row). +infinity everywhere when the mask is empty. Result: width * height.
std::vector<float> distanceTransform(const std::vector<uint8_t>& mask, int width, int height);

struct LineScores {
  // Within 1, 2 and 3 px.
  double precision[3] = {0, 0, 0}, recall[3] = {0, 0, 0}, f1[3] = {0, 0, 0};
  // At the caller's tolerance (compareLineMasks' tolerance argument).
  double tolerance = 2, precisionAt = 0, recallAt = 0, f1At = 0;
  // Symmetric Chamfer distance: the mean of (mean distance from b's pixels to a) and (mean
  // distance from a's pixels to b), in pixels.
  double chamfer = 0;
  // 95th-percentile Hausdorff distance: the larger of the two directed 95th percentiles
  // (nearest rank: the ceil(0.95 n)-th smallest distance), in pixels.
  double hausdorff95 = 0;
  size_t pixelsA = 0, pixelsB = 0;  // line pixels in a and b
};

// InputError when the masks do not both hold width * height values.
LineScores compareLineMasks(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int width, int height,
                            double tolerance = 2.0);

struct ColorScores {
  double rmse = 0;    // over every value (pixels x channels)
  double psnr = 0;    // 20 log10(1 / rmse), peak value 1; +infinity when rmse = 0
  double maxAbs = 0;  // largest absolute difference of one value
};

// a and b: interleaved, width * height * channels values each (same layout). When diff is
// given it receives |a - b| per value, in the same layout. InputError on a size mismatch.
ColorScores compareColors(const std::vector<float>& a, const std::vector<float>& b, int width, int height,
                          int channels, std::vector<float>* diff = nullptr);

// How an image becomes a line mask (see lineMask).
struct MaskRule {
  // Dark lines on a light background: a pixel is a line pixel when its luminance
  // (0.2126 R + 0.7152 G + 0.0722 B, or the grey value) is below threshold and, when the
  // image has an alpha channel, its alpha is at least 0.5 (a transparent pixel is background).
  float threshold = 0.5f;
  // When >= 0: use that channel alone, a line pixel where its value is above maskThreshold
  // (a line-mask layer of an EXR, 0 or 1 per pixel).
  int maskChannel = -1;
  float maskThreshold = 0.5f;
};

// pixels: interleaved, width * height * channels; colour channels are 0, 1, 2 (or 0 alone
// when channels < 3); alphaChannel < 0 when there is none.
std::vector<uint8_t> lineMask(const std::vector<float>& pixels, int width, int height, int channels,
                              int alphaChannel, const MaskRule& rule = {});

}  // namespace photic
