#include "render/png_writer.h"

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

}  // namespace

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
