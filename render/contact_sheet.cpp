#include "render/contact_sheet.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>

#include "core/error.h"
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
  int cellW = 1, cellH = 1;
  size_t lines = 0;
  for (const SheetTile& t : tiles) {
    images.push_back(readImage(t.image));
    cellW = std::max(cellW, images.back().width);
    cellH = std::max(cellH, images.back().height);
    lines = std::max(lines, t.label.size());
  }
  columns = std::clamp(columns, 1, int(tiles.size()));
  const int rows = (int(tiles.size()) + columns - 1) / columns;
  // Text about a twelfth of a frame's width, readable on small frames and not huge on large ones.
  const int fontSize = std::clamp(cellW / 12, 10, 24), lineH = fontSize + fontSize / 3, pad = 4;
  const int tileW = cellW + 2 * pad, tileH = cellH + 2 * pad + int(lines) * lineH;
  const int W = columns * tileW, H = rows * tileH;

  OIIO::ImageBuf sheet(OIIO::ImageSpec(W, H, 4, OIIO::TypeDesc::FLOAT));
  const float white[4] = {1, 1, 1, 1}, black[4] = {0, 0, 0, 1};
  OIIO::ImageBufAlgo::fill(sheet, white);
  for (size_t k = 0; k < tiles.size(); ++k) {
    const ImageData& img = images[k];
    const std::vector<glm::vec4> px = overWhite(img);
    // Centred in its cell when smaller than the largest frame.
    const int ox = int(k) % columns * tileW + pad + (cellW - img.width) / 2;
    const int oy = int(k) / columns * tileH + pad + (cellH - img.height) / 2;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) sheet.setpixel(ox + x, oy + y, &px[size_t(y) * img.width + x][0], 4);
  }
  // No half-labelled sheet: when a label cannot be drawn, all are left off.
  const OIIO::ImageBuf bare = sheet;
  std::string textError;
  for (size_t k = 0; k < tiles.size() && textError.empty(); ++k)
    for (size_t l = 0; l < tiles[k].label.size() && textError.empty(); ++l) {
      const int x = int(k) % columns * tileW + pad;
      const int baseline = int(k) / columns * tileH + 2 * pad + cellH + int(l) * lineH + fontSize;
      if (!OIIO::ImageBufAlgo::render_text(sheet, x, baseline, tiles[k].label[l], fontSize, "DejaVuSans", black)) {
        textError = "cannot draw the labels: " + sheet.geterror();
        sheet = bare;
      }
    }
  std::vector<glm::vec4> color(size_t(W) * H);
  sheet.get_pixels(OIIO::ROI(0, W, 0, H, 0, 1, 0, 4), OIIO::TypeDesc::FLOAT, color.data());
  ImageMetadata meta;
  meta.extra.emplace_back("ImageDescription", "photic sweep contact sheet");
  writeFrame(path, colorFrame(W, H, std::move(color)), meta);
  return textError;
}

}  // namespace photic
