#include "film/exr_io.h"

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfChromaticities.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "film_test_util.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

class ExrIo : public test::ScratchDir {};

ImageRGBA gradient(int w, int h, float scale = 1.0f) {
  ImageRGBA im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = im.at(x, y);
      p[0] = scale * (x + 0.25f) / w;
      p[1] = scale * (y + 0.5f) / h;
      p[2] = scale * 0.1f * float(x * y) - 0.3f;  // negative values are legal
      p[3] = (x + y) % 2 ? 1.0f : 0.5f;
    }
  return im;
}

ImageRGBA noise(int w, int h, unsigned seed) {
  ImageRGBA im(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 100.0f);
  for (float& v : im.pixels) v = u(rng);
  return im;
}

TEST_F(ExrIo, FloatRoundTripIsBitExact) {
  ImageRGBA im = gradient(7, 5);
  im.at(1, 1)[0] = 1e-30f;
  im.at(2, 1)[1] = 3.0e38f;
  im.at(3, 1)[2] = std::numeric_limits<float>::infinity();
  im.at(4, 1)[0] = std::numeric_limits<float>::quiet_NaN();  // NaN is written, not rejected
  fs::path p = dir() / "float.exr";
  ASSERT_EQ(writeExr(p, im, {}), "");

  ImageRGBA back;
  ASSERT_EQ(readExr(p, back), "");
  ASSERT_EQ(back.width, 7);
  ASSERT_EQ(back.height, 5);
  ASSERT_EQ(back.pixels.size(), im.pixels.size());
  for (size_t i = 0; i < im.pixels.size(); ++i) {
    if (std::isnan(im.pixels[i]))
      EXPECT_TRUE(std::isnan(back.pixels[i])) << i;
    else
      EXPECT_EQ(back.pixels[i], im.pixels[i]) << i;
  }
  // Row 0 is the top: the first scanline in the file is y = 0 of the image.
  Imf::InputFile f(p.c_str());
  EXPECT_EQ(f.header().lineOrder(), Imf::INCREASING_Y);
  EXPECT_EQ(f.header().compression(), Imf::ZIP_COMPRESSION);
  for (const char* c : {"R", "G", "B", "A"}) {
    ASSERT_NE(f.header().channels().findChannel(c), nullptr) << c;
    EXPECT_EQ(f.header().channels().findChannel(c)->type, Imf::FLOAT) << c;
  }
}

// A progress image (lookdev --watch's passes before the last): no compression, the same values.
TEST_F(ExrIo, UncompressedProgressImageRoundTripsBitExact) {
  ImageRGBA im = gradient(64, 48);
  im.at(5, 7)[1] = 1e-30f;
  ExrWriteOptions fast;
  fast.uncompressed = true;
  const fs::path p = dir() / "fast.exr", q = dir() / "zip.exr";
  ASSERT_EQ(writeExr(p, im, {}, fast), "");
  ASSERT_EQ(writeExr(q, im, {}), "");
  ImageRGBA back;
  ASSERT_EQ(readExr(p, back), "");
  ASSERT_EQ(back.pixels.size(), im.pixels.size());
  EXPECT_EQ(0, std::memcmp(back.pixels.data(), im.pixels.data(), im.pixels.size() * sizeof(float)));
  EXPECT_EQ(Imf::InputFile(p.c_str()).header().compression(), Imf::NO_COMPRESSION);
  EXPECT_EQ(Imf::InputFile(q.c_str()).header().compression(), Imf::ZIP_COMPRESSION);
  EXPECT_GT(fs::file_size(p), fs::file_size(q));
}

// A crop or tile: the full image as display window, the region as data window, and the AOV
// planes as float channels (even with --half), every value back as written.
TEST_F(ExrIo, RegionAndAovPlanesRoundTrip) {
  FilmImage image;
  image.region = {3, 5, 7, 8};
  image.rgba = ImageRGBA(4, 3);
  for (size_t i = 0; i < image.rgba.pixels.size(); ++i) image.rgba.pixels[i] = 0.25f * float(i);
  image.planes.push_back({"Z", {}});
  image.planes.push_back({"N.X", {}});
  for (auto& p : image.planes)
    for (int i = 0; i < 12; ++i)
      p.values.push_back(1e6f + 0.125f * float(i) + float(p.name.size()));
  const fs::path path = dir() / "tile.exr";
  ExrWriteOptions half;
  half.half = true;
  ASSERT_EQ(writeExr(path, image, 10, 9, ExrMetadata{}, half), "");
  ExrContents back;
  ASSERT_EQ(readExrContents(path, back), "");
  EXPECT_EQ(back.dataWindow, image.region);
  EXPECT_EQ(back.displayWidth, 10);
  EXPECT_EQ(back.displayHeight, 9);
  ASSERT_EQ(back.rgba.width, 4);
  ASSERT_EQ(back.rgba.height, 3);
  EXPECT_EQ(back.rgba.at(1, 0)[0], 1.0f);  // 0.25 * 4, exact in half
  ASSERT_EQ(back.planes.size(), 2u);
  for (const auto& p : back.planes) {
    const auto& written = p.name == "Z" ? image.planes[0].values : image.planes[1].values;
    EXPECT_EQ(p.values, written) << p.name << " stays 32-bit float";
  }
  // A region outside the display window is refused before anything is written.
  image.region = {8, 5, 12, 8};
  EXPECT_NE(writeExr(dir() / "bad.exr", image, 10, 9, ExrMetadata{}), "");
  EXPECT_FALSE(fs::exists(dir() / "bad.exr"));
}

TEST_F(ExrIo, HalfRoundTripWithinHalfPrecision) {
  ImageRGBA im = gradient(16, 9, 50.0f);
  fs::path p = dir() / "half.exr";
  ASSERT_EQ(writeExr(p, im, {}, ExrWriteOptions{.half = true}), "");
  Imf::InputFile f(p.c_str());
  EXPECT_EQ(f.header().channels().findChannel("R")->type, Imf::HALF);

  ImageRGBA back;
  ASSERT_EQ(readExr(p, back), "");
  ASSERT_EQ(back.pixels.size(), im.pixels.size());
  for (size_t i = 0; i < im.pixels.size(); ++i) {
    float v = im.pixels[i];
    EXPECT_EQ(back.pixels[i], float(Imath::half(v))) << i;  // exactly the half value
    EXPECT_LE(std::fabs(back.pixels[i] - v), std::fabs(v) * 0x1p-11f + 1e-7f) << i;
  }
}

TEST_F(ExrIo, MetadataStringsAndTypedAttributes) {
  ExrMetadata md;
  md.strings["illum/version"] = "0.1.0";
  md.strings["illum/commandLine"] = "illum render scene.obj --spp 64";
  md.strings["illum/workingSpace"] = "Linear Rec.709 (sRGB)";
  md.strings["owner"] = "tests";
  md.renderTimeSeconds = 12.5f;
  md.samplesPerPixel = 64;
  fs::path p = dir() / "meta.exr";
  ASSERT_EQ(writeExr(p, gradient(4, 4), md), "");

  ImageRGBA back;
  std::map<std::string, std::string> strings;
  ASSERT_EQ(readExr(p, back, &strings), "");
  for (const auto& [k, v] : md.strings) {
    ASSERT_TRUE(strings.count(k)) << k;
    EXPECT_EQ(strings[k], v) << k;
  }

  Imf::InputFile f(p.c_str());
  const Imf::Header& h = f.header();
  auto* time = h.findTypedAttribute<Imf::FloatAttribute>("renderTimeSeconds");
  ASSERT_NE(time, nullptr);
  EXPECT_EQ(time->value(), 12.5f);
  auto* spp = h.findTypedAttribute<Imf::IntAttribute>("samplesPerPixel");
  ASSERT_NE(spp, nullptr);
  EXPECT_EQ(spp->value(), 64);
  ASSERT_TRUE(Imf::hasChromaticities(h));
  const Imf::Chromaticities& c = Imf::chromaticities(h);
  EXPECT_FLOAT_EQ(c.red.x, 0.64f);
  EXPECT_FLOAT_EQ(c.red.y, 0.33f);
  EXPECT_FLOAT_EQ(c.green.x, 0.30f);
  EXPECT_FLOAT_EQ(c.green.y, 0.60f);
  EXPECT_FLOAT_EQ(c.blue.x, 0.15f);
  EXPECT_FLOAT_EQ(c.blue.y, 0.06f);
  EXPECT_FLOAT_EQ(c.white.x, 0.3127f);
  EXPECT_FLOAT_EQ(c.white.y, 0.3290f);
}

TEST_F(ExrIo, ChromaticitiesAndTypedAttributesAreOptional) {
  ExrMetadata md;
  md.writeChromaticities = false;  // renderTimeSeconds/samplesPerPixel 0 = unknown, not written
  fs::path p = dir() / "plain.exr";
  ASSERT_EQ(writeExr(p, gradient(2, 2), md), "");
  Imf::InputFile f(p.c_str());
  EXPECT_FALSE(Imf::hasChromaticities(f.header()));
  EXPECT_EQ(f.header().findTypedAttribute<Imf::FloatAttribute>("renderTimeSeconds"), nullptr);
  EXPECT_EQ(f.header().findTypedAttribute<Imf::IntAttribute>("samplesPerPixel"), nullptr);
}

TEST_F(ExrIo, MetadataKeyClashingWithHeaderAttributeIsAnError) {
  ExrMetadata md;
  md.strings["compression"] = "none";
  fs::path p = dir() / "clash.exr";
  std::string err = writeExr(p, gradient(2, 2), md);
  EXPECT_NE(err.find("compression"), std::string::npos) << err;
  EXPECT_NE(err.find(p.string()), std::string::npos) << err;
  EXPECT_TRUE(entries(dir()).empty());  // neither the target nor a temporary
}

TEST_F(ExrIo, OverwritingAnExistingFileWorks) {
  fs::path p = dir() / "over.exr";
  ASSERT_EQ(writeExr(p, gradient(3, 3), {}), "");
  ImageRGBA second = gradient(5, 2, 7.0f);
  ASSERT_EQ(writeExr(p, second, {}), "");
  ImageRGBA back;
  ASSERT_EQ(readExr(p, back), "");
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.pixels, second.pixels);
  EXPECT_EQ(entries(dir()), std::vector<std::string>{"over.exr"});
}

TEST_F(ExrIo, CreatesMissingParentDirectories) {
  fs::path p = dir() / "a" / "b" / "out.exr";
  ASSERT_EQ(writeExr(p, gradient(2, 2), {}), "");
  EXPECT_TRUE(fs::is_regular_file(p));
}

TEST_F(ExrIo, UnwritableLocationFailsWithMessage) {
  // /proc refuses new directories and files even for root.
  fs::path p = "/proc/illum-no-such-dir/out.exr";
  std::string err = writeExr(p, gradient(2, 2), {});
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find(p.string()), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(p));
}

TEST_F(ExrIo, FailedRenameRemovesTheTemporary) {
  // The target is a non-empty directory: the temporary is complete, the rename fails.
  fs::path p = dir() / "taken.exr";
  fs::create_directories(p / "child");
  std::string err = writeExr(p, gradient(4, 4), {});
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find(p.string()), std::string::npos) << err;
  EXPECT_FALSE(hasTemporary(dir())) << "temporary left behind";
  EXPECT_TRUE(fs::is_directory(p / "child"));
}

TEST_F(ExrIo, FailureMidWriteKeepsTheOldFileAndLeavesNoTemporary) {
  fs::path p = dir() / "keep.exr";
  ImageRGBA old = gradient(3, 3);
  ASSERT_EQ(writeExr(p, old, {}), "");

  // A file-size limit makes write() fail with EFBIG part-way through the (incompressible) image.
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto savedHandler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 16 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string err = writeExr(p, noise(256, 256, 1), {});
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, savedHandler);

  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find(p.string()), std::string::npos) << err;
  EXPECT_FALSE(hasTemporary(dir())) << "temporary left behind";
  ImageRGBA back;
  ASSERT_EQ(readExr(p, back), "");
  EXPECT_EQ(back.pixels, old.pixels);  // the previous image is untouched
}

TEST_F(ExrIo, EmptyImageIsAnError) {
  EXPECT_FALSE(writeExr(dir() / "empty.exr", ImageRGBA(), {}).empty());
  EXPECT_TRUE(entries(dir()).empty());
}

TEST_F(ExrIo, ReadingGarbageMissingOrTruncatedFilesGivesMessages) {
  ImageRGBA back;
  std::string err = readExr(dir() / "missing.exr", back);
  EXPECT_NE(err.find("missing.exr"), std::string::npos) << err;

  fs::path garbage = dir() / "garbage.exr";
  std::ofstream(garbage) << "this is not an EXR file at all";
  err = readExr(garbage, back);
  EXPECT_NE(err.find("not an OpenEXR file"), std::string::npos) << err;

  // A real EXR cut in half: the magic number is right, the data is not.
  fs::path full = dir() / "full.exr";
  ASSERT_EQ(writeExr(full, noise(64, 64, 2), {}), "");
  std::string bytes;
  {
    std::ifstream in(full, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  fs::path cut = dir() / "cut.exr";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  err = readExr(cut, back);
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("cut.exr"), std::string::npos) << err;

  EXPECT_FALSE(readExr(dir(), back).empty());  // a directory
}

TEST_F(ExrIo, ReadsDataWindowOffsetAndFillsMissingAlpha) {
  // Written directly with OpenEXR: RGB only, data window not at the origin.
  fs::path p = dir() / "offset.exr";
  Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(99, 99));
  Imath::Box2i data(Imath::V2i(10, 20), Imath::V2i(12, 21));  // 3 x 2
  Imf::Header h(display, data);
  for (const char* c : {"R", "G", "B"}) h.channels().insert(c, Imf::Channel(Imf::FLOAT));
  float px[2][3][3];
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) px[y][x][c] = float(100 * y + 10 * x + c);
  {
    Imf::OutputFile out(p.c_str(), h);
    Imf::FrameBuffer fb;
    for (int c = 0; c < 3; ++c)
      fb.insert(std::string(1, "RGB"[c]), Imf::Slice::Make(Imf::FLOAT, &px[0][0][c], data,
                                                           3 * sizeof(float), 9 * sizeof(float)));
    out.setFrameBuffer(fb);
    out.writePixels(2);
  }
  ImageRGBA back;
  ASSERT_EQ(readExr(p, back), "");
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(back.at(x, y)[c], px[y][x][c]);
      EXPECT_EQ(back.at(x, y)[3], 1.0f);
    }
}

TEST_F(ExrIo, FileWithoutRgbIsAnError) {
  fs::path p = dir() / "depth.exr";
  Imf::Header h(2, 2);
  h.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  float z[4] = {1, 2, 3, 4};
  {
    Imf::OutputFile out(p.c_str(), h);
    Imf::FrameBuffer fb;
    fb.insert("Z",
              Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z), sizeof(float), 2 * sizeof(float)));
    out.setFrameBuffer(fb);
    out.writePixels(2);
  }
  ImageRGBA back;
  std::string err = readExr(p, back);
  EXPECT_NE(err.find("no R, G, B"), std::string::npos) << err;
  EXPECT_NE(err.find("Z"), std::string::npos) << err;
}

}  // namespace
}  // namespace illum
