#include "render/png_io.h"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>

namespace photic {

namespace {

struct ErrorText {
  char text[256] = {0};
};

[[noreturn]] void onError(png_structp png, png_const_charp message) {
  auto* e = static_cast<ErrorText*>(png_get_error_ptr(png));
  std::snprintf(e->text, sizeof e->text, "%s", message ? message : "libpng error");
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

// The libpng calls, with nothing in this frame that a longjmp back to its setjmp would skip
// the destruction of (everything it needs is made by the caller).
bool writeRows(std::FILE* file, int width, int height, png_bytep* rows, png_text* text, int textCount,
               ErrorText& error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, onError, onWarning);
  if (!png) {
    std::snprintf(error.text, sizeof error.text, "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    if (!error.text[0]) std::snprintf(error.text, sizeof error.text, "out of memory");
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_init_io(png, file);
  // zlib level 3 and the Sub filter on every row, not libpng's level 6 with its filter chosen
  // per row from all five: a 1024x1024 frame written 2-3x faster (docs/performance.md item
  // 30), in a file 31-66 % larger (Oxygen Post's: 78 KB against 47 KB). The same pixels.
  png_set_compression_level(png, 3);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
  if (textCount > 0) png_set_text(png, info, text, textCount);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

// Reads the whole image into pixels (bytes per row: rowBytes); like writeRows, nothing in
// this frame for a longjmp to skip. On success: width, height, channels, bit depth, text.
bool readRows(std::FILE* file, std::vector<uint8_t>& pixels, std::vector<png_bytep>& rows, int& width, int& height,
              int& channels, int& depth, std::string& scene, ErrorText& error) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, onError, onWarning);
  if (!png) {
    std::snprintf(error.text, sizeof error.text, "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    if (!error.text[0]) std::snprintf(error.text, sizeof error.text, "out of memory");
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  const int type = png_get_color_type(png, info);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (png_get_bit_depth(png, info) == 16) png_set_swap(png);  // to the host's order (x86: little-endian)
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  width = int(png_get_image_width(png, info));
  height = int(png_get_image_height(png, info));
  channels = png_get_channels(png, info);
  depth = png_get_bit_depth(png, info);
  const size_t rowBytes = png_get_rowbytes(png, info);
  pixels.resize(rowBytes * size_t(height));
  rows.resize(size_t(height));
  for (int y = 0; y < height; ++y) rows[size_t(y)] = pixels.data() + size_t(y) * rowBytes;
  png_read_image(png, rows.data());
  png_read_end(png, info);
  png_textp text = nullptr;
  int count = 0;
  png_get_text(png, info, &text, &count);
  for (int i = 0; i < count; ++i)
    if (std::strcmp(text[i].key, "photic:scene") == 0)  // tEXt and zTXt give text_length, iTXt itxt_length
      scene.assign(text[i].text, text[i].compression >= PNG_ITXT_COMPRESSION_NONE ? text[i].itxt_length
                                                                                 : text[i].text_length);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

bool isPngFile(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  png_byte signature[8];
  const bool png = std::fread(signature, 1, 8, file) == 8 && png_sig_cmp(signature, 0, 8) == 0;
  std::fclose(file);
  return png;
}

std::string readPng(const std::string& path, ImageData& img, bool* translucent) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return std::strerror(errno);
  std::vector<uint8_t> pixels;
  std::vector<png_bytep> rows;
  std::string scene;
  int width = 0, height = 0, channels = 0, depth = 8;
  ErrorText error;
  const bool ok = readRows(file, pixels, rows, width, height, channels, depth, scene, error);
  std::fclose(file);
  // libpng says "Read Error" when the data stops short.
  if (!ok) return std::strcmp(error.text, "Read Error") == 0 ? std::string("the PNG data ends early (a truncated file?)")
                                                              : "PNG: " + std::string(error.text);
  if (channels < 1 || channels > 4 || (depth != 8 && depth != 16)) return "unsupported PNG layout";
  img.width = width;
  img.height = height;
  img.channels = channels;
  static const std::vector<std::string> kNames[4] = {{"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
  img.channelNames = kNames[channels - 1];
  img.sceneJson = scene;
  const size_t n = size_t(width) * size_t(height) * size_t(channels);
  img.pixels.resize(n);
  if (depth == 8) {
    for (size_t i = 0; i < n; ++i) img.pixels[i] = float(pixels[i]) * (1.0f / 255.0f);
  } else {
    for (size_t i = 0; i < n; ++i) {
      uint16_t v;
      std::memcpy(&v, &pixels[2 * i], 2);
      img.pixels[i] = float(v) * (1.0f / 65535.0f);
    }
  }
  if (translucent) {
    *translucent = false;
    if (channels == 2 || channels == 4)
      for (size_t i = size_t(channels) - 1; i < n && !*translucent; i += size_t(channels))
        *translucent = img.pixels[i] < 1.0f;
  }
  return "";
}

std::string writePngRgba8(const std::string& path, int width, int height, const uint8_t* rgba,
                          const std::vector<std::pair<std::string, std::string>>& attributes) {
  // The chunks, one per key (the last value given), in the order the keys first came.
  std::vector<std::pair<std::string, std::string>> chunks;
  for (const auto& [key, value] : attributes) {
    const std::string k = key == "ImageDescription" ? "Description" : key;
    bool found = false;
    for (auto& c : chunks)
      if (c.first == k) c.second = value, found = true;
    if (!found) chunks.emplace_back(k, value);
  }
  std::vector<png_text> text(chunks.size());
  for (size_t i = 0; i < chunks.size(); ++i) {
    std::memset(&text[i], 0, sizeof text[i]);
    text[i].compression = PNG_TEXT_COMPRESSION_NONE;
    text[i].key = const_cast<char*>(chunks[i].first.c_str());
    text[i].text = const_cast<char*>(chunks[i].second.c_str());
    text[i].text_length = chunks[i].second.size();
  }
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) rows[size_t(y)] = const_cast<png_bytep>(rgba + size_t(y) * size_t(width) * 4);
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return std::strerror(errno);
  ErrorText error;
  const bool ok = writeRows(file, width, height, rows.data(), text.data(), int(text.size()), error);
  const bool closed = std::fclose(file) == 0;
  if (!ok) return error.text;
  if (!closed) return std::strerror(errno);
  return "";
}

}  // namespace photic
