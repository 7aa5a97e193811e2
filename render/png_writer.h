#pragma once
// 8-bit RGBA PNGs written with libpng directly, so that a render to PNG (the usual case) does
// not load OpenImageIO's module and its ~260 libraries (render/image_backend.h). The file is
// what the module writes for the same frame: sRGB with its gAMA and cHRM fallbacks, and the
// string attributes as tEXt chunks ("ImageDescription" as PNG's "Description"; a key given
// twice keeps its last value). Both read back the same through readImage().
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace photic {

// Returns "" on success, else what went wrong (the caller removes the partial file).
std::string writePngRgba8(const std::string& path, int width, int height, const uint8_t* rgba,
                          const std::vector<std::pair<std::string, std::string>>& attributes);

}  // namespace photic
