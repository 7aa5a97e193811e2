#include "render/image_output.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <unistd.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/file_io.h"
#include "core/version.h"
#include "render/image_backend.h"
#include "render/png_io.h"

namespace photic {

void writeFrame(const std::string& path, const Frame& frame, const ImageMetadata& metadata,
                const std::vector<ImageLayer>& extraLayersIn) {
  namespace fs = std::filesystem;
  const std::string ext = lowerExtension(path);
  if (ext.empty()) throw InputError(path + ": the output needs an extension (.png, .exr, .tif, ...)");
  fs::path target(path);
  // The format comes from the extension: keep it on the temporary name.
  fs::path temp = target.parent_path() / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + ext);
  const bool isFloat = ext == ".exr";
  // The layers beyond the colour: EXR only.
  std::vector<ImageLayer> extraLayers;
  if (isFloat) {
    if (!frame.lineMask.empty()) {
      extraLayers.push_back(ImageLayer{"pel.mask", std::vector<float>(frame.lineMask.begin(), frame.lineMask.end())});
      extraLayers.push_back(ImageLayer{"pel.strength", frame.lineStrength});
      extraLayers.push_back(ImageLayer{"pel.scaled", frame.lineScaled});
    }
    extraLayers.insert(extraLayers.end(), extraLayersIn.begin(), extraLayersIn.end());
  }
  const int W = frame.width, H = frame.height;
  const size_t n = size_t(W) * H;
  ImageWrite image;
  image.path = temp.string();
  image.width = W;
  image.height = H;
  image.isFloat = isFloat;
  image.channels = {"R", "G", "B", "A"};
  if (isFloat) {
    for (const char* c : {"Z", "N.X", "N.Y", "N.Z", "isoId"}) image.channels.push_back(c);
    for (const ImageLayer& l : extraLayers) image.channels.push_back(l.name);
  }
  image.alphaChannel = 3;
  image.zChannel = isFloat ? 4 : -1;
  image.attributes = {{"Software", std::string("photic ") + PHOTIC_VERSION},
                      {"photic:scene", metadata.sceneJson},
                      {"ImageDescription", "photic render; scene in photic:scene"}};
  for (const auto& kv : metadata.extra) image.attributes.push_back(kv);
  if (!isFloat) image.attributes.emplace_back("oiio:ColorSpace", "sRGB");
  else image.attributes.emplace_back("compression", "zip");
  const size_t nc = image.channels.size();
  std::vector<float> floats;
  std::vector<uint8_t> bytes;
  if (isFloat) {
    floats.resize(n * nc);
    // A frame without its hit layers (RenderSettings::hitLayers, colorFrame) has no hit.
    const bool hits = !frame.isoId.empty();
    for (size_t i = 0; i < n; ++i) {
      float* p = &floats[i * nc];
      for (int c = 0; c < 4; ++c) p[c] = frame.color[i][c];
      p[4] = hits ? frame.depth[i] : std::numeric_limits<float>::infinity();
      for (int c = 0; c < 3; ++c) p[5 + c] = hits ? frame.normal[i][c] : 0.0f;
      p[8] = hits ? static_cast<float>(frame.isoId[i]) : -1.0f;
      for (size_t l = 0; l < extraLayers.size(); ++l) p[9 + l] = extraLayers[l].values[i];
    }
    image.floats = floats.data();
  } else {
    bytes.resize(n * 4);
    // v = clamp(c) * 255 in float, rounded half away from zero as std::lround does: v + 0.5
    // is exact in double, and v >= 0. Without the library call per channel, and in parallel:
    // 4 M channels per 1024x1024 frame (docs/performance.md item 40).
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i)
        for (int c = 0; c < 4; ++c) {
          const float v = std::clamp(frame.color[i][c], 0.0f, 1.0f) * 255.0f;
          bytes[i * 4 + c] = v >= 0.0f ? static_cast<uint8_t>(static_cast<int>(double(v) + 0.5)) : uint8_t(0);
        }
    });
    image.bytes = bytes.data();
  }
  // PNG, the usual output, without the image module (render/png_io.h).
  const std::string err = ext == ".png" ? writePngRgba8(image.path, W, H, image.bytes, image.attributes)
                                        : imageBackend().write(image);
  if (!err.empty()) {
    std::remove(temp.string().c_str());
    throw InputError(path + ": cannot write image: " + err);
  }
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    std::remove(temp.string().c_str());
    throw InputError(path + ": cannot move the image into place: " + ec.message());
  }
}

Frame colorFrame(int width, int height, std::vector<glm::vec4> color) {
  Frame f;
  f.width = width;
  f.height = height;
  const size_t n = size_t(width) * size_t(height);
  f.color = std::move(color);
  f.color.resize(n, glm::vec4(1.0f));
  return f;
}

ImageData readImage(const std::string& path) {
  ImageData img;
  // PNGs (by their signature) without the image module, unless translucent (render/png_io.h).
  bool translucent = true;
  std::string err;
  if (isPngFile(path)) err = readPng(path, img, &translucent);
  if (translucent && err.empty()) {
    img = ImageData{};
    err = imageBackend().read(path, img);
  }
  if (!err.empty()) throw InputError(path + ": cannot read image: " + err);
  return img;
}

}  // namespace photic
