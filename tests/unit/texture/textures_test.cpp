// Texture cache + lookups through OIIO (src/texture): colour spaces, cache reuse, every option
// with an analytic expectation, channel selection, failure handling.
#include "texture/textures.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "color/ocio_config.h"
#include "core/srgb.h"
#include "texture_test_util.h"

namespace illum {
namespace {

using testing::TempDir;

TextureMap makeMap(const std::string& path, const std::string& keyword = "map_Kd") {
  TextureMap m;
  m.keyword = keyword;
  m.file = std::filesystem::path(path).filename().string();
  m.resolvedPath = path;
  m.loc.line = 7;
  return m;
}

TexCoord at(float u, float v) {
  TexCoord tc;
  tc.uvw = {u, v, 0};
  return tc;
}

struct Fixture : ::testing::Test {
  TempDir dir;
  std::filesystem::path cacheDir = dir.path() / "cache";
  TextureCache cache{cacheDir};
  Textures tex{&cache};
  Diagnostics diag;
  Textures::Perthread* thread() { return tex.threadInfo(); }
};

void expectRgb(const TexColor& c, Vec3f want, float tol = 1e-3f) {
  EXPECT_TRUE(c.applied);
  EXPECT_NEAR(c.rgb.x, want.x, tol);
  EXPECT_NEAR(c.rgb.y, want.y, tol);
  EXPECT_NEAR(c.rgb.z, want.z, tol);
}

TEST_F(Fixture, Srgb8BitMidGreyBecomesLinear) {
  std::string f = dir.file("grey128.png");
  testing::writeGrey8(f, 128);
  int id = tex.add(makeMap(f), TextureRole::Color, diag);
  ASSERT_GE(id, 0) << Diagnostics::format(diag.all().at(0));
  EXPECT_EQ(tex.info(id).colorspace, "sRGB - Texture");
  TexColor c = tex.lookup(thread(), id, at(0.5f, 0.5f));
  expectRgb(c, Vec3f(0.2158f));
  EXPECT_NEAR(c.rgb.x, srgbToLinear(128.0f / 255.0f), 1e-3f);
  // A single-channel grey PNG converts its grey the same way.
  std::string g = dir.file("grey1.png");
  testing::writeGrey8(g, 128, 1);
  int gid = tex.add(makeMap(g), TextureRole::Color, diag);
  ASSERT_GE(gid, 0);
  expectRgb(tex.lookup(thread(), gid, at(0.3f, 0.6f)), Vec3f(0.2158f));
}

TEST_F(Fixture, FloatImageStaysLinear) {
  std::string f = dir.file("lin.exr");
  testing::writeImage(f, 8, 8, 3, OIIO::TypeDesc::FLOAT,
                      [](int, int, int c) { return c == 0 ? 0.3f : (c == 1 ? 2.5f : 0.01f); });
  int id = tex.add(makeMap(f), TextureRole::Color, diag);
  ASSERT_GE(id, 0);
  EXPECT_EQ(tex.info(id).colorspace, colorConfig().workingSpace);
  expectRgb(tex.lookup(thread(), id, at(0.5f, 0.5f)), {0.3f, 2.5f, 0.01f}, 1e-5f);
  // -cc on forces the sRGB input transform even on a float file.
  TextureMap cc = makeMap(f);
  cc.options.colorCorrection = true;
  int ccid = tex.add(cc, TextureRole::Color, diag);
  ASSERT_GE(ccid, 0);
  EXPECT_NEAR(tex.lookup(thread(), ccid, at(0.5f, 0.5f)).rgb.x, srgbToLinear(0.3f), 1e-5f);
}

TEST_F(Fixture, DataMapsStayRaw) {
  std::string f = dir.file("grey128.png");
  testing::writeGrey8(f, 128);
  for (TextureRole role : {TextureRole::Scalar, TextureRole::Bump, TextureRole::Normal}) {
    int id = tex.add(makeMap(f, "map_d"), role, diag);
    ASSERT_GE(id, 0);
    EXPECT_EQ(tex.info(id).colorspace, "Raw");
    EXPECT_NEAR(tex.lookupScalar(thread(), id, at(0.5f, 0.5f)).value, 128.0f / 255.0f, 1e-6f);
    EXPECT_NEAR(tex.lookup(thread(), id, at(0.5f, 0.5f)).rgb.y, 128.0f / 255.0f, 1e-6f);
  }
  // -colorspace overrides: a colour map tagged Raw is not converted, a data map tagged sRGB is.
  TextureMap raw = makeMap(f);
  raw.options.colorspace = "raw";
  int rid = tex.add(raw, TextureRole::Color, diag);
  ASSERT_GE(rid, 0);
  EXPECT_NEAR(tex.lookup(thread(), rid, at(0.5f, 0.5f)).rgb.x, 128.0f / 255.0f, 1e-6f);
  TextureMap srgb = makeMap(f, "map_d");
  srgb.options.colorspace = "srgb_tx";
  int sid = tex.add(srgb, TextureRole::Scalar, diag);
  ASSERT_GE(sid, 0);
  EXPECT_NEAR(tex.lookupScalar(thread(), sid, at(0.5f, 0.5f)).value, 0.2158f, 1e-3f);
  EXPECT_EQ(diag.warningCount(), 0u);
}

TEST_F(Fixture, UnknownColorspaceWarnsAndMapIsAbsent) {
  std::string f = dir.file("grey128.png");
  testing::writeGrey8(f, 128);
  TextureMap m = makeMap(f);
  m.options.colorspace = "no-such-space";
  EXPECT_EQ(tex.add(m, TextureRole::Color, diag, {"scene.mtl"}), -1);
  ASSERT_EQ(diag.warningCount(), 1u);
  EXPECT_EQ(diag.all()[0].file, "scene.mtl");
  EXPECT_EQ(diag.all()[0].line, 7);
}

TEST(TextureCacheTest, SecondRenderReusesAndChangesReconvert) {
  TempDir dir;
  std::string f = dir.file("img.png");
  testing::writeGrey8(f, 100);
  auto cacheDir = dir.path() / "cache";
  Diagnostics diag;
  std::string firstTx;
  {
    TextureCache cache(cacheDir);
    Textures tex(&cache);
    int id = tex.add(makeMap(f), TextureRole::Color, diag);
    ASSERT_GE(id, 0);
    EXPECT_EQ(cache.conversions(), 1u);
    EXPECT_EQ(cache.reuses(), 0u);
    firstTx = tex.info(id).txPath;
    EXPECT_TRUE(std::filesystem::exists(firstTx));
    EXPECT_EQ(std::filesystem::path(firstTx).parent_path(), cacheDir);
    // The same file again in the same process: no new conversion.
    ASSERT_GE(tex.add(makeMap(f), TextureRole::Color, diag), 0);
    EXPECT_EQ(cache.conversions(), 1u);
    EXPECT_EQ(cache.reuses(), 1u);
  }
  {
    // "Second render": a fresh cache object on the same directory finds the .tx on disk.
    TextureCache cache(cacheDir);
    Textures tex(&cache);
    int id = tex.add(makeMap(f), TextureRole::Color, diag);
    ASSERT_GE(id, 0);
    EXPECT_EQ(cache.conversions(), 0u);
    EXPECT_EQ(cache.reuses(), 1u);
    EXPECT_EQ(tex.info(id).txPath, firstTx);
    // A different setting (data instead of colour) is a different cache entry.
    int did = tex.add(makeMap(f, "map_d"), TextureRole::Scalar, diag);
    ASSERT_GE(did, 0);
    EXPECT_EQ(cache.conversions(), 1u);
    EXPECT_NE(tex.info(did).txPath, firstTx);
    TextureMap over = makeMap(f);
    over.options.colorspace = "Raw";
    ASSERT_GE(tex.add(over, TextureRole::Color, diag), 0);
    EXPECT_EQ(cache.conversions(), 2u);
  }
  // Changed content under the same name: new conversion, new value.
  testing::writeGrey8(f, 200);
  {
    TextureCache cache(cacheDir);
    Textures tex(&cache);
    int id = tex.add(makeMap(f), TextureRole::Color, diag);
    ASSERT_GE(id, 0);
    EXPECT_EQ(cache.conversions(), 1u);
    EXPECT_NE(tex.info(id).txPath, firstTx);
    EXPECT_NEAR(tex.lookup(tex.threadInfo(), id, at(0.5f, 0.5f)).rgb.x,
                srgbToLinear(200.0f / 255.0f), 2e-3f);
  }
  EXPECT_EQ(diag.warningCount(), 0u);
  // No temporary files are left behind.
  for (auto& e : std::filesystem::directory_iterator(cacheDir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(TextureCacheTest, ConcurrentConversionsAreSafe) {
  // Several "renders" (independent caches) convert the same image at once: all succeed and one
  // complete .tx remains with its .sum record, with no temporary files left.
  TempDir dir;
  std::string f = dir.file("img.png");
  testing::writeQuadrants(f);
  auto cacheDir = dir.path() / "cache";
  std::vector<std::thread> threads;
  std::vector<int> ok(4, 0);
  for (int i = 0; i < 4; ++i)
    threads.emplace_back([&, i] {
      TextureCache cache(cacheDir);
      std::string error;
      ok[size_t(i)] = cache.get(f, TextureRequest{}, &error).has_value();
    });
  for (auto& t : threads) t.join();
  for (int v : ok) EXPECT_TRUE(v);
  int tx = 0, sums = 0, other = 0;
  for (auto& e : std::filesystem::directory_iterator(cacheDir)) {
    const auto ext = e.path().extension();
    (ext == ".tx" ? tx : ext == ".sum" ? sums : other)++;
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
  }
  EXPECT_EQ(tx, 1);
  EXPECT_EQ(sums, 1);
  EXPECT_EQ(other, 0);
}

// Every mip level's pixels of a .tx, as stored (two conversions of one image differ only in
// the DateTime tag).
std::string txPixels(const std::filesystem::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return "cannot open " + path.string();
  std::string all;
  for (int level = 0; in->seek_subimage(0, level); ++level) {
    const OIIO::ImageSpec& spec = in->spec();
    std::string pixels(spec.image_bytes(), '\0');
    if (!in->read_image(0, level, 0, spec.nchannels, spec.format, pixels.data()))
      return "cannot read " + path.string();
    all += fmt::format("{}x{}x{} {}|", spec.width, spec.height, spec.nchannels, spec.format);
    all += pixels;
  }
  return all;
}

// A scene's first render converts its images together (TextureCache::prepare): each once, to
// the very file a conversion on its own writes, and the get() that follows is not a reuse.
TEST(TextureCacheTest, PreparedImagesAreConvertedOnceToTheFilesAConversionAloneWrites) {
  TempDir dir;
  std::vector<std::string> files;
  for (int i = 0; i < 4; ++i) {
    files.push_back(dir.file("img" + std::to_string(i) + ".png"));
    testing::writeGrey8(files.back(), 40 + 50 * i, 3, 256);
  }
  std::vector<std::pair<std::string, TextureRequest>> items;
  for (const std::string& f : files) items.emplace_back(f, TextureRequest{});
  items.emplace_back(files[0], TextureRequest{});  // the same image and settings twice
  TextureRequest data;
  data.colorData = false;
  items.emplace_back(files[1], data);  // another setting: another entry

  TextureCache together(dir.path() / "together");
  together.prepare(items);
  EXPECT_EQ(together.conversions(), 5u);
  EXPECT_EQ(together.reuses(), 0u);
  TextureCache alone(dir.path() / "alone");
  for (size_t i = 0; i + 1 < items.size(); ++i) {
    if (i == 4) continue;  // (the duplicate)
    std::string error;
    const auto a = together.get(items[i].first, items[i].second, &error);
    ASSERT_TRUE(a) << error;
    EXPECT_FALSE(a->reused) << "the first get() after prepare() is the conversion's own";
    const auto b = alone.get(items[i].first, items[i].second, &error);
    ASSERT_TRUE(b) << error;
    EXPECT_EQ(a->txPath.filename(), b->txPath.filename());
    const std::string pixels = txPixels(a->txPath);
    EXPECT_GT(pixels.size(), size_t(256 * 256 * 3));
    EXPECT_TRUE(pixels == txPixels(b->txPath)) << a->txPath;
  }
  std::string error;
  ASSERT_TRUE(together.get(items.back().first, items.back().second, &error)) << error;
  EXPECT_EQ(together.conversions(), 5u);
  EXPECT_EQ(together.reuses(), 0u);
  // Asked again, each is now a reuse.
  ASSERT_TRUE(together.get(files[2], TextureRequest{}, &error)) << error;
  EXPECT_EQ(together.reuses(), 1u);
  // A later render's prepare() finds them on disk and converts nothing.
  TextureCache later(dir.path() / "together");
  later.prepare(items);
  EXPECT_EQ(later.conversions(), 0u);
  EXPECT_EQ(later.reuses(), 0u);
  ASSERT_TRUE(later.get(files[3], TextureRequest{}, &error)) << error;
  EXPECT_EQ(later.reuses(), 1u);
}

// The colour conversion of 8- and 16-bit images looks each channel's code up in a table: the
// .tx's top level holds exactly what OCIO's processor gives pixel by pixel, for every code of
// every channel (RGB, grey, grey + alpha with its alpha untouched; PNGs, which libpng decodes,
// and a TGA, which OpenImageIO reads in its own format), and a map written uncompressed holds
// the same pixels as one deflated.
TEST(TextureCacheTest, IntegerImagesConvertThroughTheirCodesToTheProcessorsValues) {
  TempDir dir;
  const ColorProcessor proc =
      getProcessor(chooseSourceColorSpace(TextureRequest{}, false), colorConfig().workingSpace);
  ASSERT_FALSE(proc.isNoOp());
  struct Case {
    const char* name;
    OIIO::TypeDesc type;
    int channels;
  };
  for (const Case& k :
       {Case{"rgb8.png", OIIO::TypeDesc::UINT8, 3}, Case{"grey8.png", OIIO::TypeDesc::UINT8, 1},
        Case{"greyalpha8.png", OIIO::TypeDesc::UINT8, 2},
        Case{"rgba16.png", OIIO::TypeDesc::UINT16, 4},
        Case{"rgb8.tga", OIIO::TypeDesc::UINT8, 3}}) {  // (read by OpenImageIO)
    SCOPED_TRACE(k.name);
    const int size = 256;
    const float maxCode = k.type == OIIO::TypeDesc::UINT8 ? 255.0f : 65535.0f;
    // Every 8-bit code in each channel (channels shifted against each other), and for 16 bits
    // codes spread over the whole range.
    std::mt19937 rng(7);
    std::vector<float> source(size_t(size) * size * size_t(k.channels));
    for (size_t i = 0; i < source.size(); ++i) {
      const uint32_t code = k.type == OIIO::TypeDesc::UINT8
                                ? uint32_t((i / size_t(k.channels) + 37 * (i % k.channels)) % 256)
                                : uint32_t(rng() % 65536);
      source[i] = float(code) / maxCode;
    }
    const std::string file = dir.file(k.name);
    {
      OIIO::ImageSpec spec(size, size, k.channels, k.type);
      spec.attribute("oiio:UnassociatedAlpha", 1);  // the values as given, alpha or not
      auto out = OIIO::ImageOutput::create(file);
      ASSERT_TRUE(out && out->open(file, spec));
      ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, source.data()));
      out->close();
    }
    // What the reader gives, converted by the processor pixel by pixel.
    std::vector<float> read(source.size());
    {
      OIIO::ImageSpec config;
      config.attribute("oiio:UnassociatedAlpha", 1);  // (as the cache reads)
      auto in = OIIO::ImageInput::open(file, &config);
      ASSERT_TRUE(in);
      ASSERT_TRUE(in->read_image(0, 0, 0, k.channels, OIIO::TypeDesc::FLOAT, read.data()));
    }
    std::vector<float> expected = read;
    for (size_t p = 0; p < size_t(size) * size; ++p) {
      float* px = &read[p * size_t(k.channels)];
      float rgb[3] = {px[0], px[k.channels >= 3 ? 1 : 0], px[k.channels >= 3 ? 2 : 0]};
      proc.applyRGB(rgb);
      for (int c = 0; c < (k.channels >= 3 ? 3 : 1); ++c)
        expected[p * size_t(k.channels) + size_t(c)] = rgb[c];
    }
    TextureCache deflated(dir.path() / "deflated"), uncompressed(dir.path() / "uncompressed");
    uncompressed.setUncompressed(true);
    std::string error;
    const auto a = deflated.get(file, TextureRequest{}, &error);
    ASSERT_TRUE(a) << error;
    const auto b = uncompressed.get(file, TextureRequest{}, &error);
    ASSERT_TRUE(b) << error;
    auto in = OIIO::ImageInput::open(a->txPath.string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().get_string_attribute("compression"), "zip");
    std::vector<float> top(source.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, k.channels, OIIO::TypeDesc::FLOAT, top.data()));
    size_t differing = 0;
    for (size_t i = 0; i < top.size(); ++i) differing += top[i] != expected[i];
    EXPECT_EQ(differing, 0u);
    auto inB = OIIO::ImageInput::open(b->txPath.string());
    ASSERT_TRUE(inB);
    EXPECT_EQ(inB->spec().get_string_attribute("compression"), "none");
    EXPECT_TRUE(txPixels(a->txPath) == txPixels(b->txPath));
  }
}

// Conversions running at once hold their working-memory estimates: with a budget that fits one
// image's, they run one at a time, and every image is still converted (one larger than the
// whole budget takes all of it).
TEST(TextureCacheTest, ConversionsRunAtOnceOnlyWithinTheWorkingMemoryBudget) {
  TempDir dir;
  std::vector<std::pair<std::string, TextureRequest>> items;
  for (int i = 0; i < 6; ++i) {
    items.emplace_back(dir.file("img" + std::to_string(i) + ".png"), TextureRequest{});
    testing::writeGrey8(items.back().first, 30 + 30 * i, 3, 384);
  }
  TextureCache cache(dir.path() / "cache");
  cache.setWorkingMemoryForTesting(textureWorkingBytes(384, 384, 3) * 3 / 2);
  cache.prepare(items);
  EXPECT_EQ(cache.conversions(), 6u);
  EXPECT_EQ(cache.mostConcurrentConversions(), 1);
  TextureCache tight(dir.path() / "tight");
  tight.setWorkingMemoryForTesting(1000);
  tight.prepare(items);
  EXPECT_EQ(tight.conversions(), 6u);
  EXPECT_EQ(tight.mostConcurrentConversions(), 1);
}

// The cache keeps its .tx files under its size limit: after a conversion, the entries used
// least recently go first (a reuse counts as a use), never one the cache has served.
TEST(TextureCacheTest, CacheStaysUnderItsSizeLimitDroppingTheLeastRecentlyUsed) {
  TempDir dir;
  const auto cacheDir = dir.path() / "cache";
  std::vector<std::string> files;
  for (int i = 0; i < 4; ++i) {
    files.push_back(dir.file("img" + std::to_string(i) + ".png"));
    testing::writeGrey8(files.back(), 20 + 60 * i, 3, 128);
  }
  auto convert = [&](const std::string& f, uint64_t limit) {
    TextureCache cache(cacheDir);  // another render each time
    if (limit) cache.setSizeLimitForTesting(limit);
    std::string error;
    const auto t = cache.get(f, TextureRequest{}, &error);
    EXPECT_TRUE(t) << error;
    return std::make_pair(t ? t->txPath : std::filesystem::path(), cache.evictions());
  };
  // Entries last used `days` ago (nothing used within the last day is removed).
  const auto usedDaysAgo = [](const std::filesystem::path& tx, int days) {
    std::filesystem::last_write_time(txSumPath(tx), std::filesystem::file_time_type::clock::now() -
                                                        std::chrono::hours(24 * days));
  };
  const auto [a, none] = convert(files[0], 0);
  const uint64_t entry = std::filesystem::file_size(a) + std::filesystem::file_size(txSumPath(a));
  const uint64_t limit = entry * 3 - entry / 2;  // room for two and a half entries
  const auto [b, none2] = convert(files[1], limit);
  usedDaysAgo(a, 3);
  usedDaysAgo(b, 2);
  EXPECT_EQ(convert(files[0], limit).first, a);  // a reused: now more recent than b
  const auto [c, evicted] = convert(files[2], limit);
  EXPECT_EQ(evicted, 1u);
  EXPECT_TRUE(std::filesystem::exists(a));
  EXPECT_FALSE(std::filesystem::exists(b));
  EXPECT_FALSE(std::filesystem::exists(txSumPath(b)));
  EXPECT_TRUE(std::filesystem::exists(c));
  // What one cache serves is never removed, even when it alone exceeds the limit, nor what was
  // used within the day (c, just made).
  usedDaysAgo(a, 2);
  TextureCache small(cacheDir);
  small.setSizeLimitForTesting(1);
  std::string error;
  const auto d = small.get(files[3], TextureRequest{}, &error);
  ASSERT_TRUE(d) << error;
  EXPECT_TRUE(std::filesystem::exists(d->txPath));
  EXPECT_FALSE(std::filesystem::exists(a));
  EXPECT_TRUE(std::filesystem::exists(c));
  EXPECT_EQ(small.evictions(), 1u);
  // The limit from the environment, and a bad value said.
  setenv("ILLUM_TEXTURE_CACHE_MAX_MB", "64", 1);
  EXPECT_EQ(TextureCache(cacheDir).sizeLimit(), uint64_t(64) << 20);
  setenv("ILLUM_TEXTURE_CACHE_MAX_MB", "lots", 1);
  const TextureCache bad(cacheDir);
  EXPECT_EQ(bad.sizeLimit(), TextureCache::kDefaultCacheLimit);
  EXPECT_NE(bad.limitWarning().find("ILLUM_TEXTURE_CACHE_MAX_MB='lots'"), std::string::npos);
  unsetenv("ILLUM_TEXTURE_CACHE_MAX_MB");
}

// Regression (reliability issue, defect 4): a .tx truncated to 100 bytes, or another image's
// .tx planted under the expected name, was reused silently. Both now fail the size and content
// check recorded at conversion and are converted again; lookups see the real image.
TEST(TextureCacheTest, TruncatedOrPlantedCacheEntriesAreConvertedAgain) {
  TempDir dir;
  const std::string f = dir.file("quad.png"), other = dir.file("grey.png");
  testing::writeQuadrants(f);
  testing::writeGrey8(other, 200);
  const auto cacheDir = dir.path() / "cache";
  std::filesystem::path tx, otherTx;
  {
    TextureCache cache(cacheDir);
    std::string error;
    tx = cache.get(f, TextureRequest{}, &error)->txPath;
    otherTx = cache.get(other, TextureRequest{}, &error)->txPath;
  }
  auto quadrantRed = [&](size_t expectedConversions) {
    TextureCache cache(cacheDir);
    Textures tex(&cache);
    Diagnostics diag;
    const int id = tex.add(makeMap(f), TextureRole::Color, diag);
    EXPECT_EQ(cache.conversions(), expectedConversions);
    TexColor c = tex.lookup(tex.threadInfo(), id, at(0.25f, 0.25f));  // lower left: red
    return c.rgb.x > 0.9f && c.rgb.y < 0.1f;
  };
  EXPECT_TRUE(quadrantRed(0)) << "an intact entry is reused";
  std::filesystem::resize_file(tx, 100);
  EXPECT_TRUE(quadrantRed(1)) << "a truncated entry is converted again";
  std::filesystem::copy_file(otherTx, tx, std::filesystem::copy_options::overwrite_existing);
  EXPECT_TRUE(quadrantRed(1)) << "a planted entry is converted again";
  EXPECT_TRUE(quadrantRed(0));
}

// Regression (defect 4): a cache directory that others can write, or that another user owns, is
// not used (someone could plant textures there); the warning says so and where textures went.
TEST(TextureCacheTest, DirectoriesOthersCanWriteAreNotUsed) {
  TempDir dir;
  const auto open = dir.path() / "open-cache";
  std::filesystem::create_directories(open);
  std::filesystem::permissions(open, std::filesystem::perms::all);  // 0777
  TextureCache cache(open);
  EXPECT_NE(cache.directory(), open);
  EXPECT_NE(cache.directoryWarning().find("writable by other users"), std::string::npos)
      << cache.directoryWarning();
  // A directory the cache creates itself is private.
  const auto fresh = dir.path() / "fresh" / "tx";
  TextureCache created(fresh);
  EXPECT_EQ(created.directory(), fresh);
  EXPECT_EQ(created.directoryWarning(), "");
  EXPECT_EQ(std::filesystem::status(fresh).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_all);
  if (::getuid() == 0) {  // root can hand a directory to another user
    const auto foreign = dir.path() / "foreign";
    std::filesystem::create_directories(foreign);
    ASSERT_EQ(::chown(foreign.c_str(), 65534, 65534), 0);
    ::chmod(foreign.c_str(), 0755);
    TextureCache c(foreign);
    EXPECT_NE(c.directory(), foreign);
    EXPECT_NE(c.directoryWarning().find("owned by another user"), std::string::npos);
  }
}

TEST(TextureCacheTest, DirectorySelectionAndFallback) {
  TempDir dir;
  setenv("ILLUM_TEXTURE_CACHE", dir.file("env-cache").c_str(), 1);
  EXPECT_EQ(TextureCache::defaultDirectory(), dir.path() / "env-cache");
  unsetenv("ILLUM_TEXTURE_CACHE");
  setenv("XDG_CACHE_HOME", dir.file("xdg").c_str(), 1);
  EXPECT_EQ(TextureCache::defaultDirectory(), dir.path() / "xdg" / "illum/tx");
  unsetenv("XDG_CACHE_HOME");
  // An unwritable directory falls back to a temp directory that works.
  TextureCache cache("/proc/illum-cannot-write-here");
  EXPECT_NE(cache.directory(), std::filesystem::path("/proc/illum-cannot-write-here"));
  EXPECT_TRUE(std::filesystem::is_directory(cache.directory()));
}

TEST(TextureCacheTest, ContentHash) {
  TempDir dir;
  testing::writeBytes(dir.file("a"), "hello world, this is a file");
  testing::writeBytes(dir.file("b"), "hello world, this is a filf");
  testing::writeBytes(dir.file("c"), "hello world, this is a file");
  EXPECT_EQ(hashFileContent(dir.file("a")), hashFileContent(dir.file("c")));
  EXPECT_NE(hashFileContent(dir.file("a")), hashFileContent(dir.file("b")));
  EXPECT_FALSE(hashFileContent(dir.file("missing")).has_value());
}

TEST_F(Fixture, QuadrantsOffsetAndScale) {
  std::string f = dir.file("quad.png");
  testing::writeQuadrants(f);
  int id = tex.add(makeMap(f), TextureRole::Color, diag);
  ASSERT_GE(id, 0);
  const Vec3f red(1, 0, 0), green(0, 1, 0), blue(0, 0, 1), white(1, 1, 1);
  expectRgb(tex.lookup(thread(), id, at(0.25f, 0.25f)), red);
  expectRgb(tex.lookup(thread(), id, at(0.75f, 0.25f)), green);
  expectRgb(tex.lookup(thread(), id, at(0.25f, 0.75f)), blue);
  expectRgb(tex.lookup(thread(), id, at(0.75f, 0.75f)), white);

  TextureMap o = makeMap(f);
  o.options.offset = {0.5f, 0.5f, 0.0f};
  int oid = tex.add(o, TextureRole::Color, diag);
  expectRgb(tex.lookup(thread(), oid, at(0.25f, 0.25f)), white);
  expectRgb(tex.lookup(thread(), oid, at(0.75f, 0.25f)), blue);
  expectRgb(tex.lookup(thread(), oid, at(0.25f, 0.75f)), green);
  expectRgb(tex.lookup(thread(), oid, at(0.75f, 0.75f)), red);

  TextureMap s = makeMap(f);
  s.options.scale = {2.0f, 2.0f, 1.0f};
  int sid = tex.add(s, TextureRole::Color, diag);
  for (float base : {0.0f, 0.5f}) {  // the pattern repeats in each half
    expectRgb(tex.lookup(thread(), sid, at(base + 0.125f, 0.125f)), red);
    expectRgb(tex.lookup(thread(), sid, at(base + 0.375f, 0.125f)), green);
    expectRgb(tex.lookup(thread(), sid, at(base + 0.125f, 0.875f)), blue);
    expectRgb(tex.lookup(thread(), sid, at(base + 0.375f, 0.875f)), white);
  }

  // -s 2 2 -clamp on: only the lower-left quarter of the surface shows the map.
  TextureMap c = s;
  c.options.clamp = true;
  int cid = tex.add(c, TextureRole::Color, diag);
  expectRgb(tex.lookup(thread(), cid, at(0.125f, 0.125f)), red);
  expectRgb(tex.lookup(thread(), cid, at(0.375f, 0.375f)), white);
  EXPECT_FALSE(tex.lookup(thread(), cid, at(0.625f, 0.125f)).applied);
  EXPECT_FALSE(tex.lookup(thread(), cid, at(0.125f, 0.625f)).applied);
  EXPECT_FALSE(tex.lookupScalar(thread(), cid, at(0.7f, 0.7f)).applied);
  // The "not applied" results are neutral.
  EXPECT_EQ(tex.lookup(thread(), cid, at(0.9f, 0.9f)).rgb, Vec3f(1.0f));
}

// -clamp on: the coverage test alone decides where the map applies (spec §2.7); the texels just
// inside [0,1] keep their value (the filter repeats the edge, it used to blend in a black
// outside: a constant 0.5 read 0.44 in the last half texel, a ramp's last texel 0.81 for 0.95).
TEST_F(Fixture, ClampKeepsTheTexelsInsideUpToTheEdge) {
  std::string grey = dir.file("grey128.png");
  testing::writeGrey8(grey, 128, 4, 4);  // RGBA, alpha 128 too (for the decal's m)
  // A ramp along u: texel x holds (x + 0.5)/16 (raw, data maps).
  std::string ramp = dir.file("ramp.png");
  testing::writeImage(ramp, 16, 16, 1, OIIO::TypeDesc::UINT8,
                      [](int x, int, int) { return std::round(255.0f * (x + 0.5f) / 16.0f); });
  const float half = 128.0f / 255.0f, last = std::round(255.0f * 15.5f / 16.0f) / 255.0f,
              first = std::round(255.0f * 0.5f / 16.0f) / 255.0f;
  auto clamped = [&](const std::string& f, const char* keyword) {
    TextureMap m = makeMap(f, keyword);
    m.options.clamp = true;
    return m;
  };
  const int kd = tex.add(clamped(grey, "map_Kd"), TextureRole::Color, diag);
  const int d = tex.add(clamped(grey, "map_d"), TextureRole::Scalar, diag);
  const int decal = tex.add(clamped(grey, "decal"), TextureRole::Decal, diag);
  const int r = tex.add(clamped(ramp, "map_d"), TextureRole::Scalar, diag);
  ASSERT_TRUE(kd >= 0 && d >= 0 && decal >= 0 && r >= 0);
  const float kdHalf = tex.lookup(thread(), kd, at(0.5f, 0.5f)).rgb.x;  // sRGB 128, linear
  for (Vec2f uv : {Vec2f(0.999f, 0.5f), Vec2f(0.001f, 0.5f), Vec2f(0.5f, 0.999f),
                   Vec2f(0.5f, 0.001f), Vec2f(0.0f, 0.0f), Vec2f(1.0f, 1.0f)}) {
    SCOPED_TRACE(::testing::Message() << "uv " << uv.x << " " << uv.y);
    expectRgb(tex.lookup(thread(), kd, at(uv.x, uv.y)), Vec3f(kdHalf), 1e-4f);
    TexScalar sd = tex.lookupScalar(thread(), d, at(uv.x, uv.y));
    EXPECT_TRUE(sd.applied);
    EXPECT_NEAR(sd.value, half, 1e-4f);
    TexScalar sdecal = tex.lookupScalar(thread(), decal, at(uv.x, uv.y));
    EXPECT_TRUE(sdecal.applied);
    EXPECT_NEAR(sdecal.value, half, 1e-4f);
  }
  // A footprint reaching past the edge (a filtered lookup) does not darken either.
  TexCoord wide = at(0.99f, 0.5f);
  wide.dudx = wide.dvdy = 0.1f;
  expectRgb(tex.lookup(thread(), kd, wide), Vec3f(kdHalf), 1e-4f);
  // The ramp's last and first texels keep their values up to the edges.
  EXPECT_NEAR(tex.lookupScalar(thread(), r, at(0.999f, 0.5f)).value, last, 1e-4f);
  EXPECT_NEAR(tex.lookupScalar(thread(), r, at(0.001f, 0.5f)).value, first, 1e-4f);
  // Outside, the map still does not apply.
  EXPECT_FALSE(tex.lookupScalar(thread(), r, at(1.001f, 0.5f)).applied);
}

TEST_F(Fixture, BlendOffStopsFilteringAlongThatAxisAndBoostNarrows) {
  std::string f = dir.file("quad.png");
  testing::writeQuadrants(f);
  TexCoord wide = at(0.4f, 0.25f);
  wide.dudx = 0.5f;  // a footprint half the texture wide along u: reaches the green half
  int id = tex.add(makeMap(f), TextureRole::Color, diag);
  TexColor blended = tex.lookup(thread(), id, wide);
  EXPECT_GT(blended.rgb.y, 0.1f);  // green from the right half leaks in
  TextureMap off = makeMap(f);
  off.options.blendu = false;
  int oid = tex.add(off, TextureRole::Color, diag);
  expectRgb(tex.lookup(thread(), oid, wide), {1, 0, 0});
  TextureMap boost = makeMap(f);
  boost.options.boost = 3.0f;
  int bid = tex.add(boost, TextureRole::Color, diag);
  TexColor boosted = tex.lookup(thread(), bid, wide);
  EXPECT_LT(boosted.rgb.y, blended.rgb.y);  // narrower filter, less leakage
}

TEST_F(Fixture, ImfchanPicksEachChannel) {
  std::string f = dir.file("chan.png");
  testing::writeImage(f, 8, 8, 4, OIIO::TypeDesc::UINT8, [](int, int, int c) {
    const float v[4] = {200, 100, 50, 150};
    return v[c];
  });
  auto scalar = [&](char ch, TextureRole role = TextureRole::Scalar) {
    TextureMap m = makeMap(f, "map_Ns");
    m.options.imfchan = ch;
    int id = tex.add(m, role, diag);
    EXPECT_GE(id, 0);
    return tex.lookupScalar(thread(), id, at(0.5f, 0.5f)).value;
  };
  EXPECT_NEAR(scalar('r'), 200 / 255.0f, 1e-6f);
  EXPECT_NEAR(scalar('g'), 100 / 255.0f, 1e-6f);
  EXPECT_NEAR(scalar('b'), 50 / 255.0f, 1e-6f);
  EXPECT_NEAR(scalar('m'), 150 / 255.0f, 1e-6f);
  const float lum = (0.2126f * 200 + 0.7152f * 100 + 0.0722f * 50) / 255.0f;
  EXPECT_NEAR(scalar('l'), lum, 1e-5f);
  EXPECT_NEAR(scalar(0), lum, 1e-5f);                               // default for scalar maps: l
  EXPECT_NEAR(scalar(0, TextureRole::Decal), 150 / 255.0f, 1e-6f);  // default for decal: m
  EXPECT_EQ(diag.warningCount(), 0u);
  // The RGBA lookup of the same image keeps colour and alpha raw under alpha (no premultiply).
  TextureMap raw = makeMap(f);
  raw.options.colorspace = "Raw";
  int rid = tex.add(raw, TextureRole::Color, diag);
  TexColor c = tex.lookup(thread(), rid, at(0.5f, 0.5f));
  EXPECT_NEAR(c.rgb.x, 200 / 255.0f, 1e-6f);
  EXPECT_NEAR(c.alpha, 150 / 255.0f, 1e-6f);
}

TEST_F(Fixture, ImfchanZAndMissingAlphaFallBackToLuminance) {
  std::string z = dir.file("depth.exr");
  testing::writeImage(z, 4, 4, 4, OIIO::TypeDesc::FLOAT,
                      [](int, int, int c) { return c == 3 ? 7.5f : 0.5f; }, {"R", "G", "B", "Z"});
  TextureMap zm = makeMap(z, "disp");
  zm.options.imfchan = 'z';
  int zid = tex.add(zm, TextureRole::Scalar, diag);
  ASSERT_GE(zid, 0);
  EXPECT_FLOAT_EQ(tex.lookupScalar(thread(), zid, at(0.5f, 0.5f)).value, 7.5f);

  std::string f = dir.file("rgb.png");
  testing::writeImage(f, 4, 4, 3, OIIO::TypeDesc::UINT8,
                      [](int, int, int c) { return c == 0 ? 255.0f : 0.0f; });
  TextureMap m = makeMap(f, "decal");
  int id = tex.add(m, TextureRole::Decal, diag);  // default m, but there is no alpha
  ASSERT_GE(id, 0);
  EXPECT_EQ(tex.info(id).imfchan, 'l');
  EXPECT_EQ(diag.warningCount(), 1u);
  EXPECT_NEAR(tex.lookupScalar(thread(), id, at(0.5f, 0.5f)).value, 0.2126f, 1e-5f);
}

TEST_F(Fixture, MmOnBlackMapDGivesBase) {
  std::string f = dir.file("black.png");
  testing::writeGrey8(f, 0);
  TextureMap m = makeMap(f, "map_d");
  m.options.mmBase = 0.2f;
  m.options.mmGain = 0.8f;
  int id = tex.add(m, TextureRole::Scalar, diag);
  ASSERT_GE(id, 0);
  EXPECT_FLOAT_EQ(tex.lookupScalar(thread(), id, at(0.3f, 0.3f)).value, 0.2f);
}

TEST_F(Fixture, DecalWithHalfAlphaMixesExactly) {
  std::string f = dir.file("decal.png");
  testing::writeImage(f, 8, 8, 4, OIIO::TypeDesc::UINT8, [](int, int, int c) {
    const float v[4] = {255, 255, 255, 128};
    return v[c];
  });
  int did = tex.add(makeMap(f, "decal"), TextureRole::Decal, diag);
  ASSERT_GE(did, 0);
  TexScalar delta = tex.lookupScalar(thread(), did, at(0.5f, 0.5f));
  EXPECT_NEAR(delta.value, 128.0f / 255.0f, 1e-6f);
  const Vec3f mapColor(1.0f, 0.5f, 0.0f), K(0.0f, 0.0f, 1.0f);
  Vec3f mixed = mtl::decalBlend(mapColor, K, delta.value);
  const float d = 128.0f / 255.0f;
  EXPECT_NEAR(mixed.x, d, 1e-6f);
  EXPECT_NEAR(mixed.y, 0.5f * d, 1e-6f);
  EXPECT_NEAR(mixed.z, 1.0f - d, 1e-6f);
  // Outside a clamped decal δ = 0 (K unchanged).
  TextureMap c = makeMap(f, "decal");
  c.options.clamp = true;
  int cid = tex.add(c, TextureRole::Decal, diag);
  TexScalar out = tex.lookupScalar(thread(), cid, at(1.5f, 0.5f));
  EXPECT_FALSE(out.applied);
  EXPECT_EQ(out.value, 0.0f);
}

TEST_F(Fixture, ZeroTurbulenceEqualsNoTurbulence) {
  std::string f = dir.file("ramp.png");
  testing::writeImage(f, 64, 64, 3, OIIO::TypeDesc::UINT8,
                      [](int x, int y, int c) { return float(c == 0 ? 4 * x : 4 * y); });
  int plain = tex.add(makeMap(f), TextureRole::Color, diag);
  TextureMap t0 = makeMap(f);
  t0.options.given.push_back("t");
  t0.options.turbulence = Vec3f(0.0f);
  int zero = tex.add(t0, TextureRole::Color, diag);
  TextureMap t1 = makeMap(f);
  t1.options.turbulence = Vec3f(0.5f, 0.5f, 0.0f);
  int turb = tex.add(t1, TextureRole::Color, diag);
  int moved = 0;
  for (int i = 0; i < 64; ++i) {
    TexCoord tc = at(0.23f + 0.007f * i, 0.27f);
    tc.objectP = {0.37f * i, 1.3f, -0.21f * i};
    TexColor a = tex.lookup(thread(), plain, tc), b = tex.lookup(thread(), zero, tc);
    EXPECT_EQ(a.rgb, b.rgb);
    if (!(tex.lookup(thread(), turb, tc).rgb == a.rgb)) ++moved;
  }
  EXPECT_GT(moved, 48);
}

TEST_F(Fixture, BumpHeightDerivativesAndBmZero) {
  // A horizontal ramp: value = 4x/255 rising with u (exact 8-bit steps).
  std::string f = dir.file("ramp.png");
  testing::writeImage(f, 64, 64, 1, OIIO::TypeDesc::UINT8,
                      [](int x, int, int) { return float(4 * x); });
  const float slope = 4.0f * 64.0f / 255.0f;  // d value / du
  TextureMap m = makeMap(f, "bump");
  m.options.bumpMultiplier = 0.5f;
  int id = tex.add(m, TextureRole::Bump, diag);
  ASSERT_GE(id, 0);
  TexScalar h = tex.lookupHeight(thread(), id, at(0.5f, 0.5f));
  EXPECT_TRUE(h.applied);
  EXPECT_NEAR(h.value, 0.5f * (124.0f + 128.0f) / 2.0f / 255.0f, 1e-3f);
  EXPECT_NEAR(h.ddu, 0.5f * slope, 1e-3f);  // times bm
  EXPECT_NEAR(h.ddv, 0.0f, 1e-4f);
  m.options.bumpMultiplier = 0.0f;
  int zid = tex.add(m, TextureRole::Bump, diag);
  TexScalar z = tex.lookupHeight(thread(), zid, at(0.5f, 0.5f));
  EXPECT_EQ(z.value, 0.0f);
  EXPECT_EQ(z.ddu, 0.0f);
  EXPECT_EQ(z.ddv, 0.0f);
  // Under -s 2 2 the height changes twice as fast along u.
  m.options.bumpMultiplier = 0.5f;
  m.options.scale = {2, 2, 1};
  int sid = tex.add(m, TextureRole::Bump, diag);
  EXPECT_NEAR(tex.lookupHeight(thread(), sid, at(0.2f, 0.2f)).ddu, 2.0f * 0.5f * slope, 1e-3f);
}

TEST_F(Fixture, MissingFileWarnsOnceAndMapIsAbsent) {
  TextureMap m = makeMap(dir.file("nope.png"));
  m.resolvedPath.clear();  // the loader did not find it
  EXPECT_EQ(tex.add(m, TextureRole::Color, diag, {"a.mtl"}), -1);
  EXPECT_EQ(tex.add(m, TextureRole::Color, diag, {"a.mtl"}), -1);
  EXPECT_EQ(diag.warningCount(), 1u);
  EXPECT_EQ(diag.all()[0].line, 7);
  // Resolved but deleted since: also one warning.
  TextureMap gone = makeMap(dir.file("gone.png"));
  EXPECT_EQ(tex.add(gone, TextureRole::Color, diag), -1);
  EXPECT_EQ(tex.add(gone, TextureRole::Scalar, diag), -1);
  EXPECT_EQ(diag.warningCount(), 2u);
  // Lookups on an absent id are harmless and neutral.
  EXPECT_FALSE(tex.lookup(thread(), -1, at(0.5f, 0.5f)).applied);
  EXPECT_FALSE(tex.lookupScalar(thread(), -1, at(0.5f, 0.5f)).applied);
}

// CRC-32 (IEEE) for hand-made PNG chunks.
uint32_t crc32(const std::string& s) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

std::string be32(uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }

TEST_F(Fixture, UnreadableAndAbsurdImagesNeverCrash) {
  testing::writeBytes(dir.file("garbage.png"), "this is not a png at all");
  testing::writeBytes(dir.file("empty.jpg"), "");
  // A valid PNG header claiming 200000 x 200000 pixels (and no pixel data).
  std::string ihdr = "IHDR" + be32(200000) + be32(200000) + std::string("\x08\x02\x00\x00\x00", 5);
  std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr + be32(crc32(ihdr));
  testing::writeBytes(dir.file("huge.png"), png);
  // A truncated real image.
  testing::writeQuadrants(dir.file("full.png"));
  {
    std::ifstream in(dir.file("full.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    testing::writeBytes(dir.file("truncated.png"), bytes.substr(0, bytes.size() / 2));
  }
  for (const char* name : {"garbage.png", "empty.jpg", "huge.png", "truncated.png"}) {
    size_t before = diag.warningCount();
    EXPECT_EQ(tex.add(makeMap(dir.file(name)), TextureRole::Color, diag), -1) << name;
    EXPECT_EQ(diag.warningCount(), before + 1) << name;
  }
  EXPECT_EQ(tex.size(), 0u);
}

TEST_F(Fixture, ReflectionImageLookupUsesImageCoordinates) {
  // Image lookups take OIIO (s, t) directly: t = 0.25 is the UPPER half (blue/white).
  std::string f = dir.file("quad.png");
  testing::writeQuadrants(f);
  int id = tex.add(makeMap(f, "refl"), TextureRole::Reflection, diag);
  ASSERT_GE(id, 0);
  expectRgb(tex.lookupImage(thread(), id, 0.25f, 0.25f, 0, 0, 0, 0), {0, 0, 1});
  expectRgb(tex.lookupImage(thread(), id, 0.75f, 0.75f, 0, 0, 0, 0), {0, 1, 0});
  // A blur mixes neighbours.
  TexColor sharp = tex.lookupImage(thread(), id, 0.25f, 0.4f, 0, 0, 0, 0);
  EXPECT_EQ(sharp.rgb.x, 0.0f);
  TexColor blurred = tex.lookupImage(thread(), id, 0.25f, 0.4f, 0, 0, 0, 0, 0.5f, 0.5f);
  EXPECT_GT(blurred.rgb.x, 0.05f);
}

// `refl` lookups take the map's options (spec §2.7, §2.10): the projection's image coordinates
// (s, t) are uv (s, 1 − t), which -o -s move and scale as any map's; -mm remaps the colour and
// -clamp on leaves the map off outside [0,1]. (They were all ignored.)
TEST_F(Fixture, ReflectionLookupAppliesTheMapsOptions) {
  std::string f = dir.file("quad.png");
  testing::writeQuadrants(f);
  auto refl = [&](Vec3f o, Vec3f s = Vec3f(1.0f), float mmBase = 0, float mmGain = 1,
                  bool clamp = false) {
    TextureMap m = makeMap(f, "refl");
    m.options.offset = o;
    m.options.scale = s;
    m.options.mmBase = mmBase;
    m.options.mmGain = mmGain;
    m.options.clamp = clamp;
    return tex.add(m, TextureRole::Reflection, diag);
  };
  const Vec3f dir(0, 0, 1);
  // (s, t) = (0.25, 0.75) is uv (0.25, 0.25): the lower-left red quadrant.
  const int plain = refl(Vec3f(0.0f));
  expectRgb(tex.lookupReflection(thread(), plain, 0.25f, 0.75f, dir, true), {1, 0, 0});
  // -o 0.5 0.5: uv (0.75, 0.75), white; -o 0.5 0: (0.75, 0.25), green.
  expectRgb(tex.lookupReflection(thread(), refl({0.5f, 0.5f, 0}), 0.25f, 0.75f, dir, true),
            {1, 1, 1});
  expectRgb(tex.lookupReflection(thread(), refl({0.5f, 0, 0}), 0.25f, 0.75f, dir, true), {0, 1, 0});
  // -s 1 3: uv (0.25, 0.75), blue.
  expectRgb(tex.lookupReflection(thread(), refl(Vec3f(0.0f), {1, 3, 1}), 0.25f, 0.75f, dir, true),
            {0, 0, 1});
  // -mm 0.1 0.5 on the colour.
  expectRgb(tex.lookupReflection(thread(), refl(Vec3f(0.0f), Vec3f(1.0f), 0.1f, 0.5f), 0.25f, 0.75f,
                                 dir, true),
            {0.6f, 0.1f, 0.1f});
  // -o 1 tiles (the same red) unless -clamp on, which leaves the direction uncovered.
  expectRgb(tex.lookupReflection(thread(), refl({1, 0, 0}), 0.25f, 0.75f, dir, true), {1, 0, 0});
  const int clamped = refl({1, 0, 0}, Vec3f(1.0f), 0, 1, true);
  EXPECT_FALSE(tex.lookupReflection(thread(), clamped, 0.25f, 0.75f, dir, true).applied);
  expectRgb(tex.lookupReflection(thread(), refl(Vec3f(0.0f), Vec3f(1.0f), 0, 1, true), 0.25f, 0.75f,
                                 dir, true),
            {1, 0, 0});
  // The sharpness blur mixes neighbours, unless -blendu/-blendv off.
  EXPECT_GT(tex.lookupReflection(thread(), plain, 0.25f, 0.4f, dir, true, 0.5f, 0.5f).rgb.x, 0.05f);
  TextureMap off = makeMap(f, "refl");
  off.options.blendu = off.options.blendv = false;
  const int sharp = tex.add(off, TextureRole::Reflection, diag);
  expectRgb(tex.lookupReflection(thread(), sharp, 0.25f, 0.4f, dir, true, 0.5f, 0.5f), {0, 0, 1});
}

// A lat-long reflection map's rows stop at the poles, and a cube face's edges at its border:
// a blurred lookup next to the top row sees the top rows only. The filter wrapped around in t
// as well, so the zenith of a mirror showed a spot of the nadir's colour.
TEST_F(Fixture, ReflectionLookupsDoNotWrapAcrossThePoles) {
  std::string f = dir.file("caps.png");
  testing::writeImage(f, 8, 8, 3, OIIO::TypeDesc::UINT8,
                      [](int, int y, int) { return y < 4 ? 255.0f : 0.0f; });
  const int id = tex.add(makeMap(f, "refl"), TextureRole::Reflection, diag);
  const Vec3f up(0, 1, 0);
  for (const bool latLong : {true, false}) {
    EXPECT_GT(tex.lookupReflection(thread(), id, 0.5f, 0.01f, up, latLong, 0.2f, 0.2f).rgb.x, 0.99f)
        << "near the top row, latLong " << latLong;
    EXPECT_LT(tex.lookupReflection(thread(), id, 0.5f, 0.99f, up, latLong, 0.2f, 0.2f).rgb.x, 0.01f)
        << "near the bottom row, latLong " << latLong;
  }
}

// Regression (reliability issue, defect 3): a 16000 x 16000 grey PNG of a few hundred KB took
// 16 GB of memory to convert (a float copy, then a 3-channel copy, then make_texture's). Its
// conversion would need more than the working-memory cap, so it is refused from its header,
// with a message, and the process's peak memory barely moves.
TEST(TextureCacheTest, TextureBombIsRefusedWithinAMemoryBound) {
  TempDir dir;
  const std::string f = dir.file("bomb.png");
  {
    // Written scanline by scanline: the test itself never holds the image.
    constexpr int kSide = 16000;
    auto out = OIIO::ImageOutput::create(f);
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(f, OIIO::ImageSpec(kSide, kSide, 1, OIIO::TypeDesc::UINT8)));
    std::vector<unsigned char> row(kSide, 128);
    for (int y = 0; y < kSide; ++y)
      ASSERT_TRUE(out->write_scanline(y, 0, OIIO::TypeDesc::UINT8, row.data()));
    ASSERT_TRUE(out->close());
  }
  EXPECT_LT(std::filesystem::file_size(f), 2u << 20) << "a small file";
  EXPECT_GT(textureWorkingBytes(16000, 16000, 1), kMaxTextureWorkingBytes);
  struct rusage before {};
  ::getrusage(RUSAGE_SELF, &before);
  TextureCache cache(dir.path() / "cache");
  Textures tex(&cache);
  Diagnostics diag;
  EXPECT_EQ(tex.add(makeMap(f), TextureRole::Color, diag), -1);
  ASSERT_EQ(diag.warningCount(), 1u);
  EXPECT_NE(diag.all()[0].message.find("too large to convert"), std::string::npos)
      << diag.all()[0].message;
  EXPECT_NE(diag.all()[0].message.find("GiB"), std::string::npos);
  EXPECT_EQ(cache.conversions(), 0u);
  struct rusage after {};
  ::getrusage(RUSAGE_SELF, &after);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 200 * 1024) << "KiB of peak memory added";
  // A large texture under the cap still converts (4096 x 2048 RGB).
  const std::string ok = dir.file("large.png");
  testing::writeImage(ok, 4096, 2048, 3, OIIO::TypeDesc::UINT8,
                      [](int x, int, int c) { return float((x + c) & 255); });
  EXPECT_GE(tex.add(makeMap(ok), TextureRole::Color, diag), 0);
}

// Regression (defect 6): a conversion killed by a signal leaves its temporary .tx; temporaries
// more than a day old are swept when a cache opens the directory, younger ones (a conversion
// may be running) are kept.
TEST(TextureCacheTest, StaleTemporariesAreSwept) {
  TempDir dir;
  const auto cacheDir = dir.path() / "cache";
  { TextureCache create(cacheDir); }
  const auto stale = cacheDir / ".img.tx.123-456.tmp.tx", fresh = cacheDir / ".img2.tx.9-9.tmp.tx";
  const auto keep = cacheDir / "img-0-0.tx";
  // OIIO's own temporary beside ours (make_texture writes it, then renames it to ours).
  const auto staleOiio = cacheDir / ".img.tx.123-456.tmp.0a1b2c3d.temp.tx";
  for (const auto& p : {stale, fresh, keep, staleOiio}) std::ofstream(p) << "x";
  const auto twoDaysAgo = std::filesystem::file_time_type::clock::now() - std::chrono::hours(48);
  std::filesystem::last_write_time(stale, twoDaysAgo);
  std::filesystem::last_write_time(keep, twoDaysAgo);
  std::filesystem::last_write_time(staleOiio, twoDaysAgo);
  TextureCache cache(cacheDir);
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_FALSE(std::filesystem::exists(staleOiio));
  EXPECT_TRUE(std::filesystem::exists(fresh));
  EXPECT_TRUE(std::filesystem::exists(keep)) << "cache entries are not temporaries";
}

}  // namespace
}  // namespace illum
