#pragma once
// Writing frames atomically (temporary name, then rename): PNG with libpng (render/png_io.h),
// the other formats through OpenImageIO's module (render/image_backend.h).
//
// PNG and other 8-bit formats: RGBA, the colour values written as they were computed
// (transfer-function and isosurface colours are display, i.e. sRGB-encoded, values) and
// tagged sRGB. EXR: float layers R, G, B, A, Z (distance from the eye to the first
// isosurface hit, data units, +inf where none), N.X, N.Y, N.Z (its normal) and isoId
// (index of the first isosurface hit, -1 where none); when an isosurface has lines,
// pel.mask, pel.strength and pel.scaled (Frame's line layers, NaN where the line test did
// not run); extra named layers can be added.
// Every image carries the scene and the parameters in its metadata ("photic:scene").
#include <string>
#include <utility>
#include <vector>

#include "render/image_backend.h"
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
// for images that are not renders (line images, difference images) but go through writeFrame;
// its hit layers are left empty, as RenderSettings::hitLayers off leaves them (an EXR of it
// holds no hit at any pixel).
Frame colorFrame(int width, int height, std::vector<glm::vec4> color);

// An image read back (ImageData, for tests and `photic compare`); InputError if unreadable.
ImageData readImage(const std::string& path);

}  // namespace photic
