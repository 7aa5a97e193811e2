// Colour maps as compact anchor tables (8-bit sRGB at t in [0, 1]), resampled linearly.
// viridis, magma, inferno, plasma (van der Walt and Smith): anchors at t = i/8 and i/9 of the
// 256-entry maps (matplotlib's; viridis checked at every anchor, the others at some, all
// within 1/255). cividis (Nunez et al. 2018)
// at t = i/16 of matplotlib's table (R's viridisLite carries a variant whose yellow end differs
// by up to 14/255).
// cool-warm: Moreland 2009, "Diverging color maps for scientific visualization", computed
// from its definition (Msh interpolation from (59, 76, 192) through white M = 88 to
// (180, 4, 38)) at t = i/32.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "core/transfer_function.h"

namespace photic {

namespace {

struct Anchor {
  float t;
  uint32_t rgb;  // 0xRRGGBB
};

constexpr float k8 = 1.0f / 8.0f, k9 = 1.0f / 9.0f, k16 = 1.0f / 16.0f, k32 = 1.0f / 32.0f;

constexpr Anchor kViridis[] = {
    {0 * k8, 0x440154}, {1 * k9, 0x482878}, {1 * k8, 0x472D7B}, {2 * k9, 0x3E4A89},
    {2 * k8, 0x3B528B}, {3 * k9, 0x31688E}, {3 * k8, 0x2C728E}, {4 * k9, 0x26828E},
    {4 * k8, 0x21908C}, {5 * k9, 0x1F9E89}, {5 * k8, 0x27AD81}, {6 * k9, 0x35B779},
    {6 * k8, 0x5DC863}, {7 * k9, 0x6DCD59}, {7 * k8, 0xAADC32}, {8 * k9, 0xB4DE2C},
    {8 * k8, 0xFDE725},
};

constexpr Anchor kMagma[] = {
    {0 * k8, 0x000004}, {1 * k9, 0x180F3E}, {1 * k8, 0x1D1147}, {2 * k9, 0x451077},
    {2 * k8, 0x51127C}, {3 * k9, 0x721F81}, {3 * k8, 0x822681}, {4 * k9, 0x9F2F7F},
    {4 * k8, 0xB63679}, {5 * k9, 0xCD4071}, {5 * k8, 0xE65164}, {6 * k9, 0xF1605D},
    {6 * k8, 0xFB8861}, {7 * k9, 0xFD9567}, {7 * k8, 0xFEC287}, {8 * k9, 0xFEC98D},
    {8 * k8, 0xFCFDBF},
};

constexpr Anchor kInferno[] = {
    {0 * k8, 0x000004}, {1 * k9, 0x1B0C42}, {1 * k8, 0x1F0C48}, {2 * k9, 0x4B0C6B},
    {2 * k8, 0x550F6D}, {3 * k9, 0x781C6D}, {3 * k8, 0x88226A}, {4 * k9, 0xA52C60},
    {4 * k8, 0xBA3655}, {5 * k9, 0xCF4446}, {5 * k8, 0xE35933}, {6 * k9, 0xED6925},
    {6 * k8, 0xF98C0A}, {7 * k9, 0xFB9A06}, {7 * k8, 0xF9C932}, {8 * k9, 0xF7D03C},
    {8 * k8, 0xFCFFA4},
};

constexpr Anchor kPlasma[] = {
    {0 * k8, 0x0D0887}, {1 * k9, 0x47039F}, {1 * k8, 0x4C02A1}, {2 * k9, 0x7301A8},
    {2 * k8, 0x7E03A8}, {3 * k9, 0x9C179E}, {3 * k8, 0xA92395}, {4 * k9, 0xBD3786},
    {4 * k8, 0xCC4678}, {5 * k9, 0xD8576B}, {5 * k8, 0xE56B5D}, {6 * k9, 0xED7953},
    {6 * k8, 0xF89441}, {7 * k9, 0xFA9E3B}, {7 * k8, 0xFDC328}, {8 * k9, 0xFDC926},
    {8 * k8, 0xF0F921},
};

constexpr Anchor kCividis[] = {
    {0 * k16, 0x00224E},  {1 * k16, 0x002E6A},  {2 * k16, 0x1A386F},  {3 * k16, 0x32436D},
    {4 * k16, 0x434E6C},  {5 * k16, 0x52596D},  {6 * k16, 0x61656F},  {7 * k16, 0x6F7073},
    {8 * k16, 0x7C7B78},  {9 * k16, 0x8B8778},  {10 * k16, 0x9B9376}, {11 * k16, 0xABA072},
    {12 * k16, 0xBBAD6C}, {13 * k16, 0xCCBA64}, {14 * k16, 0xDDC958}, {15 * k16, 0xEFD748},
    {16 * k16, 0xFEE838},
};

constexpr Anchor kCoolWarm[] = {
    {0 * k32, 0x3B4CC0},  {1 * k32, 0x445ACC},  {2 * k32, 0x4E68D7},  {3 * k32, 0x5875E1},
    {4 * k32, 0x6282EA},  {5 * k32, 0x6C8EF1},  {6 * k32, 0x779AF7},  {7 * k32, 0x82A5FB},
    {8 * k32, 0x8DB0FE},  {9 * k32, 0x98B9FF},  {10 * k32, 0xA3C2FE}, {11 * k32, 0xAEC9FD},
    {12 * k32, 0xB8D0F9}, {13 * k32, 0xC2D5F4}, {14 * k32, 0xCCD9EE}, {15 * k32, 0xD5DBE6},
    {16 * k32, 0xDDDDDD}, {17 * k32, 0xE5D8D1}, {18 * k32, 0xECD3C6}, {19 * k32, 0xF1CCB9},
    {20 * k32, 0xF5C4AD}, {21 * k32, 0xF7BBA0}, {22 * k32, 0xF7B194}, {23 * k32, 0xF7A687},
    {24 * k32, 0xF49A7B}, {25 * k32, 0xF18D6F}, {26 * k32, 0xEC7F63}, {27 * k32, 0xE57057},
    {28 * k32, 0xDE614C}, {29 * k32, 0xD55042}, {30 * k32, 0xCB3E38}, {31 * k32, 0xC0282F},
    {32 * k32, 0xB40426},
};

constexpr Anchor kGray[] = {{0.0f, 0x000000}, {1.0f, 0xFFFFFF}};

struct Colormap {
  const char* name;
  std::span<const Anchor> anchors;
};

constexpr Colormap kColormaps[] = {
    {"viridis", kViridis}, {"magma", kMagma},         {"inferno", kInferno}, {"plasma", kPlasma},
    {"cividis", kCividis}, {"cool-warm", kCoolWarm}, {"gray", kGray},
};

glm::vec3 unpack(uint32_t rgb) {
  return glm::vec3(float((rgb >> 16) & 0xFF), float((rgb >> 8) & 0xFF), float(rgb & 0xFF)) / 255.0f;
}

glm::vec3 sampleAt(std::span<const Anchor> a, float t) {
  if (t <= a.front().t) return unpack(a.front().rgb);
  if (t >= a.back().t) return unpack(a.back().rgb);
  const auto it = std::upper_bound(a.begin(), a.end(), t, [](float v, const Anchor& x) { return v < x.t; });
  const Anchor& hi = *it;
  const Anchor& lo = *(it - 1);
  const float f = (t - lo.t) / (hi.t - lo.t);
  return glm::mix(unpack(lo.rgb), unpack(hi.rgb), f);
}

}  // namespace

std::vector<std::string> colormapNames() {
  std::vector<std::string> names;
  for (const Colormap& m : kColormaps) names.emplace_back(m.name);
  return names;
}

std::vector<glm::vec3> colormapSamples(const std::string& name, int count) {
  const Colormap* map = nullptr;
  for (const Colormap& m : kColormaps)
    if (name == m.name) map = &m;
  if (map == nullptr) {
    std::string known;
    for (const Colormap& m : kColormaps) known += std::string(known.empty() ? "" : ", ") + m.name;
    throw InputError("unknown colour map '" + name + "' (known: " + known + ")");
  }
  if (count < 1)
    throw InputError("colour map '" + name + "': sample count " + std::to_string(count) + " (expected >= 1)");
  std::vector<glm::vec3> out(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    const float t = count == 1 ? 0.5f : float(i) / float(count - 1);
    out[static_cast<size_t>(i)] = sampleAt(map->anchors, t);
  }
  return out;
}

}  // namespace photic
