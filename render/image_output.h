#pragma once
// Writing frames through OpenImageIO, atomically (temporary name, then rename).
//
// PNG and other 8-bit formats: RGBA, the colour values written as they were computed
// (transfer-function and isosurface colours are display, i.e. sRGB-encoded, values) and
// tagged sRGB. EXR: float layers R, G, B, A, Z (distance from the eye to the first
// isosurface hit, data units, +inf where none), N.X, N.Y, N.Z (its normal) and isoId
// (index of the first isosurface hit, -1 where none); extra named layers can be added.
// Every image carries the scene and the parameters in its metadata ("photic:scene").
#include <string>
#include <utility>
#include <vector>

#include "render/renderer.h"

namespace photic {

struct ImageLayer {
  std::string name;          // channel name in the EXR
  std::vector<float> values;  // width * height, row 0 at the top
};

struct ImageMetadata {
  std::string sceneJson;
  std::vector<std::pair<std::string, std::string>> extra;  // further string attributes
};

void writeFrame(const std::string& path, const Frame& frame, const ImageMetadata& metadata,
                const std::vector<ImageLayer>& extraLayers = {});

// A frame holding only colours (width * height, row 0 at the top) and no isosurface hits,
// for images that are not renders (line images, difference images) but go through writeFrame.
Frame colorFrame(int width, int height, std::vector<glm::vec4> color);

// An RGBA float image read back (for tests and `photic compare`); InputError if unreadable.
struct ImageData {
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> channelNames;
  std::vector<float> pixels;  // interleaved, width * height * channels
  std::string sceneJson;      // "photic:scene" metadata, if present
};
ImageData readImage(const std::string& path);

}  // namespace photic
