// Texture maps and their options rendered as a user would meet them (obj-mtl-spec.md §2.6-2.10):
// an orthographic camera looking at a unit quad whose texture coordinates equal its positions,
// unlit (illum 0: the pixel is K exactly) or lit, reading back pixels.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "app/scene_setup.h"
#include "core/hash.h"
#include "integrators/path_tracer.h"
#include "test_scene.h"

namespace illum {
namespace {

using testing::renderScene;
using testing::TempDir;
using testing::uvSphereObj;

// Writes an 8-bit image; `pixel(x, y, c)` gives channel c of the texel at column x, row y (row 0
// at the top of the image, i.e. v = 1).
template <typename F>
void writePng(const std::filesystem::path& path, int w, int h, int channels, F pixel) {
  std::vector<unsigned char> data(size_t(w) * size_t(h) * size_t(channels));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        data[(size_t(y) * size_t(w) + size_t(x)) * size_t(channels) + size_t(c)] =
            (unsigned char)pixel(x, y, c);
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // store the values as given
  ASSERT_TRUE(out->open(path.string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, data.data()));
  out->close();
}

// 64x64: lower-left red, lower-right green, upper-left blue, upper-right white ("lower" = the
// bottom rows of the image = v < 0.5).
void writeQuadrants(const std::filesystem::path& path) {
  writePng(path, 64, 64, 3, [](int x, int y, int c) {
    bool right = x >= 32, upper = y < 32;
    static const int colors[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
    const int* col = colors[(upper ? 2 : 0) + (right ? 1 : 0)];
    return col[c];
  });
}

class TextureScene : public ::testing::Test {
 protected:
  void SetUp() override {
    // A private texture cache per test, so tests neither share nor pollute the user's cache.
    cache_ = dir_.path() / "tx-cache";
    setenv("ILLUM_TEXTURE_CACHE", cache_.c_str(), 1);
    writeQuadrants(dir_.path() / "quadrants.png");
    writePng(dir_.path() / "white.png", 4, 4, 3, [](int, int, int) { return 255; });
    writePng(dir_.path() / "black.png", 4, 4, 3, [](int, int, int) { return 0; });
    writePng(dir_.path() / "grey128.png", 4, 4, 3, [](int, int, int) { return 128; });
    // Distinct channels: r 51 (0.2), g 102 (0.4), b 153 (0.6), a 204 (0.8).
    writePng(dir_.path() / "channels.png", 4, 4, 4, [](int, int, int c) { return 51 * (c + 1); });
    writePng(dir_.path() / "halfmask.png", 4, 4, 4,
             [](int, int, int c) { return c == 3 ? 128 : 255; });
    // A height field with structure everywhere (for bump).
    writePng(dir_.path() / "bumps.png", 32, 32, 1, [](int x, int y, int) {
      return int(127.5 + 127.5 * std::sin(x * 0.6) * std::cos(y * 0.45));
    });
  }
  void TearDown() override { unsetenv("ILLUM_TEXTURE_CACHE"); }

  // Renders the unit quad with material body `mtl` (newmtl m is added); `vt` false: the face
  // has no texture coordinates.
  testing::RenderOutput render(const std::string& mtl, bool vt = true, int spp = 4,
                               const std::string& extra = "") {
    dir_.write("q.mtl", "newmtl m\n" + mtl + "\n");
    std::string obj = "mtllib q.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    obj += vt ? "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n" : "f 1 2 3 4\n";
    dir_.write("q.obj", obj);
    auto scene =
        dir_.write("q.toml",
                   "obj = \"q.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0.5, 0.5, 5]\n"
                   "to = [0.5, 0.5, 0]\nheight = 1\n[render]\nwidth = 16\nheight = 16\nspp = " +
                       std::to_string(spp) + "\nmax_depth = 4\n" + extra);
    return renderScene(scene);
  }

  // The quad's coverage (alpha) down the pixel column at u, for Kd 1 under a white sky; the
  // render's warnings are added to *warnings.
  double alphaColumn(const std::string& mtl, float u, int spp, const std::string& extra,
                     std::string* warnings = nullptr) {
    auto out = render("Kd 1 1 1\nillum 1\n" + mtl, true, spp, extra);
    if (warnings)
      for (const auto& w : out.diagnostics.all()) *warnings += w.message + "\n";
    double sum = 0;
    for (int y = 0; y < 16; ++y) sum += out.image.at(int(u * 16), y)[3];
    return sum / 16.0;
  }
  // The leaf texture (red; alpha 0 in the left half, 1 in the right) and red without alpha.
  void writeLeafAndRed() {
    writePng(dir_.path() / "leaf.png", 8, 8, 4, [](int x, int, int c) {
      return c == 0 ? 255 : c == 3 ? (x < 4 ? 0 : 255) : 0;
    });
    writePng(dir_.path() / "red.png", 4, 4, 3, [](int, int, int c) { return c == 0 ? 255 : 0; });
  }

  // Pixel at texture coordinates (u, v) of the quad.
  static const float* at(const ImageRGBA& img, float u, float v) {
    return img.at(int(u * 16), int((1 - v) * 16));
  }
  static void expectColor(const float* p, Vec3f c, const char* what, float tol = 1e-5f) {
    EXPECT_NEAR(p[0], c.x, tol) << what;
    EXPECT_NEAR(p[1], c.y, tol) << what;
    EXPECT_NEAR(p[2], c.z, tol) << what;
  }

  TempDir dir_;
  std::filesystem::path cache_;
};

const Vec3f kRed(1, 0, 0), kGreen(0, 1, 0), kBlue(0, 0, 1), kWhite(1, 1, 1);

TEST_F(TextureScene, MapKdShowsTheTextureUprightWithVUp) {
  auto out = render("Kd 1 1 1\nillum 0\nmap_Kd quadrants.png");
  expectColor(at(out.image, 0.2f, 0.2f), kRed, "lower left");
  expectColor(at(out.image, 0.8f, 0.2f), kGreen, "lower right");
  expectColor(at(out.image, 0.2f, 0.8f), kBlue, "upper left");
  expectColor(at(out.image, 0.8f, 0.8f), kWhite, "upper right");
}

TEST_F(TextureScene, OffsetHalfSwapsTheQuadrants) {
  auto out = render("Kd 1 1 1\nillum 0\nmap_Kd -o 0.5 0.5 quadrants.png");
  expectColor(at(out.image, 0.2f, 0.2f), kWhite, "lower left shows upper right");
  expectColor(at(out.image, 0.8f, 0.2f), kBlue, "lower right shows upper left");
  expectColor(at(out.image, 0.2f, 0.8f), kGreen, "upper left shows lower right");
  expectColor(at(out.image, 0.8f, 0.8f), kRed, "upper right shows lower left");
}

// A tiled map repeats with period 1, so a whole-number offset, however large, changes nothing:
// `-o 3e38 3e38` rendered black (NaN lookups dropped) and `-o 1e30` collapsed the map to one
// colour, since s·uv + o lost the uv in float. The offset is taken modulo 1 (exactly).
TEST_F(TextureScene, AWholeOrHugeOffsetLeavesATiledMapUnchanged) {
  for (const char* offset : {"3e38 3e38", "1e30", "2 -3", "-1e20 7"}) {
    auto out = render(std::string("Kd 1 1 1\nillum 0\nmap_Kd -o ") + offset + " quadrants.png");
    expectColor(at(out.image, 0.2f, 0.2f), kRed, offset);
    expectColor(at(out.image, 0.8f, 0.2f), kGreen, offset);
    expectColor(at(out.image, 0.2f, 0.8f), kBlue, offset);
    expectColor(at(out.image, 0.8f, 0.8f), kWhite, offset);
  }
  // A huge scale is clamped to 1e4 with a warning (it made the image black): 10^4 repeats in
  // a pixel average to the texture's mean, 0.5 in each channel.
  auto out = render("Kd 1 1 1\nillum 0\nmap_Kd -s 1e38 1e38 quadrants.png");
  expectColor(at(out.image, 0.5f, 0.5f), Vec3f(0.5f), "-s 1e38 1e38", 0.1f);
  size_t warned = 0;
  for (const auto& d : out.diagnostics.all())
    warned += d.message == "map_Kd: option -s 1e+38 is outside ±10000: 10000 used";
  EXPECT_EQ(warned, 2u);
}

TEST_F(TextureScene, ScaleTwoRepeatsTwice) {
  auto out = render("Kd 1 1 1\nillum 0\nmap_Kd -s 2 2 quadrants.png");
  for (float u0 : {0.0f, 0.5f})
    for (float v0 : {0.0f, 0.5f}) {
      expectColor(at(out.image, u0 + 0.1f, v0 + 0.1f), kRed, "tile lower left");
      expectColor(at(out.image, u0 + 0.4f, v0 + 0.1f), kGreen, "tile lower right");
      expectColor(at(out.image, u0 + 0.1f, v0 + 0.4f), kBlue, "tile upper left");
      expectColor(at(out.image, u0 + 0.4f, v0 + 0.4f), kWhite, "tile upper right");
    }
}

TEST_F(TextureScene, ClampShowsOneCopyAndThePlainMaterialElsewhere) {
  auto out = render("Kd 0.25 0.5 0.75\nillum 0\nmap_Kd -s 2 2 -clamp on quadrants.png");
  expectColor(at(out.image, 0.1f, 0.1f), Vec3f(0.25f, 0, 0), "the copy, lower left: Kd x red");
  expectColor(at(out.image, 0.4f, 0.4f), Vec3f(0.25f, 0.5f, 0.75f) * kWhite, "copy upper right");
  expectColor(at(out.image, 0.8f, 0.2f), Vec3f(0.25f, 0.5f, 0.75f), "outside: plain Kd");
  expectColor(at(out.image, 0.2f, 0.8f), Vec3f(0.25f, 0.5f, 0.75f), "outside: plain Kd");
  expectColor(at(out.image, 0.8f, 0.8f), Vec3f(0.25f, 0.5f, 0.75f), "outside: plain Kd");
}

// -clamp on with the map covering the whole quad: every pixel, the border ones too, is the
// texture's value (the filter blended the black outside into the last half texel: 0.437-0.440
// at the border for 0.2159).
TEST_F(TextureScene, ClampKeepsTheBorderPixelsTexelValues) {
  auto out = render("Kd 1 1 1\nillum 0\nmap_Kd -clamp on grey128.png");
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      SCOPED_TRACE(::testing::Message() << "pixel " << x << " " << y);
      expectColor(out.image.at(x, y), Vec3f(0.21586f), "grey 128 everywhere", 1e-3f);
    }
  // A decal under -clamp on: K = white·δ + black·(1 − δ) = δ up to the border.
  auto decal = render("Kd 0 0 0\nillum 0\nmap_Kd white.png\ndecal -clamp on halfmask.png");
  for (int y : {0, 8, 15})
    for (int x : {0, 8, 15}) {
      SCOPED_TRACE(::testing::Message() << "decal pixel " << x << " " << y);
      expectColor(decal.image.at(x, y), Vec3f(128.0f / 255.0f), "delta", 1e-3f);
    }
}

TEST_F(TextureScene, Srgb128BecomesLinear0_2158) {
  auto out = render("Kd 1 1 1\nillum 0\nmap_Kd grey128.png");
  // sRGB decode of 128/255: ((0.50196 + 0.055) / 1.055)^2.4 = 0.21586.
  expectColor(at(out.image, 0.5f, 0.5f), Vec3f(0.21586f), "grey 128", 1e-3f);
}

TEST_F(TextureScene, MmOnABlackDissolveMapGivesAlphaBase) {
  auto out = render("Kd 0.5 0.5 0.5\nillum 1\nmap_d -mm 0.2 0.8 black.png", true, 256,
                    "[environment]\ncolor = [1, 1, 1]\n");
  double sum = 0, sum2 = 0;
  const size_t n = size_t(16 * 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      sum += out.image.at(x, y)[3];
      sum2 += double(out.image.at(x, y)[3]) * out.image.at(x, y)[3];
    }
  double mean = sum / double(n), var = sum2 / double(n) - mean * mean;
  EXPECT_NEAR(mean, 0.2, 4 * std::sqrt(var / double(n)) + 1e-4);
}

// map_Tr is a transparency map read as Tr is (spec §4.8): d × (1 − value), only without map_d.
// It was parsed and dropped (alpha 1, or 0.5 with Tr 0.5).
TEST_F(TextureScene, MapTrIsAnInvertedDissolveMapThatMapDOverrides) {
  writePng(dir_.path() / "grey64.png", 4, 4, 3, [](int, int, int) { return 64; });
  const std::string env = "[environment]\ncolor = [1, 1, 1]\n";
  auto meanAlpha = [&](const std::string& mtl) {
    auto out = render("Kd 0.5 0.5 0.5\nillum 1\n" + mtl, true, 64, env);
    double sum = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) sum += out.image.at(x, y)[3];
    return sum / 256.0;
  };
  const double v = 64.0 / 255.0;  // a data map: raw
  // 16384 coverage samples of a Bernoulli(d): a standard deviation below 0.004.
  EXPECT_NEAR(meanAlpha("map_Tr grey64.png"), 1 - v, 0.02) << "d = 1 - map";
  EXPECT_NEAR(meanAlpha("map_Tr black.png"), 1.0, 1e-6) << "black: opaque";
  EXPECT_NEAR(meanAlpha("map_Tr white.png"), 0.0, 1e-6) << "white: transparent";
  EXPECT_NEAR(meanAlpha("Tr 0.5\nmap_Tr grey64.png"), 0.5 * (1 - v), 0.02) << "(1 - Tr)(1 - map)";
  EXPECT_NEAR(meanAlpha("map_Tr -mm 0.5 0.5 black.png"), 0.5, 0.02) << "-mm before inverting";
  // With map_d too, map_d wins.
  EXPECT_NEAR(meanAlpha("map_d grey64.png\nmap_Tr white.png"), v, 0.02) << "map_d wins";
}

// A texture seen in a near-mirror (GGX of alpha 0.0014, Ns 10^6) is filtered about as sharply
// as the reflection is: a ray cone widens by the width of the lobe it sampled. A fixed 0.1
// after any bounce that was not delta halved a checker's contrast (0.20 against 0.45 seen
// directly, and 0.45 for the same checker made of geometry).
TEST_F(TextureScene, ANearMirrorReflectsATextureAsSharplyAsItSeesIt) {
  writePng(dir_.path() / "checker.png", 64, 64, 3,
           [](int x, int y, int) { return ((x / 8) + (y / 8)) % 2 ? 255 : 0; });
  dir_.write("m.mtl",
             "newmtl chk\nKd 0 0 0\nKe 1 1 1\nmap_Ke checker.png\n"
             "newmtl mir\nillum 3\nKd 0 0 0\nKs 1 1 1\nNs 1000000\n");
  const std::string checker = "mtllib m.mtl\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl chk\n";
  // Seen directly: the checker at z = 0, 4 units from the camera.
  dir_.write("direct.obj", checker + "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1/1 2/2 3/3 4/4\n");
  // Seen in a mirror at 45 degrees, 2 + 2 units away.
  dir_.write("mirror.obj", checker +
                               "v -2 -1 1\nv -2 -1 -1\nv -2 1 -1\nv -2 1 1\nf 1/1 2/2 3/3 4/4\n"
                               "usemtl mir\nv -1.5 -1.5 -1.5\nv 1.5 -1.5 1.5\nv 1.5 1.5 1.5\n"
                               "v -1.5 1.5 -1.5\nf 5 6 7 8\n");
  auto contrast = [&](const std::string& obj, const std::string& from) {
    const auto scene =
        dir_.write(obj + ".toml", "obj = \"" + obj + ".obj\"\n[camera]\nfrom = " + from +
                                      "\nto = [0, 0, -1]\nfov = 20\n[render]\n"
                                      "width = 64\nheight = 64\nspp = 16\n"
                                      "[environment]\ncolor = [0, 0, 0]\n");
    const auto out = renderScene(scene);
    double sum = 0, squares = 0;
    int n = 0;
    for (int y = 16; y < 48; ++y)
      for (int x = 16; x < 48; ++x) {
        const double v = out.image.at(x, y)[0];
        sum += v, squares += v * v, ++n;
      }
    const double mean = sum / n;
    return std::sqrt(squares / n - mean * mean);
  };
  const double direct = contrast("direct", "[0, 0, 4]");
  const double mirrored = contrast("mirror", "[0, 0, 2]");
  EXPECT_GT(direct, 0.4);
  EXPECT_GT(mirrored, 0.85 * direct) << "direct " << direct << ", in the mirror " << mirrored;
}

// Seen from behind, a bump is a dent: a back face's bumped (or normal-mapped) normal is the
// front's, negated, as displacement of the same height gives it. Only the base normal was
// turned, which mirrored the relief: a back face shaded exactly as the front one. Two quads
// side by side with the same uv layout along x, A facing the camera and B away from it, under
// a sun from the camera's side: B with a relief of height h shades as A with -h.
TEST_F(TextureScene, BumpAndNormalMapsSeenFromBehindAreInverted) {
  writePng(dir_.path() / "ramp.png", 32, 4, 1, [](int x, int, int) { return x * 255 / 31; });
  writePng(dir_.path() / "tilt.png", 4, 4, 3,
           [](int, int, int c) {  // tangent normal (0.45, 0, 0.89)
             return c == 0 ? 185 : c == 1 ? 128 : 242;
           });
  const std::string obj =
      "mtllib s.mtl\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
      "v 1.1 -0.5 0\nv 0.1 -0.5 0\nv 0.1 0.5 0\nv 1.1 0.5 0\nusemtl A\nf 1/1 2/2 3/3 4/4\n"
      "v -0.1 -0.5 0\nv -1.1 -0.5 0\nv -1.1 0.5 0\nv -0.1 0.5 0\nusemtl B\nf 5/1 8/4 7/3 6/2\n";
  dir_.write("s.obj", obj);
  const auto scene = dir_.write(
      "s.toml",
      "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0, 0, -5]\nto = [0, 0, 0]\n"
      "up = [0, 1, 0]\nheight = 2.4\n[render]\nwidth = 48\nheight = 48\nspp = 4\nmax_depth = 2\n"
      "[environment]\ncolor = [0, 0, 0]\n[[light]]\ntype = \"directional\"\n"
      "direction = [-1, 0, 1]\nintensity = 3.14159\n");
  // The mean red of A (the left of the image: the camera looks along +z) and of B.
  auto means = [&](const std::string& a, const std::string& b) {
    dir_.write("s.mtl",
               "newmtl A\nKd 0.8 0.8 0.8\n" + a + "\nnewmtl B\nKd 0.8 0.8 0.8\n" + b + "\n");
    const auto out = renderScene(scene);
    double sa = 0, sb = 0;
    for (int y = 18; y < 30; ++y)
      for (int x = 6; x < 18; ++x) sa += out.image.at(x, y)[0], sb += out.image.at(47 - x, y)[0];
    return std::pair{sa / 144, sb / 144};
  };
  const auto [front, back] = means("bump -bm 0.5 ramp.png", "bump -bm 0.5 ramp.png");
  const auto [inverted, unused] = means("bump -bm -0.5 ramp.png", "bump -bm 0.5 ramp.png");
  EXPECT_GT(std::fabs(front - inverted), 0.1)
      << "the relief shows: " << front << " " << inverted << " " << back;
  EXPECT_NEAR(back, inverted, 0.01) << "front " << front << ", back " << back;
  // A normal map: B shades as A with the tangent normal's x turned over (the relief negated).
  writePng(dir_.path() / "tilt-back.png", 4, 4, 3, [](int, int, int c) {
    return c == 0 ? 70 : c == 1 ? 128 : 242;
  });
  const auto [nFront, nBack] = means("norm tilt.png", "norm tilt.png");
  const auto [nInverted, nUnused] = means("norm tilt-back.png", "norm tilt.png");
  EXPECT_GT(std::fabs(nFront - nInverted), 0.1) << "the normal map shows";
  EXPECT_NEAR(nBack, nInverted, 0.01) << "front " << nFront << ", back " << nBack;
}

// map_d naming map_Kd's own RGBA file reads its alpha (spec §5 item 39): a leaf or fence
// texture is cut out by its alpha. Its luminance (the default channel of map_d) made every
// texel partly transparent: red texels had coverage 0.21. Without alpha the luminance is used,
// with no word about an -imfchan m no one wrote; an -imfchan written wins; another file for
// map_d keeps the default channel.
TEST_F(TextureScene, MapDOfMapKdsOwnFileReadsItsAlpha) {
  writeLeafAndRed();
  const std::string env = "[environment]\ncolor = [1, 1, 1]\n";
  auto alphaAt = [&](const std::string& mtl, float u, std::string* warnings = nullptr) {
    return alphaColumn(mtl, u, 64, env, warnings);
  };
  EXPECT_NEAR(alphaAt("map_Kd leaf.png\nmap_d leaf.png", 0.2f), 0.0, 1e-6) << "a hole";
  EXPECT_NEAR(alphaAt("map_Kd leaf.png\nmap_d leaf.png", 0.8f), 1.0, 1e-6) << "opaque";
  const double redLuminance = 0.2126;
  // Written -imfchan l: the luminance after all.
  EXPECT_NEAR(alphaAt("map_Kd leaf.png\nmap_d -imfchan l leaf.png", 0.8f), redLuminance, 0.03);
  // map_d alone, or with another map_Kd: the default channel, luminance.
  EXPECT_NEAR(alphaAt("map_d leaf.png", 0.2f), redLuminance, 0.03);
  EXPECT_NEAR(alphaAt("map_Kd red.png\nmap_d leaf.png", 0.2f), redLuminance, 0.03);
  // The same file without alpha: luminance, silently.
  std::string warnings;
  EXPECT_NEAR(alphaAt("map_Kd red.png\nmap_d red.png", 0.5f, &warnings), redLuminance, 0.03);
  EXPECT_EQ(warnings.find("imfchan"), std::string::npos) << warnings;
}

// `--policy blender` reads maps as Blender 3.4's importer does (obj-mtl-spec.md §4.6, checked
// against Blender 3.4.1 by a bug hunt): map_d feeds Alpha from the image's alpha alone (d and
// -imfchan unused; no alpha: opaque), Tr is not read, only -o -s -bm -type are read (so -clamp
// is dropped), an absent -bm is strength 0, and vertex colours tint nothing.
TEST_F(TextureScene, TheBlenderPolicyReadsMapsAsBlender34sImporter) {
  writeLeafAndRed();
  const std::string env = "[environment]\ncolor = [1, 1, 1]\n";
  const std::string blender = "policy = \"blender\"\n" + env;
  auto alphaAt = [&](const std::string& mtl, float u, const std::string& extra,
                     std::string* warnings = nullptr) {
    return alphaColumn(mtl, u, 16, extra, warnings);
  };
  EXPECT_NEAR(alphaAt("map_d leaf.png", 0.2f, blender), 0.0, 1e-6) << "the image's alpha: a hole";
  EXPECT_NEAR(alphaAt("d 0.5\nmap_d leaf.png", 0.8f, blender), 1.0, 1e-6) << "the map replaces d";
  // (The default policy's coverage is stochastic: 256 samples, a standard deviation near 0.02.)
  EXPECT_NEAR(alphaAt("d 0.5\nmap_d leaf.png", 0.8f, env), 0.5 * 0.2126, 0.06)
      << "physical: d x the luminance";
  EXPECT_NEAR(alphaAt("map_d -imfchan l leaf.png", 0.8f, blender), 1.0, 1e-6) << "-imfchan unread";
  std::string warnings;
  EXPECT_NEAR(alphaAt("map_d red.png", 0.5f, blender, &warnings), 1.0, 1e-6) << "no alpha: opaque";
  EXPECT_EQ(warnings.find("imfchan"), std::string::npos) << warnings;
  EXPECT_NEAR(alphaAt("Tr 0.3", 0.5f, blender), 1.0, 1e-6) << "Tr unread";
  EXPECT_NEAR(alphaAt("Tr 0.3", 0.5f, env), 0.7, 0.06) << "physical: d = 1 - Tr";

  auto pixels = [&](const std::string& mtl, const std::string& extra) {
    return render(mtl, true, 8, extra).image.pixels;
  };
  const std::string lit = "Kd 0.25 0.5 0.75\nillum 2\nKs 0.2 0.2 0.2\nNs 100\n";
  EXPECT_EQ(pixels(lit + "map_Kd -s 2 2 -clamp on quadrants.png", blender),
            pixels(lit + "map_Kd -s 2 2 quadrants.png", blender))
      << "-clamp is dropped";
  EXPECT_NE(pixels(lit + "map_Kd -s 2 2 -clamp on quadrants.png", env),
            pixels(lit + "map_Kd -s 2 2 quadrants.png", env));
  EXPECT_EQ(pixels(lit + "map_Bump bumps.png", blender), pixels(lit, blender))
      << "no -bm: strength 0";
  EXPECT_NE(pixels(lit + "map_Bump -bm 1 bumps.png", blender), pixels(lit, blender));

  // Vertex colours: a dark red tint under the default policy, none under blender.
  dir_.write("c.mtl", "newmtl m\nKd 0.8 0.8 0.8\nillum 1\n");
  dir_.write("c.obj",
             "mtllib c.mtl\nusemtl m\nv 0 0 0 0.5 0 0\nv 1 0 0 0.5 0 0\nv 1 1 0 0.5 0 0\n"
             "v 0 1 0 0.5 0 0\nf 1 2 3 4\n");
  auto centre = [&](const std::string& extra) {
    const auto scene =
        dir_.write("c.toml",
                   "obj = \"c.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0.5, 0.5, 5]\n"
                   "to = [0.5, 0.5, 0]\nheight = 1\n[render]\nwidth = 16\nheight = 16\nspp = 4\n" +
                       extra);
    const float* p = renderScene(scene).image.at(8, 8);
    return Vec3f(p[0], p[1], p[2]);
  };
  const Vec3f tinted = centre(env), plain = centre(blender);
  EXPECT_NEAR(tinted.y, 0.0f, 1e-6f) << "default policy: Kd x (0.5, 0, 0)";
  EXPECT_GT(plain.y, 0.1f) << "blender: white";
  EXPECT_NEAR(plain.x, plain.y, 1e-3f);
}

// `-imfchan` picks each channel; read through a decal so the pixel is the channel value exactly
// (K = white map x delta + black Kd x (1 - delta) = delta).
TEST_F(TextureScene, ImfchanPicksEachChannel) {
  struct Case {
    const char* channel;
    float expected;
  };
  const float lum = 0.2126f * 0.2f + 0.7152f * 0.4f + 0.0722f * 0.6f;
  for (const Case& c :
       {Case{"r", 0.2f}, Case{"g", 0.4f}, Case{"b", 0.6f}, Case{"m", 0.8f}, Case{"l", lum}}) {
    auto out = render(std::string("Kd 0 0 0\nillum 0\nmap_Kd white.png\ndecal -imfchan ") +
                      c.channel + " channels.png");
    expectColor(at(out.image, 0.5f, 0.5f), Vec3f(c.expected), c.channel, 1e-5f);
  }
  // The decal's default channel is the matte (alpha).
  auto def = render("Kd 0 0 0\nillum 0\nmap_Kd white.png\ndecal channels.png");
  expectColor(at(def.image, 0.5f, 0.5f), Vec3f(0.8f), "decal default m", 1e-5f);
}

// An -imfchan the image cannot give is warned about at the map's statement (file:line), as
// the other texture warnings are; it had no place.
TEST_F(TextureScene, AnImfchanTheImageLacksIsWarnedAtItsStatement) {
  auto out = render("Kd 0 0 0\nillum 0\nmap_Kd white.png\ndecal -imfchan m white.png");
  int found = 0;
  for (const Diagnostic& w : out.diagnostics.all())
    if (w.message.find("-imfchan m but the image has no alpha; using l") != std::string::npos) {
      ++found;
      EXPECT_NE(w.file.find("q.mtl"), std::string::npos) << w.file;
      EXPECT_EQ(w.line, 5);  // newmtl m, Kd, illum, map_Kd, decal
    }
  EXPECT_EQ(found, 1);
}

TEST_F(TextureScene, DecalWithAHalfTransparentMaskMixesExactly) {
  writePng(dir_.path() / "red.png", 4, 4, 3, [](int, int, int c) { return c == 0 ? 255 : 0; });
  auto out = render("Kd 0 0 1\nillum 0\nmap_Kd red.png\ndecal halfmask.png");
  const float delta = 128.0f / 255.0f;  // data map: raw
  expectColor(at(out.image, 0.5f, 0.5f), Vec3f(delta, 0, 1 - delta), "K = map d + K (1 - d)");
}

TEST_F(TextureScene, BumpMultiplierZeroEqualsNoBump) {
  const std::string lit =
      "[[light]]\ntype = \"point\"\nposition = [0.3, 0.7, 0.6]\n"
      "intensity = 1\n";
  auto plain = render("Kd 0.8 0.8 0.8\nillum 1", true, 4, lit);
  auto zero = render("Kd 0.8 0.8 0.8\nillum 1\nbump -bm 0 bumps.png", true, 4, lit);
  auto one = render("Kd 0.8 0.8 0.8\nillum 1\nbump -bm 0.05 bumps.png", true, 4, lit);
  EXPECT_EQ(0, std::memcmp(plain.image.pixels.data(), zero.image.pixels.data(),
                           plain.image.pixels.size() * sizeof(float)));
  EXPECT_NE(0, std::memcmp(plain.image.pixels.data(), one.image.pixels.data(),
                           plain.image.pixels.size() * sizeof(float)))
      << "a real bump changes the shading";
}

// map_Ke and map_d shape the light an emitter casts, not only how it looks: the light list
// held the constant Ke d, so light samples ignored the maps while rays that hit the emitter
// saw them, and MIS mixed the two (a black map_Ke emitter still lit the floor at a fifth of
// its power). A 4x4 emitter 0.5 above a Kd 0.5 floor, seen from the side.
TEST_F(TextureScene, EmissionMapsShapeTheLightAnEmitterCasts) {
  writePng(dir_.path() / "halfblack.png", 4, 4, 3, [](int x, int, int) { return x < 2 ? 0 : 255; });
  const auto floorUnder = [&](const std::string& emitter) {
    dir_.write("e.mtl",
               "newmtl floor\nKd 0.5 0.5 0.5\nillum 1\nnewmtl lamp\nKd 0 0 0\nKe 1 1 1\n"
               "illum 1\n" +
                   emitter + "\n");
    dir_.write("e.obj",
               "mtllib e.mtl\nv -10 -10 0\nv 10 -10 0\nv 10 10 0\nv -10 10 0\nvt 0 0\n"
               "usemtl floor\nf 1/1 2/1 3/1 4/1\nv -2 -2 0.5\nv 2 -2 0.5\nv 2 2 0.5\nv -2 2 0.5\n"
               "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl lamp\nf 5/2 8/5 7/4 6/3\n");
    const auto scene =
        dir_.write("e.toml",
                   "obj = \"e.obj\"\n[camera]\nfrom = [3.0, 0.0, 0.25]\nto = [0.0, 0.0, 0.0]\n"
                   "up = [0.0, 0.0, 1.0]\nfov = 5.0\n[render]\nwidth = 8\nheight = 8\nspp = 256\n"
                   "[environment]\ncolor = [0.0, 0.0, 0.0]\n");
    const ImageRGBA image = renderScene(scene).image;
    double sum = 0;
    for (int y = 3; y < 5; ++y)
      for (int x = 3; x < 5; ++x) sum += image.at(x, y)[0];
    return sum / 4;
  };
  const double plain = floorUnder("");
  EXPECT_GT(plain, 0.3);
  EXPECT_NEAR(floorUnder("map_Ke white.png") / plain, 1.0, 0.03);
  EXPECT_EQ(floorUnder("map_Ke black.png"), 0.0);
  EXPECT_EQ(floorUnder("map_d black.png"), 0.0);
  // Half of the emitter dark: about half the light where the floor sees both halves alike.
  EXPECT_NEAR(floorUnder("map_Ke halfblack.png") / plain, 0.5, 0.05);
}

// The same on a smooth sphere, whose rims the general path and the SIMD kernel (which a
// material without maps takes) reached with different arithmetic: 5% of the pixels differed.
TEST_F(TextureScene, BumpMultiplierZeroEqualsNoBumpOnASmoothSphere) {
  const auto sphere = [&](const std::string& mtl) {
    dir_.write("s.mtl", "newmtl m\nKd 0.8 0.8 0.8\nillum 1\n" + mtl);
    dir_.write("s.obj", "mtllib s.mtl\n" + uvSphereObj(1.0f, 32, 16, false, "m"));
    const auto scene = dir_.write(
        "s.toml",
        "obj = \"s.obj\"\n[camera]\nfrom = [0.0, 0.0, 4.0]\nto = [0.0, 0.0, 0.0]\nfov = 40.0\n"
        "[render]\nwidth = 48\nheight = 40\nspp = 8\n[environment]\ncolor = [0.5, 0.5, 0.5]\n"
        "[[light]]\ntype = \"point\"\nposition = [2.0, 3.0, 4.0]\nintensity = 20\n");
    return renderScene(scene).image;
  };
  const ImageRGBA plain = sphere(""), zero = sphere("bump -bm 0 bumps.png\n");
  ASSERT_EQ(plain.pixels.size(), zero.pixels.size());
  EXPECT_EQ(
      0, std::memcmp(plain.pixels.data(), zero.pixels.data(), plain.pixels.size() * sizeof(float)));
}

TEST_F(TextureScene, ZeroTurbulenceEqualsNoTurbulence) {
  auto plain = render("Kd 1 1 1\nillum 0\nmap_Kd quadrants.png");
  auto zero = render("Kd 1 1 1\nillum 0\nmap_Kd -t 0 0 0 quadrants.png");
  auto some = render("Kd 1 1 1\nillum 0\nmap_Kd -t 0.3 0.3 quadrants.png");
  EXPECT_EQ(0, std::memcmp(plain.image.pixels.data(), zero.image.pixels.data(),
                           plain.image.pixels.size() * sizeof(float)));
  EXPECT_NE(0, std::memcmp(plain.image.pixels.data(), some.image.pixels.data(),
                           plain.image.pixels.size() * sizeof(float)));
}

TEST_F(TextureScene, FacesWithoutTexcoordsSkipTheMapsWithAWarning) {
  auto out = render("Kd 0.3 0.6 0.9\nillum 0\nmap_Kd quadrants.png", false);
  expectColor(at(out.image, 0.2f, 0.2f), Vec3f(0.3f, 0.6f, 0.9f), "plain Kd, not texel (0,0)");
  bool warned = false;
  for (const auto& d : out.diagnostics.all())
    warned |= d.message.find("no texture coordinates") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST_F(TextureScene, MissingTextureWarnsAndRendersThePlainMaterial) {
  auto out = render("Kd 0.3 0.6 0.9\nillum 0\nmap_Kd nothere.png");
  expectColor(at(out.image, 0.5f, 0.5f), Vec3f(0.3f, 0.6f, 0.9f), "plain Kd");
  bool warned = false;
  for (const auto& d : out.diagnostics.all())
    warned |= d.message.find("nothere.png") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST_F(TextureScene, TheCacheIsReusedOnASecondRender) {
  render("Kd 1 1 1\nillum 0\nmap_Kd quadrants.png");
  size_t before = 0;
  std::filesystem::path tx;
  for (const auto& e : std::filesystem::directory_iterator(cache_))
    if (e.path().extension() == ".tx") ++before, tx = e.path();
  EXPECT_EQ(before, 1u);
  // (The .tx itself: a reuse touches its .sum record, the size limit's record of use.)
  const auto stamp = std::filesystem::last_write_time(tx);
  // A second, independent render (new texture system, new cache object).
  PreparedScene second;
  second.description = loadSceneDescription(dir_.path() / "q.toml", {});
  Diagnostics d;
  loadPreparedScene(second, {}, d);
  loadTextures(second, d);
  EXPECT_EQ(second.textures->textures().cacheConversions(), 0u);
  EXPECT_GE(second.textures->textures().cacheReuses(), 1u);
  EXPECT_EQ(stamp, std::filesystem::last_write_time(tx)) << "not written again";
}

// Reflection maps: a mirror facing the camera reflects straight back (+Z); its escaping rays
// see the material's `refl` instead of the environment.
TEST_F(TextureScene, ReflectionMapsReplaceTheEnvironmentForSpecularRays) {
  // Sphere map: a uniform colour, so the lookup direction does not matter.
  writePng(dir_.path() / "sky.png", 16, 8, 3, [](int, int, int c) { return c == 1 ? 255 : 0; });
  const std::string env = "[environment]\ncolor = [0, 0, 1]\n";
  auto sphere =
      render("Kd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 3\nrefl -type sphere sky.png", true, 4, env);
  expectColor(at(sphere.image, 0.5f, 0.5f), kGreen, "refl sphere map");
  auto none = render("Kd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 3", true, 4, env);
  expectColor(at(none.image, 0.5f, 0.5f), kBlue, "no refl: the environment");
  // Cube map: six faces of distinct colours; straight back is +Z, the "back" face.
  const char* faces[6] = {"top", "bottom", "front", "back", "left", "right"};
  std::string mtl = "Kd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 8\n";
  for (int f = 0; f < 6; ++f) {
    writePng(dir_.path() / (std::string(faces[f]) + ".png"), 8, 8, 3,
             [f](int, int, int c) { return c == 0 ? 40 * f : (c == 1 ? 255 - 40 * f : 128); });
    mtl += std::string("refl -type cube_") + faces[f] + " " + faces[f] + ".png\n";
  }
  auto cube = render(mtl, true, 4, env);
  auto decode = [](int v) {
    float c = v / 255.0f;
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
  };
  expectColor(at(cube.image, 0.5f, 0.5f), Vec3f(decode(120), decode(135), decode(128)),
              "cube back face (+Z)", 2e-3f);
}

// A cube map with faces missing names each missing face by its statement; it said "refl cube
// face 1 missing", a number the file never uses.
TEST_F(TextureScene, MissingCubeFacesAreNamedByTheirStatement) {
  auto out = render(
      "Kd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 8\nrefl -type cube_top white.png\n"
      "refl -type cube_left white.png",
      true, 1);
  std::vector<std::string> messages;
  for (const auto& d : out.diagnostics.all())
    if (d.category == "refl-cube") messages.push_back(d.message);
  EXPECT_EQ(messages, (std::vector<std::string>{
                          "material 'm': no 'refl -type cube_bottom'; that face reflects black",
                          "material 'm': no 'refl -type cube_front'; that face reflects black",
                          "material 'm': no 'refl -type cube_back'; that face reflects black",
                          "material 'm': no 'refl -type cube_right'; that face reflects black"}));
}

// §2.10 allows one sphere or one set of six: with both, the sphere is shown and the cube faces
// are said to be ignored; a second map for one face replaces the first, and is said too.
TEST_F(TextureScene, SphereAndCubeTogetherAndRepeatedFacesAreWarned) {
  const std::string env = "[environment]\ncolor = [0.1, 0.2, 0.3]\n";
  auto out = render(
      "Kd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 3\nrefl -type cube_back -o 0.25 0.25 white.png\n"
      "refl -type sphere -o 0.25 0.25 quadrants.png\nrefl -type cube_back quadrants.png",
      true, 4, env);
  expectColor(at(out.image, 0.5f, 0.5f), kBlue, "the sphere map's texel", 2e-3f);
  int both = 0, replaced = 0;
  std::string all;
  for (const auto& d : out.diagnostics.all()) {
    all += d.message + "\n";
    if (d.message.find("has both 'refl -type sphere' and cube faces") != std::string::npos) {
      ++both;
      EXPECT_EQ(d.line, 7) << d.message;  // the sphere's statement
    }
    if (d.message.find("a second 'refl -type cube_back'") != std::string::npos) {
      ++replaced;
      EXPECT_EQ(d.line, 8) << d.message;
      EXPECT_NE(d.message.find("line 6 ('white.png'"), std::string::npos) << d.message;
    }
    EXPECT_EQ(d.message.find("that face reflects black"), std::string::npos) << d.message;
  }
  EXPECT_EQ(both, 1) << all;
  EXPECT_EQ(replaced, 1) << all;
}

// `refl`'s options apply to the uv of its projection (spec §2.7, §2.10); they were read and
// ignored. The mirror quad reflects +Z, lat-long (s, t) = (0, 0.5), i.e. uv (0, 0.5): a corner
// of all four quadrants, so the options pick one.
TEST_F(TextureScene, ReflectionMapOptionsMoveScaleRemapAndClampTheLookup) {
  const std::string env = "[environment]\ncolor = [0.1, 0.2, 0.3]\n";
  const std::string mirror = "Kd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 3\n";
  auto sphere = [&](const std::string& options) {
    auto out = render(mirror + "refl -type sphere " + options + " quadrants.png", true, 4, env);
    return Vec3f(at(out.image, 0.5f, 0.5f)[0], at(out.image, 0.5f, 0.5f)[1],
                 at(out.image, 0.5f, 0.5f)[2]);
  };
  auto expectNear = [](Vec3f got, Vec3f want, const char* what) {
    EXPECT_NEAR(got.x, want.x, 2e-3f) << what;
    EXPECT_NEAR(got.y, want.y, 2e-3f) << what;
    EXPECT_NEAR(got.z, want.z, 2e-3f) << what;
  };
  expectNear(sphere("-o 0.25 0.25"), kBlue, "-o 0.25 0.25: uv (0.25, 0.75)");
  expectNear(sphere("-o 0.75 0.25"), kWhite, "-o 0.75 0.25: uv (0.75, 0.75)");
  expectNear(sphere("-s 1 0.5 -o 0.25"), kRed, "-s 1 0.5 -o 0.25: uv (0.25, 0.25)");
  expectNear(sphere("-o 0.25 0.25 -mm 0 0.5"), Vec3f(0, 0, 0.5f), "-mm 0 0.5");
  expectNear(sphere("-o 1.25 0.25"), kBlue, "-o 1.25 0.25 tiles");
  expectNear(sphere("-o 1.25 0.25 -clamp on"), Vec3f(0.1f, 0.2f, 0.3f),
             "-clamp on, outside: the environment");
  // Cube faces: each face's uv; the mirror looks at the back face's centre, uv (0.5, 0.5).
  auto back = [&](const std::string& options) {
    auto out = render(mirror + "refl -type cube_back " + options + " quadrants.png", true, 4, env);
    return Vec3f(at(out.image, 0.5f, 0.5f)[0], at(out.image, 0.5f, 0.5f)[1],
                 at(out.image, 0.5f, 0.5f)[2]);
  };
  expectNear(back("-o 0.25 0.25"), kWhite, "cube -o 0.25 0.25");
  expectNear(back("-o -0.25 -0.25"), kRed, "cube -o -0.25 -0.25");
  expectNear(back("-o 0.25 -0.25 -mm 0.5 0.5"), Vec3f(0.5f, 1, 0.5f), "cube -mm 0.5 0.5, green");
  expectNear(back("-o 0.75 0.75 -clamp on"), Vec3f(0.1f, 0.2f, 0.3f), "cube -clamp on, outside");
}

// -bm and -imfchan mean nothing for a reflection map: one warning each at the statement.
TEST_F(TextureScene, ReflectionMapOptionsWithoutMeaningWarnAtTheStatement) {
  auto out = render(
      "Kd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 3\nrefl -type sphere -bm 0.5 -imfchan r "
      "-o 0.25 0.25 quadrants.png");
  int bm = 0, imfchan = 0;
  for (const auto& d : out.diagnostics.all()) {
    if (d.message.find("has no meaning for a reflection map") == std::string::npos) continue;
    EXPECT_EQ(std::filesystem::path(d.file).filename().string(), "q.mtl");
    EXPECT_EQ(d.line, 6);
    bm += d.message.find("-bm") != std::string::npos;
    imfchan += d.message.find("-imfchan") != std::string::npos;
  }
  EXPECT_EQ(bm, 1);
  EXPECT_EQ(imfchan, 1);
  expectColor(at(out.image, 0.5f, 0.5f), kBlue, "the other options still apply", 2e-3f);
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// The albedo AOV of a textured quad is Kd times the texel, quadrant by quadrant (the texture's
// top left is at v = 1); the normal AOV is the quad's.
TEST_F(TextureScene, AlbedoAovIsKdTimesTheTexture) {
  dir_.write("q.mtl", "newmtl m\nKd 0.5 0.5 0.5\nmap_Kd quadrants.png\n");
  dir_.write("q.obj",
             "mtllib q.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
  const auto scene =
      dir_.write("q.toml",
                 "obj = \"q.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0.5, 0.5, 5]\n"
                 "to = [0.5, 0.5, 0]\nheight = 1\n[render]\nwidth = 16\nheight = 16\nspp = 4\n");
  const auto out = testing::renderSceneFilm(
      scene, {}, [](RenderSettings& s) { s.aovMask = aovBit(Aov::Albedo) | aovBit(Aov::Normal); });
  const auto& r = testing::planeOf(out.image, "albedo.R");
  const auto& g = testing::planeOf(out.image, "albedo.G");
  const auto& b = testing::planeOf(out.image, "albedo.B");
  const auto& nz = testing::planeOf(out.image, "N.Z");
  auto albedo = [&](float u, float v) {
    const size_t i = size_t((1 - v) * 16) * 16 + size_t(u * 16);
    return Vec3f(r[i], g[i], b[i]);
  };
  const struct {
    float u, v;
    Vec3f texel;
  } quadrants[] = {
      {0.2f, 0.2f, kRed}, {0.8f, 0.2f, kGreen}, {0.2f, 0.8f, kBlue}, {0.8f, 0.8f, kWhite}};
  for (const auto& q : quadrants) {
    const Vec3f a = albedo(q.u, q.v);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], 0.5f * q.texel[c], 1e-4f) << q.u << " " << q.v;
  }
  for (float n : nz) EXPECT_NEAR(n, 1.0f, 1e-6f);
}

// The render looks a textured bucket's maps up map by map for all its hits
// (applyMaterialMapsBatch); a shadow ray's occluder hit by hit (applyMaterialMaps). Both must
// give the same material and shading normal, bit for bit: over every map kind, with camera
// differentials and ray-cone footprints, across the module's chunks of 64 hits.
TEST_F(TextureScene, BatchedMapLookupsEqualLookupsHitByHit) {
  auto noise = [](uint32_t salt) {
    return [salt](int x, int y, int c) {
      return int(hashValues(uint32_t(x), uint32_t(y), uint32_t(c), salt) % 256);
    };
  };
  const char* names[] = {"kd.png",   "ks.png",   "ns.png",    "d.png",
                         "bump.png", "norm.png", "decal.png", "ke.png"};
  for (uint32_t k = 0; k < 8; ++k) writePng(dir_.path() / names[k], 32, 32, 3, noise(k));
  dir_.write("m.mtl",
             "newmtl phong\nKd 0.8 0.7 0.6\nKs 0.5 0.5 0.5\nNs 80\nKe 0.1 0.1 0.1\nillum 2\n"
             "map_Kd -s 2 2 kd.png\nmap_Ks ks.png\nmap_Ns ns.png\nmap_d d.png\n"
             "bump -bm 0.5 bump.png\ndecal decal.png\nmap_Ke ke.png\n"
             "newmtl rough\nKd 0.5 0.5 0.5\nPr 0.6\nPm 0.3\nPs 0.2\nmap_Pr ns.png\n"
             "map_Pm d.png\nmap_Ps kd.png\nnorm norm.png\n");
  std::string obj = "mtllib m.mtl\n";
  for (int y = 0; y <= 4; ++y)
    for (int x = 0; x <= 4; ++x)
      obj += fmt::format("v {} {} {}\nvt {} {}\n", x, y, (x * y) % 3 * 0.2, x * 0.25, y * 0.25);
  for (int m = 0; m < 2; ++m) {
    obj += m == 0 ? "usemtl phong\n" : "usemtl rough\n";
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) {
        const int a = y * 5 + x + 1;
        obj += fmt::format("f {0}/{0} {1}/{1} {2}/{2} {3}/{3}\n", a, a + 1, a + 6, a + 5);
      }
  }
  dir_.write("m.obj", obj);
  PreparedScene scene;
  scene.description = loadSceneDescription(dir_.path() / "m.obj", {});
  Diagnostics diagnostics;
  loadPreparedScene(scene, {}, diagnostics);
  planRender(scene, diagnostics, false);
  ASSERT_TRUE(scene.textures && scene.textures->anyMaps());
  const TriangleMesh& mesh = scene.model.mesh;
  const std::vector<MaterialParams>& materials = scene.plan.materials;
  const Camera camera = scene.plan.camera;
  SceneTextures::OwnedThread thread = scene.textures->newThread();

  int tested = 0;
  for (uint32_t material = 0; material < materials.size(); ++material) {
    std::vector<uint32_t> tris;
    for (uint32_t t = 0; t < mesh.triangleCount(); ++t)
      if (mesh.materialIds[t] == material) tris.push_back(t);
    if (tris.empty()) continue;
    ASSERT_EQ(tris.size(), 32u) << material;
    ASSERT_TRUE(scene.textures->maps(material).any) << material;
    ++tested;
    const size_t n = 150;  // three chunks
    std::vector<MapHit> hits(n);
    std::vector<CameraRay> rays(n);
    std::vector<MaterialParams> single(n, materials[material]), batched(n, materials[material]);
    std::vector<Vec3f> singleNs(n), batchedNs(n), unmappedNs(n);
    std::vector<MaterialParams*> paramsOf(n);
    std::vector<Vec3f*> normalOf(n);
    for (size_t j = 0; j < n; ++j) {
      const uint32_t t = tris[hashValues(uint32_t(j), 1u) % tris.size()];
      const float b1 = float(hashValues(uint32_t(j), 2u) % 1000) / 2000.0f;
      const float b2 = float(hashValues(uint32_t(j), 3u) % 1000) / 2000.0f;
      RayHit rh;
      rh.primitive = t;
      rh.u = b1;
      rh.v = b2;
      const Vec3f dir = normalize(Vec3f(0.3f - 0.1f * float(j % 7), -0.2f, -1.0f));
      const SurfaceInteraction si = surfaceAt(mesh, rh, -dir);
      rays[j] = camera.generate(1.5f + float(j % 13), 2.5f + float(j % 11));
      MapHit& h = hits[j];
      h.mesh = &mesh;
      h.tri = t;
      h.b1 = b1;
      h.b2 = b2;
      h.p = si.p;
      h.rayDir = dir;
      h.ng = si.ng;
      h.footprintWidth = j % 3 == 0 ? 0.0f : 0.01f * float(j % 5);
      h.differentials = j % 4 == 0 ? &rays[j] : nullptr;
      singleNs[j] = batchedNs[j] = unmappedNs[j] = si.ns;
      paramsOf[j] = &batched[j];
      normalOf[j] = &batchedNs[j];
      applyMaterialMaps(*scene.textures, thread.get(), mesh, t, b1, b2, si.p, dir, h.footprintWidth,
                        h.differentials, single[j], singleNs[j], si.ng);
    }
    applyMaterialMapsBatch(*scene.textures, thread.get(), material, hits.data(), n, paramsOf.data(),
                           normalOf.data());
    size_t changed = 0;
    for (size_t j = 0; j < n; ++j) {
      const MaterialParams &a = single[j], &b = batched[j];
      EXPECT_EQ(a.kd, b.kd) << j;
      EXPECT_EQ(a.ks, b.ks) << j;
      EXPECT_EQ(a.ke, b.ke) << j;
      EXPECT_EQ(a.ns, b.ns) << j;
      EXPECT_EQ(a.alpha, b.alpha) << j;
      EXPECT_EQ(a.d, b.d) << j;
      EXPECT_EQ(a.pbr.roughness, b.pbr.roughness) << j;
      EXPECT_EQ(a.pbr.metallic, b.pbr.metallic) << j;
      EXPECT_EQ(a.pbr.sheen, b.pbr.sheen) << j;
      EXPECT_EQ(singleNs[j], batchedNs[j]) << j;
      changed += !(a.kd == materials[material].kd) || !(singleNs[j] == unmappedNs[j]);
    }
    EXPECT_GT(changed, n / 2) << "the maps must actually apply";
  }
  EXPECT_EQ(tested, 2);
}

}  // namespace
}  // namespace illum
