// libphotic_oiio.so: photic's use of OpenImageIO, loaded on first use (render/image_backend.h
// says why). Only plain values cross the boundary; errors come back as text.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "render/image_backend.h"

namespace photic {

namespace {

std::string writeImage(const ImageWrite& w) {
  auto out = OIIO::ImageOutput::create(w.path);
  if (!out) {
    const std::string why = OIIO::geterror();
    const size_t dot = w.path.rfind('.');
    const std::string ext = dot == std::string::npos ? w.path : w.path.substr(dot);
    return "no image writer for '" + ext + "'" + (why.empty() ? std::string() : " (" + why + ")");
  }
  const int nc = static_cast<int>(w.channels.size());
  OIIO::ImageSpec spec(w.width, w.height, nc, w.isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  spec.channelnames = w.channels;
  spec.alpha_channel = w.alphaChannel;
  spec.z_channel = w.zChannel;
  for (const auto& [k, v] : w.attributes) spec.attribute(k, v);
  bool ok = out->open(w.path, spec);
  if (ok) {
    ok = w.isFloat ? out->write_image(OIIO::TypeDesc::FLOAT, w.floats) : out->write_image(OIIO::TypeDesc::UINT8, w.bytes);
    ok = out->close() && ok;
  }
  return ok ? std::string() : out->geterror();
}

std::string readImage(const std::string& path, ImageData& img) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return OIIO::geterror();
  const OIIO::ImageSpec& spec = in->spec();
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.nchannels;
  img.channelNames = spec.channelnames;
  img.sceneJson = spec.get_string_attribute("photic:scene");
  img.pixels.resize(size_t(img.width) * img.height * img.channels);
  if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data())) return in->geterror();
  in->close();
  return "";
}

std::string drawText(float* rgba, int width, int height, int x, int baseline, const std::string& text, int fontSize,
                     const std::string& font, const float color[4]) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(width, height, 4, OIIO::TypeDesc::FLOAT), rgba);  // draws into rgba
  if (OIIO::ImageBufAlgo::render_text(buf, x, baseline, text, fontSize, font, OIIO::cspan<float>(color, 4))) return "";
  const std::string why = buf.geterror();
  return why.empty() ? "font " + font + " not found" : why;
}

const ImageBackend kBackend{kImageBackendVersion, writeImage, readImage, drawText};

}  // namespace

extern "C" __attribute__((visibility("default"))) const ImageBackend* photic_image_backend() { return &kBackend; }

}  // namespace photic
