#include "render/image_output.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <unistd.h>

#include "core/error.h"
#include "core/file_io.h"
#include "core/version.h"

namespace photic {

void writeFrame(const std::string& path, const Frame& frame, const ImageMetadata& metadata,
                const std::vector<ImageLayer>& extraLayers) {
  namespace fs = std::filesystem;
  const std::string ext = lowerExtension(path);
  if (ext.empty()) throw InputError(path + ": the output needs an extension (.png, .exr, .tif, ...)");
  fs::path target(path);
  // OIIO picks the format from the extension: keep it on the temporary name.
  fs::path temp = target.parent_path() / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + ext);
  auto out = OIIO::ImageOutput::create(temp.string());
  if (!out) throw InputError(path + ": no image writer for '" + ext + "' (" + OIIO::geterror() + ")");
  const bool isFloat = ext == ".exr";
  const int W = frame.width, H = frame.height;
  const size_t n = size_t(W) * H;
  std::vector<std::string> names = {"R", "G", "B", "A"};
  if (isFloat) {
    for (const char* c : {"Z", "N.X", "N.Y", "N.Z", "isoId"}) names.push_back(c);
    for (const ImageLayer& l : extraLayers) names.push_back(l.name);
  }
  const int nc = static_cast<int>(names.size());
  OIIO::ImageSpec spec(W, H, nc, isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  spec.channelnames = names;
  spec.alpha_channel = 3;
  if (isFloat) spec.z_channel = 4;
  spec.attribute("Software", std::string("photic ") + PHOTIC_VERSION);
  spec.attribute("photic:scene", metadata.sceneJson);
  spec.attribute("ImageDescription", "photic render; scene in photic:scene");
  for (const auto& [k, v] : metadata.extra) spec.attribute(k, v);
  if (!isFloat) spec.attribute("oiio:ColorSpace", "sRGB");
  else spec.attribute("compression", "zip");
  bool ok = out->open(temp.string(), spec);
  if (ok) {
    if (isFloat) {
      std::vector<float> px(n * nc);
      for (size_t i = 0; i < n; ++i) {
        float* p = &px[i * nc];
        for (int c = 0; c < 4; ++c) p[c] = frame.color[i][c];
        p[4] = frame.depth[i];
        for (int c = 0; c < 3; ++c) p[5 + c] = frame.normal[i][c];
        p[8] = static_cast<float>(frame.isoId[i]);
        for (size_t l = 0; l < extraLayers.size(); ++l) p[9 + l] = extraLayers[l].values[i];
      }
      ok = out->write_image(OIIO::TypeDesc::FLOAT, px.data());
    } else {
      std::vector<uint8_t> px(n * 4);
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c)
          px[i * 4 + c] = static_cast<uint8_t>(std::lround(std::clamp(frame.color[i][c], 0.0f, 1.0f) * 255.0f));
      ok = out->write_image(OIIO::TypeDesc::UINT8, px.data());
    }
    ok = out->close() && ok;
  }
  if (!ok) {
    std::string err = out->geterror();
    out.reset();
    std::remove(temp.string().c_str());
    throw InputError(path + ": cannot write image: " + err);
  }
  out.reset();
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
  f.depth.assign(n, std::numeric_limits<float>::infinity());
  f.normal.assign(n, glm::vec3(0.0f));
  f.isoId.assign(n, -1);
  return f;
}

ImageData readImage(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  ImageData img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.nchannels;
  img.channelNames = spec.channelnames;
  img.sceneJson = spec.get_string_attribute("photic:scene");
  img.pixels.resize(size_t(img.width) * img.height * img.channels);
  if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError(path + ": cannot read image: " + in->geterror());
  in->close();
  return img;
}

}  // namespace photic
