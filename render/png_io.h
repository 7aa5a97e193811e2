#pragma once
// PNGs written (by hand, with zlib: the image data compressed in bands in parallel) and read
// (with libpng) directly, so that a render to PNG (the usual case) and a comparison of PNGs do
// not load OpenImageIO's module and its ~260 libraries (render/image_backend.h). Written:
// 8-bit RGBA, what the module writes for the same frame:
// sRGB with its gAMA and cHRM fallbacks, and the string attributes as tEXt chunks
// ("ImageDescription" as PNG's "Description"; a key given twice keeps its last value). Read:
// any PNG, as OpenImageIO reads it (tests/render/png_io_test.cpp compares the two).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "render/image_backend.h"

namespace photic {

// Returns "" on success, else what went wrong (the caller removes the partial file).
std::string writePngRgba8(const std::string& path, int width, int height, const uint8_t* rgba,
                          const std::vector<std::pair<std::string, std::string>>& attributes);

// Whether the file starts with PNG's signature (false when it cannot be read).
bool isPngFile(const std::string& path);
// The PNG's channels as stored (palettes expanded to RGB, a tRNS chunk to an alpha channel,
// gray below 8 bits to 8): Y, Y A, R G B or R G B A, values over 255 or 65535 as floats, and
// its "photic:scene" text. "" on success, else what went wrong. *translucent: whether an
// alpha value lies below its maximum; OpenImageIO premultiplies the colours of such pixels
// as it reads them (its own way), so readImage() leaves those PNGs to the module and every
// PNG reads back as it did through OpenImageIO.
std::string readPng(const std::string& path, ImageData& image, bool* translucent = nullptr);

}  // namespace photic
