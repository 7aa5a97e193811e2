#include "render/contact_sheet.h"

#include <algorithm>

#include "core/error.h"
#include "render/image_backend.h"
#include "render/image_output.h"

namespace photic {

namespace {

// The R, G, B, A of an image over white (sheets are opaque), row 0 at the top.
std::vector<glm::vec4> overWhite(const ImageData& img) {
  auto channel = [&](const char* name, int fallback) {
    for (size_t c = 0; c < img.channelNames.size(); ++c)
      if (img.channelNames[c] == name) return int(c);
    return fallback < img.channels ? fallback : -1;
  };
  const int r = channel("R", 0), g = channel("G", 1), b = channel("B", 2), a = channel("A", 3);
  std::vector<glm::vec4> out(size_t(img.width) * img.height);
  for (size_t i = 0; i < out.size(); ++i) {
    const float* p = &img.pixels[i * size_t(img.channels)];
    auto get = [&](int c, float missing) { return c < 0 ? missing : p[c]; };
    const float alpha = std::clamp(get(a, 1.0f), 0.0f, 1.0f);
    const glm::vec3 rgb(get(r, 0.0f), get(g, get(r, 0.0f)), get(b, get(r, 0.0f)));
    out[i] = glm::vec4(rgb * alpha + glm::vec3(1.0f - alpha), 1.0f);
  }
  return out;
}

}  // namespace

std::string writeContactSheet(const std::string& path, const std::vector<SheetTile>& tiles, int columns) {
  if (tiles.empty()) return "";
  std::vector<ImageData> images;
  int largest = 1;
  size_t lines = 0;
  for (const SheetTile& t : tiles) {
    images.push_back(readImage(t.image));
    largest = std::max({largest, images.back().width, images.back().height});
    lines = std::max(lines, t.label.size());
  }
  // An overview: frames shrunk by a whole factor (box filter) to at most kCell pixels a side,
  // which keeps a sheet of large frames quick to write and to open.
  constexpr int kCell = 256;
  const int shrink = (largest + kCell - 1) / kCell;
  int cellW = 1, cellH = 1;
  for (const ImageData& img : images) {
    cellW = std::max(cellW, (img.width + shrink - 1) / shrink);
    cellH = std::max(cellH, (img.height + shrink - 1) / shrink);
  }
  columns = std::clamp(columns, 1, int(tiles.size()));
  const int rows = (int(tiles.size()) + columns - 1) / columns;
  const int fontSize = std::clamp(cellW / 12, 10, 20), lineH = fontSize + fontSize / 3, pad = 4;
  const int tileW = cellW + 2 * pad, tileH = cellH + 2 * pad + int(lines) * lineH;
  const int W = columns * tileW, H = rows * tileH;

  std::vector<glm::vec4> sheet(size_t(W) * H, glm::vec4(1.0f));
  for (size_t k = 0; k < tiles.size(); ++k) {
    const ImageData& img = images[k];
    const std::vector<glm::vec4> px = overWhite(img);
    const int w = (img.width + shrink - 1) / shrink, h = (img.height + shrink - 1) / shrink;
    // Centred in its cell when smaller than the largest frame.
    const int ox = int(k) % columns * tileW + pad + (cellW - w) / 2;
    const int oy = int(k) / columns * tileH + pad + (cellH - h) / 2;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        glm::vec4 sum(0.0f);
        int n = 0;
        for (int sy = y * shrink; sy < std::min(img.height, (y + 1) * shrink); ++sy)
          for (int sx = x * shrink; sx < std::min(img.width, (x + 1) * shrink); ++sx, ++n)
            sum += px[size_t(sy) * img.width + sx];
        sheet[size_t(oy + y) * W + ox + x] = sum / float(n);
      }
  }
  // No half-labelled sheet: when a label cannot be drawn, all are left off.
  const std::vector<glm::vec4> bare = sheet;
  const ImageBackend& backend = imageBackend();
  const float black[4] = {0, 0, 0, 1};
  std::string textError;
  for (size_t k = 0; k < tiles.size() && textError.empty(); ++k)
    for (size_t l = 0; l < tiles[k].label.size() && textError.empty(); ++l) {
      const int x = int(k) % columns * tileW + pad;
      const int baseline = int(k) / columns * tileH + 2 * pad + cellH + int(l) * lineH + fontSize;
      const std::string why = backend.drawText(&sheet.data()->x, W, H, x, baseline, tiles[k].label[l], fontSize,
                                               "DejaVuSans", black);
      if (!why.empty()) {
        textError = "cannot draw the labels (" + why + ")";
        sheet = bare;
      }
    }
  ImageMetadata meta;
  meta.extra.emplace_back("ImageDescription", "photic sweep contact sheet");
  writeFrame(path, colorFrame(W, H, std::move(sheet)), meta);
  return textError;
}

}  // namespace photic
