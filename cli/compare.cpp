// photic compare A B: line-image scores (precision, recall, F1 within 1-3 px, Chamfer,
// Hausdorff 95) and colour scores (RMSE, PSNR, max) of two images of the same size.
// A is the reference, B the candidate. Exit 1 when a given threshold is missed.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "core/image_compare.h"
#include "render/image_output.h"

namespace photic::cli {

namespace {

struct CompareArgs {
  std::string a, b, diff, channel;
  double tolerance = 2.0, minF1 = -1, maxRmse = -1;
  float threshold = 0.5f;
  bool json = false;
};

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int channelNamed(const ImageData& img, const std::string& name) {
  for (int c = 0; c < img.channels; ++c)
    if (img.channelNames[size_t(c)] == name) return c;
  return -1;
}

// R, G, B, A of an image, interleaved: the channels named R, G, B (else the first three that
// are not alpha, or the first one, grey, replicated) and A (1 when there is none).
std::vector<float> rgbaOf(const ImageData& img) {
  const int a = channelNamed(img, "A");
  std::array<int, 3> rgb{channelNamed(img, "R"), channelNamed(img, "G"), channelNamed(img, "B")};
  if (std::count(rgb.begin(), rgb.end(), -1)) {
    std::vector<int> colour;
    for (int c = 0; c < img.channels; ++c)
      if (c != a) colour.push_back(c);
    if (colour.empty()) colour.push_back(0);
    rgb = colour.size() >= 3 ? std::array<int, 3>{colour[0], colour[1], colour[2]}
                             : std::array<int, 3>{colour[0], colour[0], colour[0]};
  }
  const size_t n = size_t(img.width) * size_t(img.height);
  std::vector<float> out(n * 4);
  for (size_t i = 0; i < n; ++i) {
    const float* p = &img.pixels[i * size_t(img.channels)];
    for (int c = 0; c < 3; ++c) out[i * 4 + size_t(c)] = p[rgb[size_t(c)]];
    out[i * 4 + 3] = a >= 0 ? p[a] : 1.0f;
  }
  return out;
}

// The line mask of an image: the channel named by --channel, else a channel whose name
// contains "mask" (a line-mask layer of an EXR), else dark opaque pixels (see MaskRule).
std::vector<uint8_t> maskOf(const ImageData& img, const std::string& path, const CompareArgs& args) {
  MaskRule rule;
  rule.threshold = args.threshold;
  if (!args.channel.empty()) {
    rule.maskChannel = channelNamed(img, args.channel);
    if (rule.maskChannel < 0) throw InputError(path + ": no channel named '" + args.channel + "'");
  } else {
    for (int c = 0; c < img.channels && rule.maskChannel < 0; ++c)
      if (lower(img.channelNames[size_t(c)]).find("mask") != std::string::npos) rule.maskChannel = c;
  }
  if (rule.maskChannel >= 0) return lineMask(img.pixels, img.width, img.height, img.channels, -1, rule);
  return lineMask(rgbaOf(img), img.width, img.height, 4, 3, rule);
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void runCompare(const CompareArgs& args) {
  const ImageData a = readImage(args.a), b = readImage(args.b);
  if (a.width != b.width || a.height != b.height)
    throw InputError(args.b + ": image size " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                     " differs from " + args.a + " (" + std::to_string(a.width) + "x" + std::to_string(a.height) + ")");
  const LineScores lines =
      compareLineMasks(maskOf(a, args.a, args), maskOf(b, args.b, args), a.width, a.height, args.tolerance);
  std::vector<float> diff;
  const ColorScores colors = compareColors(rgbaOf(a), rgbaOf(b), a.width, a.height, 4, args.diff.empty() ? nullptr : &diff);
  if (!args.diff.empty()) {
    // |A - B| in R, G, B (alpha differences shown as grey where the colours agree), opaque.
    std::vector<glm::vec4> px(size_t(a.width) * size_t(a.height));
    for (size_t i = 0; i < px.size(); ++i) {
      const float* d = &diff[i * 4];
      px[i] = glm::vec4(std::max(d[0], d[3]), std::max(d[1], d[3]), std::max(d[2], d[3]), 1.0f);
    }
    ImageMetadata meta;
    meta.extra = {{"photic:compare", args.a + " vs " + args.b}};
    writeFrame(args.diff, colorFrame(a.width, a.height, std::move(px)), meta);
  }

  std::vector<std::string> misses;
  char buf[160];
  if (args.minF1 >= 0 && !(lines.f1At >= args.minF1)) {
    std::snprintf(buf, sizeof buf, "F1 at %g px %.4f is below --min-f1 %g", args.tolerance, lines.f1At, args.minF1);
    misses.push_back(buf);
  }
  if (args.maxRmse >= 0 && !(colors.rmse <= args.maxRmse)) {
    std::snprintf(buf, sizeof buf, "RMSE %.6f is above --max-rmse %g", colors.rmse, args.maxRmse);
    misses.push_back(buf);
  }
  if (args.json) {
    nlohmann::json j = {
        {"a", args.a},
        {"b", args.b},
        {"width", a.width},
        {"height", a.height},
        {"lines",
         {{"pixels_a", lines.pixelsA},
          {"pixels_b", lines.pixelsB},
          {"precision", {lines.precision[0], lines.precision[1], lines.precision[2]}},
          {"recall", {lines.recall[0], lines.recall[1], lines.recall[2]}},
          {"f1", {lines.f1[0], lines.f1[1], lines.f1[2]}},
          {"tolerance", lines.tolerance},
          {"precision_at", lines.precisionAt},
          {"recall_at", lines.recallAt},
          {"f1_at", lines.f1At},
          {"chamfer", finiteOrNull(lines.chamfer)},
          {"hausdorff95", finiteOrNull(lines.hausdorff95)}}},
        {"colors", {{"rmse", colors.rmse}, {"psnr", finiteOrNull(colors.psnr)}, {"max_abs", colors.maxAbs}}},
        {"pass", misses.empty()}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("lines   %zu px in A, %zu px in B\n", lines.pixelsA, lines.pixelsB);
    std::printf("        within 1/2/3 px: F1 %.4f %.4f %.4f, precision %.4f %.4f %.4f, recall %.4f %.4f %.4f\n",
                lines.f1[0], lines.f1[1], lines.f1[2], lines.precision[0], lines.precision[1], lines.precision[2],
                lines.recall[0], lines.recall[1], lines.recall[2]);
    std::printf("        within %g px: F1 %.4f; chamfer %.3f px, hausdorff95 %.3f px\n", lines.tolerance, lines.f1At,
                lines.chamfer, lines.hausdorff95);
    std::printf("colours RMSE %.6f, PSNR %.2f dB, max |A-B| %.6f\n", colors.rmse, colors.psnr, colors.maxAbs);
  }
  for (const std::string& m : misses) std::fprintf(stderr, "photic: compare: %s\n", m.c_str());
  if (!misses.empty()) setExitCode(1);
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand("compare", "Score image B against reference A: line F1, Chamfer, Hausdorff; RMSE, PSNR");
  cmd->add_option("a", args->a, "Reference image (line image, mask or colour image)")->required();
  cmd->add_option("b", args->b, "Candidate image, same size")->required();
  cmd->add_option("--tolerance", args->tolerance, "Pixel tolerance of --min-f1 and of the 'within' line (default 2)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--min-f1", args->minF1, "Exit 1 when F1 at --tolerance is below this")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--max-rmse", args->maxRmse, "Exit 1 when the RGBA RMSE is above this")->check(CLI::NonNegativeNumber);
  cmd->add_option("--diff", args->diff, "Write |A - B| as an image");
  cmd->add_option("--threshold", args->threshold, "A line pixel is darker than this luminance (default 0.5)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--channel", args->channel,
                  "Use this channel as the line mask (value > 0.5); default: a channel whose name contains 'mask'");
  cmd->add_flag("--json", args->json, "Print the scores as one JSON line");
  cmd->callback([args] { runCompare(*args); });
}

}  // namespace photic::cli
