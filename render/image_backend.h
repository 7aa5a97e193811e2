#pragma once
// OpenImageIO behind a module loaded on first use. Debian's OpenImageIO links some 260 shared
// libraries (ffmpeg, OpenCV, GDAL, DICOM, ...); every process that links it spends about
// 0.47 s in the dynamic loader before main() on the 2-core machine, more than a whole frame
// of most scenes (docs/performance.md). So photic's programs do not link it: the image code
// is the module libphotic_oiio.so (render/oiio/oiio_backend.cpp), opened with dlopen the
// first time an image is written, read or labelled, and only those runs pay for it.
//
// The module is the file $PHOTIC_IMAGE_MODULE names, if set; else libphotic_oiio.so next to
// the executable, or else at the path it was built at. Error naming what was tried when none
// opens.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace photic {

// An image read back as floats (all its channels).
struct ImageData {
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> channelNames;
  std::vector<float> pixels;  // interleaved, width * height * channels, row 0 at the top
  std::string sceneJson;      // "photic:scene" metadata, if present
};

// An image to write: interleaved pixels, row 0 at the top, as floats (EXR) or 8-bit values.
struct ImageWrite {
  std::string path;  // the file to write (the format from its extension)
  int width = 0, height = 0;
  std::vector<std::string> channels;
  int alphaChannel = -1, zChannel = -1;
  bool isFloat = false;
  const float* floats = nullptr;    // width * height * channels, when isFloat
  const uint8_t* bytes = nullptr;   // likewise, otherwise
  std::vector<std::pair<std::string, std::string>> attributes;  // string metadata
};

// What the module provides. Each returns "" on success, else what went wrong.
struct ImageBackend {
  int version;  // kImageBackendVersion of the module's build
  std::string (*write)(const ImageWrite& image);
  std::string (*read)(const std::string& path, ImageData& image);
  // Text into an RGBA float image (width * height, row 0 at the top) at (x, baseline).
  std::string (*drawText)(float* rgba, int width, int height, int x, int baseline, const std::string& text,
                          int fontSize, const std::string& font, const float color[4]);
};
constexpr int kImageBackendVersion = 1;

// The module's entry point (extern "C", so that dlsym finds it by this name).
extern "C" const ImageBackend* photic_image_backend();
using ImageBackendEntry = const ImageBackend* (*)();

// The loaded module's functions (loaded once, thread-safe).
const ImageBackend& imageBackend();

}  // namespace photic
