#include "film/preview.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <vector>

#include "color/ocio_config.h"
#include "film/display_encode.h"
#include "film_test_util.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

class Preview : public test::ScratchDir {};

struct Bytes {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> data;
  const uint8_t* at(int x, int y) const { return &data[(size_t(y) * width + x) * channels]; }
};

// Reads the stored 8-bit values as they are in the file (no alpha association by OIIO).
Bytes readBytes(const fs::path& p) {
  Bytes b;
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(p.string(), &config);
  if (!in) {
    ADD_FAILURE() << "cannot open " << p << ": " << OIIO::geterror();
    return b;
  }
  const OIIO::ImageSpec& spec = in->spec();
  b.width = spec.width, b.height = spec.height, b.channels = spec.nchannels;
  b.data.resize(size_t(b.width) * b.height * b.channels);
  EXPECT_TRUE(in->read_image(0, 0, 0, b.channels, OIIO::TypeDesc::UINT8, b.data.data()))
      << in->geterror();
  in->close();
  return b;
}

ImageRGBA row(const std::vector<float>& greys, float alpha = 1.0f) {
  ImageRGBA im(int(greys.size()), 1);
  for (int x = 0; x < im.width; ++x) {
    float* p = im.at(x, 0);
    p[0] = p[1] = p[2] = greys[size_t(x)];
    p[3] = alpha;
  }
  return im;
}

// quantize8 is lround(v * 255) clamped: at and around every half step, and on random values.
TEST(Quantize8, RoundsAsLround) {
  auto reference = [](float v) -> int {
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return 255;
    return int(std::lround(v * 255.0f));
  };
  std::vector<float> vs = {0.0f, -0.0f, -1.0f, 1.0f, 2.0f, NAN, INFINITY, 0x1p-149f};
  for (int k = 0; k < 256; ++k)
    for (float c : {(float(k) + 0.5f) / 255.0f, float(k) / 255.0f}) {
      float x = c;
      for (int step = 0; step < 8; ++step) x = std::nextafter(x, 0.0f);
      for (int step = 0; step < 16; ++step, x = std::nextafter(x, 2.0f)) vs.push_back(x);
    }
  uint32_t h = 1;
  for (int k = 0; k < 100000; ++k) {
    h = h * 1664525u + 1013904223u;
    vs.push_back(float(h >> 8) * 0x1p-24f);
  }
  for (float v : vs) ASSERT_EQ(int(quantize8(v)), reference(v)) << v;
}

TEST_F(Preview, StandardViewEncodesSrgbAndClamps) {
  // 0.5 linear -> 0.7354 sRGB -> 187.5 -> 188; above 1 clamps; negative clamps to 0.
  ImageRGBA im = row({0.5f, 0.0f, 1.0f, 4.0f, -0.25f, 0.0031308f, 0.18f});
  fs::path p = dir() / "preview.png";
  ASSERT_EQ(writePreview(p, im), "");
  Bytes b = readBytes(p);
  ASSERT_EQ(b.width, 7);
  ASSERT_EQ(b.channels, 4);
  const int expected[7] = {188, 0, 255, 255, 0, 10, 118};  // 0.0404*255 = 10.3; 0.4614*255 = 117.7
  for (int x = 0; x < 7; ++x) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(int(b.at(x, 0)[c]), expected[x]) << "x=" << x;
    EXPECT_EQ(int(b.at(x, 0)[3]), 255) << "x=" << x;
  }
  EXPECT_EQ(entries(dir()), std::vector<std::string>{"preview.png"});
}

TEST_F(Preview, AlphaIsKeptAndColourUnpremultiplied) {
  ImageRGBA im(3, 1);
  float px[3][4] = {{0.25f, 0.25f, 0.25f, 0.5f},  // premultiplied 0.5 grey at half coverage
                    {0.0f, 0.0f, 0.0f, 0.0f},
                    {1.0f, 0.5f, 0.0f, 1.0f}};
  for (int x = 0; x < 3; ++x)
    for (int c = 0; c < 4; ++c) im.at(x, 0)[c] = px[x][c];
  fs::path p = dir() / "alpha.png";
  ASSERT_EQ(writePreview(p, im), "");
  Bytes b = readBytes(p);
  ASSERT_EQ(b.channels, 4);
  EXPECT_EQ(int(b.at(0, 0)[0]), 188);
  EXPECT_EQ(int(b.at(0, 0)[3]), 128);  // 0.5 * 255 = 127.5 -> 128
  EXPECT_EQ(int(b.at(1, 0)[3]), 0);
  EXPECT_EQ(int(b.at(2, 0)[0]), 255);
  EXPECT_EQ(int(b.at(2, 0)[1]), 188);
  EXPECT_EQ(int(b.at(2, 0)[2]), 0);
  EXPECT_EQ(int(b.at(2, 0)[3]), 255);
}

TEST_F(Preview, WithoutAlphaWritesRgb) {
  PreviewOptions o;
  o.alpha = false;
  fs::path p = dir() / "rgb.png";
  ASSERT_EQ(writePreview(p, row({0.25f}, 0.5f), o), "");
  Bytes b = readBytes(p);
  ASSERT_EQ(b.channels, 3);
  // Composited over black, so not un-premultiplied: 0.25 -> 0.5371 -> 137 (not 188).
  EXPECT_EQ(int(b.at(0, 0)[0]), 137);
}

TEST_F(Preview, RawViewSkipsTheEncoding) {
  PreviewOptions o;
  o.display = "sRGB";
  o.view = "Raw";
  fs::path p = dir() / "raw.png";
  ASSERT_EQ(writePreview(p, row({0.5f, 0.25f}), o), "");
  Bytes b = readBytes(p);
  EXPECT_EQ(int(b.at(0, 0)[0]), 128);  // 127.5 rounds up
  EXPECT_EQ(int(b.at(1, 0)[0]), 64);   // 63.75
}

TEST_F(Preview, JpegByExtension) {
  ImageRGBA im(8, 8);
  for (size_t i = 0; i < im.pixels.size(); i += 4)
    im.pixels[i] = im.pixels[i + 1] = im.pixels[i + 2] = 0.5f, im.pixels[i + 3] = 1.0f;
  fs::path p = dir() / "preview.jpg";
  ASSERT_EQ(writePreview(p, im), "");
  Bytes b = readBytes(p);
  ASSERT_EQ(b.channels, 3);                 // JPEG has no alpha
  EXPECT_NEAR(int(b.at(4, 4)[0]), 188, 2);  // lossy, but a flat image survives almost exactly
  auto in = OIIO::ImageInput::open(p.string());
  ASSERT_TRUE(in);
  EXPECT_EQ(std::string(in->format_name()), "jpeg");
}

TEST_F(Preview, UnknownDisplayOrViewListsTheAvailableOnes) {
  PreviewOptions o;
  o.view = "Filmic";
  std::string err = writePreview(dir() / "x.png", row({0.5f}), o);
  EXPECT_NE(err.find("Filmic"), std::string::npos) << err;
  EXPECT_NE(err.find("Standard"), std::string::npos) << err;
  EXPECT_NE(err.find("Raw"), std::string::npos) << err;

  o = {};
  o.display = "Rec.2020";
  err = writePreview(dir() / "x.png", row({0.5f}), o);
  EXPECT_NE(err.find("Rec.2020"), std::string::npos) << err;
  EXPECT_NE(err.find("\"sRGB\""), std::string::npos) << err;
  EXPECT_TRUE(entries(dir()).empty());
}

TEST_F(Preview, UnknownFormatAndUnwritablePathFailCleanly) {
  std::string err = writePreview(dir() / "x.notaformat", row({0.5f}));
  EXPECT_NE(err.find("x.notaformat"), std::string::npos) << err;
  EXPECT_TRUE(entries(dir()).empty()) << "temporary left behind";

  err = writePreview("/proc/illum-no-such-dir/p.png", row({0.5f}));
  EXPECT_NE(err.find("/proc/illum-no-such-dir/p.png"), std::string::npos) << err;

  fs::create_directories(dir() / "taken.png" / "child");  // rename onto a non-empty directory
  err = writePreview(dir() / "taken.png", row({0.5f}));
  EXPECT_FALSE(err.empty());
  EXPECT_FALSE(hasTemporary(dir()));
}

TEST_F(Preview, OverwritesAnExistingPreview) {
  fs::path p = dir() / "o.png";
  ASSERT_EQ(writePreview(p, row({0.0f, 0.0f})), "");
  ASSERT_EQ(writePreview(p, row({1.0f})), "");
  Bytes b = readBytes(p);
  EXPECT_EQ(b.width, 1);
  EXPECT_EQ(int(b.at(0, 0)[0]), 255);
}

TEST_F(Preview, UsesAnExplicitConfig) {
  ColorConfig cfg = loadColorConfig(fs::path(ILLUM_SOURCE_DIR) / "config/ocio/config.ocio");
  PreviewOptions o;
  o.config = &cfg;
  fs::path p = dir() / "c.png";
  ASSERT_EQ(writePreview(p, row({0.5f}), o), "");
  EXPECT_EQ(int(readBytes(p).at(0, 0)[0]), 188);
}

// Regression (reliability issue, defect 8): a preview whose working copy cannot be allocated
// ended the render with exit 3 and no context. It is an output error with a message. The child
// process gets an address-space limit just above what it already uses, so the preview's copy
// of a 4096 x 4096 image (256 MB) cannot be allocated.
TEST_F(Preview, AllocationFailureIsAMessageNotACrash) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's operator new aborts instead of throwing std::bad_alloc";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  GTEST_SKIP() << "AddressSanitizer's operator new aborts instead of throwing std::bad_alloc";
#endif
#endif
  const fs::path out = dir() / "big.png";
  ImageRGBA image(4096, 4096);
  writePreview(dir() / "warm.png", row({0.5f}), {});  // OCIO and OIIO loaded before the limit
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::ifstream statm("/proc/self/statm");
    size_t pages = 0;
    statm >> pages;
    const rlim_t limit = rlim_t(pages) * rlim_t(::sysconf(_SC_PAGESIZE)) + (64u << 20);
    struct rlimit rl {
      limit, limit
    };
    ::setrlimit(RLIMIT_AS, &rl);
    try {
      const std::string err = writePreview(out, image, {});
      ::_exit(err.find("not enough memory") != std::string::npos ? 0 : err.empty() ? 2 : 3);
    } catch (...) {
      ::_exit(4);  // the exception escaped
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "the child crashed (signal " << WTERMSIG(status) << ")";
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "2: it succeeded, 3: another error, 4: the exception escaped";
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// PNG goes through libpng (film/png_file.h), other formats through OpenImageIO: the same
// display encoding, so the same stored bytes in a lossless format.
TEST_F(Preview, PngAndTiffStoreTheSameBytes) {
  ImageRGBA im(37, 5);
  for (size_t i = 0; i < im.pixels.size(); ++i)
    im.pixels[i] = (i % 4 == 3) ? float(i % 7) / 6.0f : float((i * 7919) % 1000) / 400.0f - 0.2f;
  for (bool alpha : {true, false}) {
    PreviewOptions options;
    options.alpha = alpha;
    ASSERT_EQ(writePreview(dir() / "a.png", im, options), "");
    ASSERT_EQ(writePreview(dir() / "a.tif", im, options), "");
    const Bytes png = readBytes(dir() / "a.png"), tif = readBytes(dir() / "a.tif");
    EXPECT_EQ(png.channels, alpha ? 4 : 3);
    EXPECT_EQ(png.width, 37);
    EXPECT_EQ(png.channels, tif.channels);
    size_t first = 0;
    while (first < png.data.size() && first < tif.data.size() && png.data[first] == tif.data[first])
      ++first;
    EXPECT_TRUE(png.data == tif.data)
        << "alpha " << alpha << ": first difference at byte " << first << " of " << png.data.size()
        << ": " << (first < png.data.size() ? int(png.data[first]) : -1) << " vs "
        << (first < tif.data.size() ? int(tif.data[first]) : -1);
  }
}

}  // namespace
}  // namespace illum
