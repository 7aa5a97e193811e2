// photic's own PNG reader and writer (render/png_io.h) against OpenImageIO's (the image module):
// the same images read back the same, value for value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include <tbb/global_control.h>

#include "core/error.h"
#include "render/image_backend.h"
#include "render/image_output.h"
#include "render/png_io.h"
#include "test_support.h"

namespace photic {
namespace {

// Where the image has no translucent pixel (OpenImageIO premultiplies those as it reads, and
// readImage() leaves them to it), readPng() gives OpenImageIO's values bit for bit.
void expectSameRead(const std::string& path, const std::string& what) {
  ImageData ours, theirs;
  bool translucent = true;
  ASSERT_EQ(readPng(path, ours, &translucent), "") << what;
  ASSERT_FALSE(translucent) << what;
  ASSERT_EQ(imageBackend().read(path, theirs), "") << what;
  EXPECT_EQ(ours.width, theirs.width) << what;
  EXPECT_EQ(ours.height, theirs.height) << what;
  EXPECT_EQ(ours.channels, theirs.channels) << what;
  EXPECT_EQ(ours.channelNames, theirs.channelNames) << what;
  EXPECT_EQ(ours.sceneJson, theirs.sceneJson) << what;
  ASSERT_EQ(ours.pixels.size(), theirs.pixels.size()) << what;
  EXPECT_EQ(0, std::memcmp(ours.pixels.data(), theirs.pixels.data(), ours.pixels.size() * sizeof(float))) << what;
}

TEST(PngIo, ReadsWhatOpenImageIoReads) {
  const std::string dir = test::tempDir("png_io");
  const int W = 37, H = 23;
  std::vector<uint8_t> bytes(size_t(W) * H * 4);
  std::vector<float> floats(bytes.size());
  for (size_t i = 0; i < bytes.size(); ++i) {
    bytes[i] = uint8_t((i * 37 + i / 7) & 0xFF);
    floats[i] = float((i * 7919) % 65536) / 65535.0f;
  }
  // Opaque: the alpha channel at its maximum (4 channels: every 4th value; 2: every 2nd).
  std::vector<uint8_t> opaque4 = bytes, opaque2 = bytes;
  std::vector<float> opaque4f = floats, opaque2f = floats;
  for (size_t i = 3; i < bytes.size(); i += 4) opaque4[i] = 255, opaque4f[i] = 1.0f;
  for (size_t i = 1; i < bytes.size(); i += 2) opaque2[i] = 255, opaque2f[i] = 1.0f;
  const std::vector<std::pair<std::string, std::string>> meta = {{"photic:scene", "{\"a\": 1}"},
                                                                  {"ImageDescription", "test"}};
  // Ours, as renders write it.
  ASSERT_EQ(writePngRgba8(dir + "/ours.png", W, H, opaque4.data(), meta), "");
  EXPECT_TRUE(isPngFile(dir + "/ours.png"));
  expectSameRead(dir + "/ours.png", "photic's RGBA");
  // OpenImageIO's, in the layouts it writes: Y, Y A, R G B, R G B A, 8 bits and from floats.
  const std::vector<std::vector<std::string>> layouts = {{"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
  for (const auto& names : layouts)
    for (bool isFloat : {false, true}) {
      ImageWrite w;
      w.path = dir + "/oiio_" + std::to_string(names.size()) + (isFloat ? "f" : "b") + ".png";
      w.width = W;
      w.height = H;
      w.channels = names;
      w.alphaChannel = names.back() == "A" ? int(names.size()) - 1 : -1;
      w.isFloat = isFloat;
      const bool a4 = names.size() == 4, a2 = names.size() == 2;
      w.floats = a4 ? opaque4f.data() : a2 ? opaque2f.data() : floats.data();
      w.bytes = a4 ? opaque4.data() : a2 ? opaque2.data() : bytes.data();
      w.attributes = meta;
      ASSERT_EQ(imageBackend().write(w), "") << w.path;
      expectSameRead(w.path, w.path);
    }
  // Through readImage: by the signature, whatever the name; other files go to the module,
  // and so do translucent PNGs, which read as OpenImageIO reads them (premultiplied).
  ImageData img = readImage(dir + "/ours.png");
  EXPECT_EQ(img.sceneJson, "{\"a\": 1}");
  ASSERT_EQ(writePngRgba8(dir + "/translucent.png", W, H, bytes.data(), meta), "");
  ImageData mine, module;
  bool translucent = false;
  ASSERT_EQ(readPng(dir + "/translucent.png", mine, &translucent), "");
  EXPECT_TRUE(translucent);
  ASSERT_EQ(imageBackend().read(dir + "/translucent.png", module), "");
  img = readImage(dir + "/translucent.png");
  EXPECT_EQ(img.pixels, module.pixels);
  EXPECT_NE(img.pixels, mine.pixels);
  EXPECT_FALSE(isPngFile(dir + "/missing.png"));
  EXPECT_THROW(readImage(dir + "/missing.png"), InputError);
  test::writeTextFile(dir + "/text.png", "not a PNG");
  EXPECT_FALSE(isPngFile(dir + "/text.png"));
  EXPECT_THROW(readImage(dir + "/text.png"), InputError);
}

// The PNG writer's bands (32 rows each, compressed in parallel, one zlib stream): images of
// one band, of several with a partial last one, of one pixel, read back the same by libpng
// and by OpenImageIO, whatever the thread count (the same file bytes).
TEST(PngIo, BandsMakeOneStreamWhateverTheThreads) {
  const std::string dir = test::tempDir("png_bands");
  const std::vector<std::pair<std::string, std::string>> meta = {{"photic:scene", "{\"b\": 2}"}};
  for (auto [W, H] :
       {std::pair{1, 1}, std::pair{5, 32}, std::pair{7, 33}, std::pair{64, 100}, std::pair{3, 200}}) {
    std::vector<uint8_t> rgba(size_t(W) * H * 4);
    for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = uint8_t((i * 131 + i / 5 + i / 977) & 0xFF);
    for (size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;  // opaque: OpenImageIO reads it as stored
    std::vector<std::string> files;
    for (int threads : {1, 2, 8}) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
      const std::string path =
          dir + "/" + std::to_string(W) + "x" + std::to_string(H) + "_" + std::to_string(threads) + ".png";
      ASSERT_EQ(writePngRgba8(path, W, H, rgba.data(), meta), "") << path;
      std::ifstream in(path, std::ios::binary);
      files.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      expectSameRead(path, path);
      ImageData img;
      ASSERT_EQ(readPng(path, img), "") << path;
      ASSERT_EQ(img.width, W);
      ASSERT_EQ(img.height, H);
      ASSERT_EQ(img.pixels.size(), rgba.size());
      for (size_t i = 0; i < rgba.size(); ++i)
        ASSERT_EQ(std::lround(img.pixels[i] * 255.0f), rgba[i]) << path << " byte " << i;
    }
    EXPECT_EQ(files[0], files[1]) << W << "x" << H;
    EXPECT_EQ(files[0], files[2]) << W << "x" << H;
  }
  EXPECT_NE(writePngRgba8(dir + "/empty.png", 0, 5, nullptr, meta), "");
}

// writeFrame's 8 bits per channel: clamp(c, 0, 1) * 255 in float, rounded as std::lround
// rounds it, at every half step and the floats next to it, and out of range or NaN.
TEST(PngIo, FrameBytesRoundAsLround) {
  std::vector<float> values = {0.0f, 1.0f, -0.5f, 2.0f, -INFINITY, INFINITY, NAN, 1e-30f};
  for (int k = 0; k < 256; ++k) {
    const float half = (float(k) + 0.5f) / 255.0f;
    values.push_back(half);
    values.push_back(std::nextafter(half, 0.0f));
    values.push_back(std::nextafter(half, 1.0f));
    values.push_back(float(k) / 255.0f);
  }
  while (values.size() % 4) values.push_back(0.25f);
  Frame frame;
  frame.width = int(values.size() / 4);
  frame.height = 1;
  for (size_t i = 0; i < values.size(); i += 4)
    frame.color.push_back(glm::vec4(values[i], values[i + 1], values[i + 2], values[i + 3]));
  const std::string path = test::tempDir("png_round") + "/frame.png";
  writeFrame(path, frame, ImageMetadata{});
  ImageData img;
  ASSERT_EQ(readPng(path, img, nullptr), "");
  ASSERT_EQ(img.pixels.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const long expected = std::lround(std::clamp(values[i], 0.0f, 1.0f) * 255.0f);
    EXPECT_EQ(std::lround(img.pixels[i] * 255.0f), std::isnan(values[i]) ? 0L : expected)
        << "value " << values[i];
  }
}

TEST(PngIo, TruncatedFileIsAnErrorNotACrash) {
  const std::string dir = test::tempDir("png_io_bad");
  const int W = 64, H = 64;
  std::vector<uint8_t> bytes(size_t(W) * H * 4, 128);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t(i * 13);
  ASSERT_EQ(writePngRgba8(dir + "/a.png", W, H, bytes.data(), {}), "");
  std::ifstream in(dir + "/a.png", std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.png", std::ios::binary) << data.substr(0, data.size() / 2);
  ImageData img;
  EXPECT_NE(readPng(dir + "/cut.png", img), "");
  EXPECT_THROW(readImage(dir + "/cut.png"), InputError);
}

}  // namespace
}  // namespace photic
