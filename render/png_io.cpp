#include "render/png_io.h"

#include <png.h>
#include <tbb/parallel_for.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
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

// The PNG written by hand, not by libpng, so that its image data can be compressed in
// parallel (docs/performance.md item 41): rows filtered by Sub and compressed in bands of
// kBandRows rows, each band a run of raw deflate blocks (zlib level 3, Z_FILTERED, as libpng
// was set to), all bands but the last ending with a sync flush on a byte boundary, so that
// their concatenation behind a zlib header, with the Adler-32 of all the rows combined from
// the bands', is one zlib stream. The bands are fixed by the rows, not by the threads: the
// same file whatever the thread count. Each band starts with an empty window: files within
// 1.5 % of one stream's.
constexpr int kBandRows = 32;

void put32(std::string& out, uint32_t v) {
  const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  out.append(b, 4);
}

// A chunk: length, type, data, CRC of type and data.
void putChunk(std::string& out, const char* type, const std::string& data) {
  put32(out, uint32_t(data.size()));
  const size_t at = out.size();
  out.append(type, 4);
  out += data;
  const uLong crc =
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(out.data() + at), uInt(out.size() - at));
  put32(out, uint32_t(crc));
}

// A thread's deflate state and buffers, kept from band to band (deflateReset, not a new
// deflateInit2 per band; the buffers are not zeroed again).
struct BandScratch {
  z_stream z{};
  bool ready = false;
  std::vector<uint8_t> raw;
  std::vector<uint8_t> out;
  ~BandScratch() {
    if (ready) deflateEnd(&z);
  }
};

// The bytes rows [y0, y1) take filtered: a filter byte, then the row's.
size_t filteredBytes(int width, int y0, int y1) { return size_t(y1 - y0) * (size_t(width) * 4 + 1); }

// Rows [y0, y1) filtered (a Sub filter byte, then each byte less the one 4 before it) and
// deflated into out; their Adler-32 in adler. False if zlib fails (out of memory).
bool deflateBand(int width, int y0, int y1, bool last, const uint8_t* rgba, std::string& out, uLong& adler) {
  thread_local BandScratch scratch;
  BandScratch& b = scratch;
  const size_t rowBytes = size_t(width) * 4;
  const size_t rawBytes = filteredBytes(width, y0, y1);
  if (b.raw.size() < rawBytes) b.raw.resize(rawBytes);
  for (int y = y0; y < y1; ++y) {
    uint8_t* r = b.raw.data() + size_t(y - y0) * (rowBytes + 1);
    const uint8_t* src = rgba + size_t(y) * rowBytes;
    r[0] = 1;  // Sub
    for (size_t i = 0; i < 4; ++i) r[1 + i] = src[i];
    for (size_t i = 4; i < rowBytes; ++i) r[1 + i] = uint8_t(src[i] - src[i - 4]);
  }
  adler = adler32(adler32(0L, Z_NULL, 0), b.raw.data(), uInt(rawBytes));
  if (!b.ready) {
    if (deflateInit2(&b.z, 3, Z_DEFLATED, -15, 8, Z_FILTERED) != Z_OK) return false;
    b.ready = true;
  } else if (deflateReset(&b.z) != Z_OK) {
    return false;
  }
  const size_t bound = deflateBound(&b.z, uLong(rawBytes)) + 16;
  if (b.out.size() < bound) b.out.resize(bound);
  b.z.next_in = b.raw.data();
  b.z.avail_in = uInt(rawBytes);
  b.z.next_out = b.out.data();
  b.z.avail_out = uInt(bound);
  const int ret = deflate(&b.z, last ? Z_FINISH : Z_SYNC_FLUSH);
  const bool ok = last ? ret == Z_STREAM_END : ret == Z_OK && b.z.avail_in == 0 && b.z.avail_out > 0;
  out.assign(reinterpret_cast<const char*>(b.out.data()), bound - b.z.avail_out);
  return ok;
}

// The whole file, in memory; "" on success, else what went wrong.
std::string encodePng(int width, int height, const uint8_t* rgba,
                      const std::vector<std::pair<std::string, std::string>>& text, std::string& file) {
  if (width <= 0 || height <= 0) return "the image is empty";
  if (size_t(width) * 4 + 1 > size_t(UINT32_MAX) / size_t(kBandRows))
    return "the image is too wide for a PNG";
  const int bands = (height + kBandRows - 1) / kBandRows;
  const size_t bandCount = static_cast<size_t>(bands);
  std::vector<std::string> data(bandCount);
  std::vector<uLong> adler(bandCount);
  std::atomic<bool> failed{false};
  tbb::parallel_for(0, bands, [&](int b) {
    const int y0 = b * kBandRows, y1 = std::min(height, y0 + kBandRows);
    if (!deflateBand(width, y0, y1, b == bands - 1, rgba, data[size_t(b)], adler[size_t(b)])) failed.store(true);
  });
  if (failed.load()) return "out of memory (zlib)";
  uLong total = adler[0];
  for (int b = 1; b < bands; ++b) {
    const int y0 = b * kBandRows, y1 = std::min(height, y0 + kBandRows);
    total = adler32_combine(total, adler[size_t(b)], z_off_t(filteredBytes(width, y0, y1)));
  }
  file.assign("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put32(ihdr, uint32_t(width));
  put32(ihdr, uint32_t(height));
  ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8 bits, RGBA, deflate, adaptive filters, no interlace
  putChunk(file, "IHDR", ihdr);
  // sRGB (absolute colorimetric), with the gAMA and cHRM that stand for it where a reader
  // lacks sRGB, as png_set_sRGB_gAMA_and_cHRM gave them.
  putChunk(file, "sRGB", std::string("\x03", 1));
  std::string gama;
  put32(gama, 45455);
  putChunk(file, "gAMA", gama);
  std::string chrm;
  for (uint32_t v : {31270u, 32900u, 64000u, 33000u, 30000u, 60000u, 15000u, 6000u}) put32(chrm, v);
  putChunk(file, "cHRM", chrm);
  for (const auto& [key, value] : text) {
    if (key.empty() || key.size() > 79 || key.find('\0') != std::string::npos)
      return "bad PNG text key '" + key + "'";
    putChunk(file, "tEXt", key + std::string(1, '\0') + value);
  }
  // One IDAT per band (any split of the stream is valid); the zlib header (deflate, 32 kB
  // window, level 3's flag) in the first, the Adler-32 in the last.
  for (size_t b = 0; b < data.size(); ++b) {
    std::string idat = b == 0 ? std::string("\x78\x5e", 2) : std::string();
    idat += data[b];
    if (b + 1 == data.size()) put32(idat, uint32_t(total));
    if (idat.size() > size_t(INT32_MAX)) return "a PNG band too big";
    putChunk(file, "IDAT", idat);
  }
  putChunk(file, "IEND", std::string());
  return "";
}

// Reads the whole image into pixels (bytes per row: rowBytes), with nothing in this frame
// whose destruction a longjmp back to libpng's setjmp would skip (the caller makes all it
// needs). On success: width, height, channels, bit depth, text.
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
  std::string bytes;
  if (std::string err = encodePng(width, height, rgba, chunks, bytes); !err.empty()) return err;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return std::strerror(errno);
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  const int writeErrno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!written) return std::strerror(writeErrno);
  if (!closed) return std::strerror(errno);
  return "";
}

}  // namespace photic
